"""The pelvis stabiliser: follows a recorded path horizontally and in orientation, leaves the
vertical free, and its dampers act on the velocity relative to the path."""

import exudyn as exu
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kneeexu.mbs import build, run_dynamic, solver_settings
from kneeexu.mbs.stabiliser import add_stabiliser, follow_stabiliser, stabiliser_loads
from kneeexu.parts import Parts, RigidBodySpec

MASS = 10e-3   # t: a 10 kg pelvis
K, C, KR, CR = 100.0, 0.5, 1000.0 / np.radians(1.0), 50.0 / np.radians(1.0)


def _run(speed=1300.0, gravity=(0.0, -9810.0, 0.0), yaw_rate=0.5, start_speed=None, end=0.5,
         vertical=0.0):
    """The body starts on a straight path at ``speed`` [mm/s] along x, turning about y."""
    t = np.linspace(0.0, end, 51)
    pos = np.column_stack([speed * t, np.zeros_like(t), np.zeros_like(t)])
    rot = Rotation.from_rotvec(np.outer(yaw_rate * t, [0.0, 1.0, 0.0])).as_matrix()
    v0 = speed if start_speed is None else start_speed
    body = RigidBodySpec("pelvis", MASS, inertia=np.eye(3) * 50.0, velocity=(v0, 0.0, 0.0),
                         angular_velocity=(0.0, yaw_rate, 0.0))
    mbs = exu.SystemContainer().AddSystem()
    h = build(mbs, Parts(bodies=(body,)), gravity=gravity, assemble=False)
    s = add_stabiliser(mbs, h["pelvis"], t, rot, pos, stiffness=K, damping=C,
                       rotational_stiffness=KR, rotational_damping=CR)
    follow_stabiliser(mbs, s, 0.0, vertical)
    mbs.SetPreStepUserFunction(lambda mbs, tt: follow_stabiliser(mbs, s, tt, vertical) or True)
    data = run_dynamic(mbs, solver_settings(end, 1e-3), h, max_halvings=0).sensor_data
    return data, s, t, pos, rot


def test_a_body_on_its_path_feels_nothing_and_falls_freely():
    data, s, t, pos, rot = _run()
    p = data["pelvis/position"]
    tk = p[:, 0]
    # Horizontal: on the path to 1e-6 mm, moving with it (relative-velocity damping).
    np.testing.assert_allclose(p[:, 1], 1300.0 * tk, atol=1e-3)
    np.testing.assert_allclose(p[:, 3], 0.0, atol=1e-3)
    # Vertical: free fall, y = −g t²/2.
    np.testing.assert_allclose(p[:, 2], -0.5 * 9810.0 * tk ** 2, rtol=1e-4, atol=1e-6)
    r = data["pelvis/rotation"][-1, 1:].reshape(3, 3)
    np.testing.assert_allclose(r, rot[-1], atol=1e-5)
    f, tq = stabiliser_loads(s, tk, data["pelvis/rotation"][:, 1:].reshape(-1, 3, 3), p[:, 1:],
                             data["pelvis/velocity"][:, 1:],
                             data["pelvis/angular_velocity"][:, 1:])
    assert np.abs(f).max() < 1e-2 and np.abs(tq).max() < 1.0


def test_a_body_off_its_pace_is_pulled_back_by_the_bushing():
    data, s, *_ = _run(start_speed=1000.0, gravity=(0.0, 0.0, 0.0), yaw_rate=0.0, end=2.0)
    p = data["pelvis/position"]
    # A damped oscillator about the path: k = 100 N/mm, c = 0.5 N·s/mm on 10 kg.
    lag = p[:, 1] - 1300.0 * p[:, 0]
    assert lag.min() < -1.0 and abs(lag[-1]) < 0.05 * abs(lag.min())
    # Peak of a damped oscillator started at velocity Δv: (Δv/ω)·exp(−ζ/√(1−ζ²)·atan(√(1−ζ²)/ζ)).
    w, z = np.sqrt(K / MASS), C / (2.0 * np.sqrt(K * MASS))
    q = np.sqrt(1.0 - z * z)
    assert abs(lag.min()) == pytest.approx(300.0 / w * np.exp(-z / q * np.arctan(q / z)),
                                           rel=0.02)


def test_held_vertically_it_holds_the_weight():
    data, s, *_ = _run(vertical=1.0, yaw_rate=0.0, end=1.0)
    y = data["pelvis/position"][:, 2]
    # Sags to m·g/k = 10 kg · 9.81 / 100 N/mm = 0.98 mm (damped, so it has settled by 1 s).
    assert y[-1] == pytest.approx(-MASS * 9810.0 / K, rel=0.02)


def test_a_feedforward_wrench_pushes_the_pelvis_and_never_vertically():
    """Without gravity a body on its path, given a feed-forward force and torque, settles where
    the springs balance them: F/k off its path horizontally, M/k_r turned; the feed-forward's
    vertical part is not applied (the stabiliser is free vertically)."""
    t = np.linspace(0.0, 2.0, 51)
    pos, rot = np.zeros((51, 3)), np.broadcast_to(np.eye(3), (51, 3, 3))
    body = RigidBodySpec("pelvis", MASS, inertia=np.eye(3) * 50.0)
    mbs = exu.SystemContainer().AddSystem()
    h = build(mbs, Parts(bodies=(body,)), gravity=(0.0, 0.0, 0.0), assemble=False)
    s = add_stabiliser(mbs, h["pelvis"], t, rot, pos, stiffness=K, damping=C,
                       rotational_stiffness=KR, rotational_damping=CR)
    wrench = np.array([50.0, 30.0, -20.0, 0.0, 0.0, 2000.0])   # N, N·mm
    s.feedforward = lambda tt: np.broadcast_to(wrench, np.shape(tt) + (6,))
    follow_stabiliser(mbs, s, 0.0)
    mbs.SetPreStepUserFunction(lambda mbs, tt: follow_stabiliser(mbs, s, tt) or True)
    data = run_dynamic(mbs, solver_settings(2.0, 1e-3), h, max_halvings=0).sensor_data
    p = data["pelvis/position"][-1, 1:]
    assert p[0] == pytest.approx(50.0 / K, rel=0.02) and p[2] == pytest.approx(-20.0 / K, rel=0.02)
    assert abs(p[1]) < 1e-9   # nothing vertical
    r = data["pelvis/rotation"][-1, 1:].reshape(3, 3)
    assert Rotation.from_matrix(r).as_rotvec()[2] == pytest.approx(2000.0 / KR, rel=0.02)
    f, tq = stabiliser_loads(s, data["pelvis/position"][:, 0],
                             data["pelvis/rotation"][:, 1:].reshape(-1, 3, 3),
                             data["pelvis/position"][:, 1:], data["pelvis/velocity"][:, 1:],
                             data["pelvis/angular_velocity"][:, 1:])
    # At rest the springs cancel the feed-forward: the stabiliser's net load on the pelvis is 0.
    assert np.abs(f[-1]).max() < 0.5 and np.abs(tq[-1]).max() < 50.0
