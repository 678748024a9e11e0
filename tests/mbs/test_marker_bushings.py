"""Marker bushings damp the velocity relative to their moving marker, not the absolute one."""

import exudyn as exu
import numpy as np
import pytest

from kneeexu.mbs import assemble_system, build, run_dynamic, solver_settings
from kneeexu.mbs.marker_bushings import MarkerAnchors, add_marker_bushings
from kneeexu.parts import Parts, RigidBodySpec

SPEED = np.array([1300.0, 0.0, 200.0])   # mm/s: walking speed
POINTS = np.array([[50.0, 0.0, 0.0], [0.0, 60.0, 0.0], [0.0, 0.0, 40.0]])


def _run(marker_speed):
    body = RigidBodySpec("segment", 5e-3, inertia=np.eye(3) * 10.0, velocity=tuple(SPEED))
    mbs = exu.SystemContainer().AddSystem()
    handles = build(mbs, Parts(bodies=(body,)), gravity=(0, 0, 0), assemble=False)
    time = np.linspace(0.0, 0.5, 51)
    record = POINTS[None] + time[:, None, None] * marker_speed
    bushings = add_marker_bushings(mbs, [(f"m{j}", handles["segment"], p)
                                         for j, p in enumerate(POINTS)], 10.0, 1.0, record[0])
    assemble_system(mbs, handles)
    anchors = MarkerAnchors(mbs, bushings, time, record)

    def pre_step(mbs, t):
        anchors(t)
        return True

    mbs.SetPreStepUserFunction(pre_step)
    data = run_dynamic(mbs, solver_settings(0.5, 1e-3), handles).sensor_data
    return data


def test_a_marker_moving_with_its_segment_feels_no_force():
    data = _run(SPEED)
    v = data["segment/velocity"][:, 1:]
    np.testing.assert_allclose(v, np.broadcast_to(SPEED, v.shape), atol=1e-6)
    np.testing.assert_allclose(data["segment/position"][-1, 1:], 0.5 * SPEED, atol=1e-6)


def test_a_lagging_segment_is_pulled_along():
    data = _run(SPEED * 1.1)   # the markers run 10 % ahead
    assert data["segment/velocity"][-1, 1] == pytest.approx(1.1 * SPEED[0], rel=2e-3)
