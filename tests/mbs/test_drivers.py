"""Prescribed flexion: the angle is followed, the other five relative DOF stay free."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from exudyn import itemInterface as eii

from kneeexu.mbs import assemble_system, build, run_dynamic, solver_settings
from kneeexu.mbs.drivers import add_driver_sensors, add_flexion_driver, joint_frame
from kneeexu.kinematics.grood_suntay import JointFrames, jcs_rotation
from kneeexu.parts import Parts, RigidBodySpec

MASS = 0.5e-3  # t
AXIS_POINT = np.array([0.0, 21.0, 0.0])
AXIS = (0.0, 0.0, -1.0)  # the knee's flexion axis direction (right knee)
# Tibia reference point 30 mm below the axis, COM there too, principal inertia in body axes.
TIBIA_POS = np.array([0.0, -9.0, 0.0])
INERTIA = np.diag([2.0, 0.5, 2.2])  # t·mm²


def _system(angle, load=None, torque=None, rotation=np.eye(3), inertia=INERTIA):
    parts = Parts(bodies=(RigidBodySpec("femur", 0.0, fixed=True),
                              RigidBodySpec("tibia", MASS, inertia=inertia,
                                            position=tuple(TIBIA_POS), rotation=rotation)))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, gravity=(0.0, 0.0, 0.0), assemble=False)
    drv = add_flexion_driver(mbs, "flexion", h["femur"], h["tibia"], AXIS_POINT, AXIS, angle)
    h.add(drv)
    add_driver_sensors(mbs, drv)
    for vec, cls in ((load, eii.LoadForceVector), (torque, eii.LoadTorqueVector)):
        if vec is not None:
            mbs.AddLoad(cls(markerNumber=h["tibia"].marker, loadVector=list(vec),
                            bodyFixed=False))
    assemble_system(mbs, h)
    return sc, mbs, h


def _gs(h, data, rotation=np.eye(3)):
    frames = JointFrames.aligned_at((np.zeros(3), np.eye(3)), (TIBIA_POS, rotation), AXIS_POINT)
    p = data["tibia/position"][:, 1:]
    r = data["tibia/rotation"][:, 1:].reshape(-1, 3, 3)
    return frames.coordinates(np.zeros(3), np.eye(3), p, r)


def test_joint_frame_axes():
    f = joint_frame(AXIS)
    np.testing.assert_allclose(f.T @ f, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(f[:, 2], [0, 0, -1])
    np.testing.assert_allclose(f[:, 1], [0, 1, 0])
    assert np.linalg.det(f) == pytest.approx(1.0)


def test_translation_load_moves_the_tibia_freely_while_flexion_is_held():
    force = np.array([3.0, -2.0, 1.5])  # N
    sc, mbs, h = _system(lambda t: 0.0, load=force)
    t_end = 0.1
    data = run_dynamic(mbs, solver_settings(t_end, 1e-3), h).sensor_data
    disp = data["tibia/position"][-1, 1:] - TIBIA_POS
    np.testing.assert_allclose(disp, force / MASS * t_end ** 2 / 2, rtol=1e-6)
    q = _gs(h, data)
    assert np.max(np.abs(q.flexion)) < 1e-10
    assert np.max(np.abs(data["flexion/torque"][:, 1:])) < 1e-6  # nothing to resist


@pytest.mark.parametrize("axis,name", [(0, "adduction"), (1, "internal_rotation")])
def test_secondary_rotations_are_free_and_flexion_torque_is_resisted(axis, name):
    torque = np.zeros(3)
    torque[axis] = 5.0  # N·mm about global x (floating axis) or y (tibial long axis)
    torque[2] = -7.0    # about z: the driver must hold it
    sc, mbs, h = _system(lambda t: 0.0, torque=torque)
    t_end = 0.05
    data = run_dynamic(mbs, solver_settings(t_end, 1e-3), h).sensor_data
    q = _gs(h, data)
    # Free rotation from rest under a constant torque: angle = T/I t²/2 (small angles).
    expected = torque[axis] / INERTIA[axis, axis] * t_end ** 2 / 2
    assert getattr(q, name)[-1] == pytest.approx(expected, rel=2e-3)
    assert np.max(np.abs(q.flexion)) < 1e-9
    # The driver moment balances the applied z torque (about the joint's z = -global z).
    assert data["flexion/torque"][-1, 3] == pytest.approx(torque[2], rel=1e-3)


def test_prescribed_angle_is_followed_as_grood_suntay_flexion_with_free_secondary_motion():
    def angle(t):
        return 1.2 * np.sin(np.pi * t / 0.4) ** 2   # 0 -> 1.2 rad -> 0 in 0.4 s
    # Secondary loads make adduction, internal rotation and translation non-zero, so the
    # check is on the Grood-Suntay angle, not on a planar rotation.
    sc, mbs, h = _system(angle, load=(0.5, 0.2, -0.4), torque=(3.0, -2.0, 0.0))
    data = run_dynamic(mbs, solver_settings(0.4, 1e-3), h).sensor_data
    t = data["tibia/position"][:, 0]
    q = _gs(h, data)
    np.testing.assert_allclose(q.flexion, [angle(x) for x in t], atol=1e-8)
    assert np.max(np.abs(q.adduction)) > 0.02 and np.max(np.abs(q.internal_rotation)) > 0.02
    assert np.max(np.abs(q.anterior)) > 1.0


def test_start_pose_with_rotated_body_frame():
    """A tibia body frame not aligned with the femur: the angle is still measured from the
    start pose about the flexion axis. With an isotropic inertia and no force the tibia spins
    about its COM (the translations are free), without secondary rotation."""
    rot = jcs_rotation(0.2, 0.1, -0.3).T  # any orientation of the body frame
    sc, mbs, h = _system(lambda t: 0.5 * (t / 0.05) ** 2, rotation=rot,
                         inertia=np.eye(3) * 2.0)
    data = run_dynamic(mbs, solver_settings(0.05, 1e-3), h).sensor_data
    q = _gs(h, data, rot)
    assert q.flexion[-1] == pytest.approx(0.5, abs=1e-9)
    assert max(np.max(np.abs(q.adduction)), np.max(np.abs(q.internal_rotation))) < 1e-9
    np.testing.assert_allclose(data["tibia/position"][:, 1:] - TIBIA_POS, 0.0, atol=1e-9)
