"""6×6 bushings: static deflection under a constant wrench equals K⁻¹·(F, M) in joint axes."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from exudyn import itemInterface as eii
from exudyn.rigidBodyUtilities import RotationMatrixX, RotationMatrixY, RotationMatrixZ

from kneeexu.mbs import assemble_system, build, run_dynamic, solver_settings
from kneeexu.parts import BushingSpec, Parts, RigidBodySpec


def _coupled_stiffness():
    """A meniscus-like matrix: coupled translational block (N/mm), rotational diagonal
    (N·mm/rad) and a translation–rotation coupling, symmetric positive definite."""
    k = np.zeros((6, 6))
    k[:3, :3] = [[120.0, 30.0, -15.0], [30.0, 80.0, 10.0], [-15.0, 10.0, 200.0]]
    k[3:, 3:] = np.diag([4e4, 2.5e4, 6e4])
    k[0, 4] = k[4, 0] = 300.0
    k[2, 3] = k[3, 2] = -500.0
    assert np.all(np.linalg.eigvalsh(k) > 0)
    return k


@pytest.mark.parametrize("intrinsic", [True, False], ids=["intrinsic", "tait-bryan"])
def test_static_deflection_is_inverse_stiffness_times_load(intrinsic):
    k = _coupled_stiffness()
    d = 0.05 * k  # damping ∝ stiffness: every mode decays (τ = 0.05 s)
    joint_rot = RotationMatrixZ(0.4) @ RotationMatrixX(-0.3)
    femur = RigidBodySpec("femur", 0.0, fixed=True, position=(5.0, 10.0, -3.0),
                          rotation=RotationMatrixY(0.7))
    meniscus = RigidBodySpec("wedge", 2e-4, com=(1.0, 0.5, 0.0),
                             inertia=np.diag([2.0, 3.0, 2.5]) * 2e-4,
                             position=(12.0, 8.0, 4.0), rotation=RotationMatrixX(0.2))
    joint_pos = np.array([10.0, 9.0, 1.0])
    bushing = BushingSpec.at_global_frame("horn", femur, meniscus, joint_pos, joint_rot,
                                          stiffness=k, damping=d, intrinsic=intrinsic)
    parts = Parts(bodies=(femur, meniscus), bushings=(bushing,))

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, gravity=(0.0, 0.0, 0.0), assemble=False)
    # A constant wrench on the wedge at the joint point, small enough to stay linear.
    force_joint = np.array([0.3, -0.2, 0.5])  # N, joint axes
    torque_joint = np.array([4.0, -3.0, 2.0])  # N·mm, joint axes
    m = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=h["wedge"].body,
                                          localPosition=list(bushing.position_b)))
    mbs.AddLoad(eii.LoadForceVector(markerNumber=m, loadVector=list(joint_rot @ force_joint)))
    mbs.AddLoad(eii.LoadTorqueVector(markerNumber=m, loadVector=list(joint_rot @ torque_joint)))
    assemble_system(mbs, h)

    data = run_dynamic(mbs, solver_settings(1.0, 2e-3), h).sensor_data
    expected = np.linalg.solve(k, np.concatenate([force_joint, torque_joint]))
    got = np.concatenate([data["horn/displacement"][-1, 1:], data["horn/rotation"][-1, 1:]])
    np.testing.assert_allclose(got, expected, rtol=0, atol=5e-4 * np.abs(expected).max())
    # ForceLocal is K·u in joint axes: at rest it equals the external force it balances.
    np.testing.assert_allclose(data["horn/force"][-1, 1:], force_joint,
                               rtol=0, atol=2e-3 * np.abs(force_joint).max())


def test_bushing_frames_from_a_global_frame_coincide_in_space():
    a = RigidBodySpec("a", 1e-3, inertia=np.eye(3), position=(1.0, 2.0, 3.0),
                      rotation=RotationMatrixZ(0.3))
    b = RigidBodySpec("b", 1e-3, inertia=np.eye(3), position=(-4.0, 0.0, 2.0),
                      rotation=RotationMatrixX(-1.1))
    rot = RotationMatrixY(0.5)
    s = BushingSpec.at_global_frame("j", a, b, (0.5, 0.5, 0.5), rot,
                                    stiffness=np.eye(6), damping=np.zeros((6, 6)))
    for body, p, r in ((a, s.position_a, s.rotation_a), (b, s.position_b, s.rotation_b)):
        rb = np.asarray(body.rotation)
        np.testing.assert_allclose(np.asarray(body.position) + rb @ p, [0.5, 0.5, 0.5],
                                   atol=1e-12)
        np.testing.assert_allclose(rb @ np.asarray(r), rot, atol=1e-12)
