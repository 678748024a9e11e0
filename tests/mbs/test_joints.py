"""Revolutes with a torsional spring-damper and actuator: a skew axis turns about itself only."""

import exudyn as exu
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kneeexu.mbs import build, run_dynamic, solver_settings
from kneeexu.mbs.joints import joint_angle, set_joint_torque
from kneeexu.parts import Parts, RevoluteSpec, RigidBodySpec, frame_with_z

AXIS = np.array([0.3, 0.8, -0.52]) / np.linalg.norm([0.3, 0.8, -0.52])   # an Inman-like skew axis
PIVOT = np.array([10.0, 50.0, -5.0])


def _link():
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    link = RigidBodySpec("link", 1e-3, com=(60.0, 0.0, 0.0),
                         inertia=np.diag([2.0, 5.0, 5.0]), position=PIVOT)
    return ground, link


def test_frame_with_z_is_a_rotation_with_that_axis():
    r = frame_with_z(AXIS)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(r[:, 2], AXIS)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_skew_revolute_turns_about_its_axis_only_and_balances_its_actuator():
    ground, link = _link()
    k, torque = 5000.0, 1200.0     # N·mm/rad, N·mm: equilibrium at 0.24 rad
    spec = RevoluteSpec.about_global_axis("skew", ground, link, PIVOT, AXIS, stiffness=k,
                                          damping=200.0)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    handles = build(mbs, Parts(bodies=(ground, link), revolutes=(spec,)), gravity=(0, 0, 0),
                    assemble=False)
    joint = handles["skew"]

    def pre_step(mbs, t):
        set_joint_torque(mbs, joint, torque)
        return True

    mbs.SetPreStepUserFunction(pre_step)
    report = run_dynamic(mbs, solver_settings(1.0, 1e-3), handles)
    data = report.sensor_data
    theta = torque / k
    assert data["skew/angle"][-1, 1] == pytest.approx(theta, rel=1e-4)
    assert joint_angle(mbs, joint) == pytest.approx(theta, rel=1e-4)
    # The body turned by exactly that angle about the axis, its pivot unmoved.
    rot = data["link/rotation"][-1, 1:].reshape(3, 3)
    np.testing.assert_allclose(rot, Rotation.from_rotvec(theta * AXIS).as_matrix(), atol=1e-6)
    np.testing.assert_allclose(data["link/position"][-1, 1:], PIVOT, atol=1e-6)
    # Throughout, the angular velocity is parallel to the axis.
    w = data["link/angular_velocity"][:, 1:]
    off_axis = np.linalg.norm(w - np.outer(w @ AXIS, AXIS), axis=1)
    assert off_axis.max() < 1e-6 * max(1.0, np.abs(w).max())


def test_the_angle_stays_continuous_past_half_a_turn():
    ground, link = _link()
    spec = RevoluteSpec.about_global_axis("spin", ground, link, PIVOT, AXIS, damping=0.0)
    link = RigidBodySpec("link", link.mass, com=link.com, inertia=link.inertia,
                         position=PIVOT, angular_velocity=tuple(2 * np.pi * AXIS))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    handles = build(mbs, Parts(bodies=(ground, link), revolutes=(spec,)), gravity=(0, 0, 0))
    data = run_dynamic(mbs, solver_settings(0.75, 1e-3), handles).sensor_data
    assert data["spin/angle"][-1, 1] == pytest.approx(1.5 * np.pi, rel=1e-3)
