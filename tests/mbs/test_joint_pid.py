"""A pendulum under the joint PID: it tracks a prescribed angle within the bound its gains set,
its integral removes a steady error, and the integral's one-step lag is measured."""

import dataclasses

import exudyn as exu
import numpy as np
import pytest

from kneeexu.mbs import build, run_dynamic, solver_settings
from kneeexu.mbs.joint_pid import joint_pids, update_joint_pids
from kneeexu.parts import Parts, RevoluteSpec, RigidBodySpec

DEG = np.pi / 180.0
# The source's gains, units assumed N·mm/deg, N·mm/(deg·s), N·mm·s/deg (its mm-N model).
P, I, D = 30000.0 / DEG, 1000.0 / DEG, 0.01 / DEG
K_JOINT, C_JOINT = 100.0 / DEG, 20.0 / DEG          # the joint's own spring and damper
MASS, ARM = 1e-3, 300.0                              # 1 kg at 300 mm: a shank-like pendulum


def _pendulum(reference, gains=(P, I, D), end=1.0, step=1e-3, start=0.0, feedforward=None):
    """Hanging pendulum (arm along −y) about z under gravity, at rest at angle ``start``; the
    PID tracks ``reference``, with ``feedforward(t)`` [N·mm] added if given."""
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    link = RigidBodySpec("link", MASS, com=(0.0, -ARM, 0.0), inertia=np.eye(3) * 1.0)
    spec = RevoluteSpec.about_global_axis("hinge", ground, link, (0, 0, 0), (0, 0, 1),
                                          stiffness=K_JOINT, damping=C_JOINT)
    # Posed after the joint frames are made, so the joint reads ``start`` there.
    c, s = np.cos(start), np.sin(start)
    link = dataclasses.replace(link, rotation=((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    handles = build(mbs, Parts(bodies=(ground, link), revolutes=(spec,)), assemble=False)
    t = np.linspace(0.0, end, 1001)
    pids = joint_pids({"hinge": handles["hinge"]}, gains, t, {"hinge": reference(t)},
                      feedforward={"hinge": feedforward(t)} if feedforward else None)
    update_joint_pids(mbs, pids, 0.0)

    def pre_step(mbs, tt):
        update_joint_pids(mbs, pids, tt)
        return True

    mbs.SetPreStepUserFunction(pre_step)
    report = run_dynamic(mbs, solver_settings(end, step), handles, max_halvings=0)
    angle = report.sensor_data["hinge/angle"]
    return angle[:, 0], angle[:, 1], pids[0]


def _swing(t):
    """0 → 0.3 rad → 0 once a second, starting at rest."""
    return 0.15 * (1.0 - np.cos(2 * np.pi * t))


def test_the_pendulum_tracks_a_swing_within_the_gains_bound():
    t, q, _ = _pendulum(_swing)
    e = _swing(t) - q
    # Proportional bound: the largest torque the motion needs (gravity m·g·l·sin q, inertia
    # J·q̈, the joint's own spring) over the gain P.
    need = (MASS * 9810.0 * ARM * np.sin(0.3) + (MASS * ARM ** 2 + 1.0) * 0.15 * (2 * np.pi) ** 2
            + K_JOINT * 0.3)
    bound = need / P
    late = t > 0.3
    assert np.abs(e[late]).max() < 1.2 * bound
    assert np.abs(e[late]).max() > 0.2 * bound   # the error is the P controller's, not zero
    assert bound < 0.2 * DEG   # with the source's gains: within 0.2 deg


def test_the_integral_removes_a_steady_error_at_its_time_scale():
    hold = 0.5   # rad, held against gravity and the joint's spring, from rest there
    # I/P = 2 1/s, to see it act within seconds (the source's 1/30 s⁻¹ would take minutes);
    # stable while the damper and P outweigh the inertia and I (c·P > J·I).
    gains = (P, 2.0 * P, 0.0)
    t, q, pid = _pendulum(lambda t: np.full_like(t, hold), gains=gains, end=3.0, start=hold)
    static = MASS * 9810.0 * ARM * np.sin(hold) + K_JOINT * hold
    e = hold - q
    # Closed form of the slow mode: P·e + I·∫e = static, so e = (static/P)·exp(−(I/P)·t).
    i1 = np.searchsorted(t, 1.0)
    assert e[i1] == pytest.approx(static / P * np.exp(-2.0 * t[i1]), rel=0.1)
    assert abs(e[-1]) < 0.01 * static / P
    # Its sign holds the pendulum up: at rest, integral and proportional torques carry the
    # static torque, the integral nearly all of it.
    assert pid.i * pid.integral + P * e[-1] == pytest.approx(static, rel=1e-3)
    assert pid.i * pid.integral > 0.99 * static


def test_the_integrals_one_step_lag_is_below_the_tracking_error():
    t1, q1, p1 = _pendulum(_swing, step=1e-3)
    t2, q2, p2 = _pendulum(_swing, step=1e-4)
    diff = np.abs(np.interp(t1, t2, q2) - q1).max()
    err = np.abs(_swing(t1) - q1)[t1 > 0.3].max()
    assert diff < 0.05 * err
    assert p1.integral == pytest.approx(p2.integral, rel=0.02, abs=1e-6)


def test_a_feedforward_of_the_static_torque_takes_the_proportional_error_away():
    """Held against gravity and the joint's spring by P alone, the pendulum sags by
    static / P; given that static torque as its feed-forward, it sags by nothing."""
    hold = 0.5
    static = MASS * 9810.0 * ARM * np.sin(hold) + K_JOINT * hold
    gains = (P, 0.0, 0.0)
    ref = lambda t: np.full_like(t, hold)   # noqa: E731
    t, q, _ = _pendulum(ref, gains=gains, end=0.5, start=hold)
    late = t > 0.3
    assert np.mean(hold - q[late]) == pytest.approx(static / P, rel=0.05)
    t, q, _ = _pendulum(ref, gains=gains, end=0.5, start=hold,
                        feedforward=lambda t: np.full_like(t, static))
    assert np.abs(hold - q[late]).max() < 0.01 * static / P
