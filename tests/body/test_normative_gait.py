import numpy as np
import pytest

from kneeexu.body import describe_body
from kneeexu.body.kinematics import point_positions, segment_poses
from kneeexu.body.normative_gait import (KEYPOINTS, STANCE, SWING_CLEARANCE, _floor_points,
                                         curve, normative_walk)
from kneeexu.body.normative_stance import HEEL_RISE, SWING_WINDOW
from kneeexu.scenario.body_schema import Body


@pytest.fixture(scope="module")
def walk_and_feet():
    model = describe_body(Body())
    walk = normative_walk(model, cycles=1.0)
    poses = segment_poses(model, walk.angles, walk.pelvis_rotation, walk.pelvis_position)
    pts = {f"{s}{p}": point_positions(poses, s, p) for s, p in _floor_points(model)}
    return model, walk, pts


def test_curves_pass_through_their_keypoints():
    for name, kps in KEYPOINTS.items():
        for pct, deg in kps:
            assert curve(name, pct / 100.0) == pytest.approx(deg, abs=1e-9)


def test_the_walk_is_a_human_walk(walk_and_feet):
    _, walk, _ = walk_and_feet
    # Normal adult walking: about 1.1-1.5 m/s, strides about 1.2-1.5 m (Perry & Burnfield).
    assert 1.0e3 < walk.speed < 1.5e3 and 1.1e3 < walk.stride < 1.6e3
    excursion = np.ptp(walk.pelvis_position[:, 1])
    assert 20.0 < excursion < 70.0    # vertical pelvis excursion, mm


def _feet(pts, side):
    return np.stack([p for k, p in pts.items() if f"_{side}(" in k], axis=1)   # (N, P, 3)


def test_the_stance_foot_neither_slides_nor_leaves_the_floor(walk_and_feet):
    _, walk, pts = walk_and_feet
    phase = walk.time / 1.1
    dt = walk.time[1] - walk.time[0]
    for side, shift in (("r", 0.0), ("l", 0.5)):
        p = np.mod(phase - shift, 1.0)
        feet = _feet(pts, side)
        # Foot flat: every floor point of the foot at the 3 mm sink (the default), within
        # the roll the inclined ankle axis leaves (about a millimetre across the foot).
        flat = (p > 0.12) & (p < 0.30)
        assert np.all(np.abs(feet[flat, :, 1] + 3.0) < 1.5)
        # Over the whole stance, a point on the floor stays put: it creeps (median below
        # 8 mm/s) and, as it lifts, turns with the foot, far below the 100 mm/s of the
        # source's stiction transition; the ball's, under the toe joint the forefoot turns
        # about, from heel rise on excepted.
        stance = p[:-1] < STANCE
        on = (feet[:-1, :, 1] < -2.9) & (feet[1:, :, 1] < -2.9) & stance[:, None]
        ball = np.array(["skin_ball" in k for k in pts if f"_{side}(" in k])
        on[np.ix_(p[:-1] > HEEL_RISE, ball)] = False
        slide = np.linalg.norm((feet[1:] - feet[:-1])[:, :, [0, 2]], axis=2) / dt
        assert on.sum() > 0.4 * stance.sum()
        assert np.median(slide[on]) < 8.0 and slide[on].max() < 35.0
        # The support rolls from heel to toe: it ends at the toe tip, far in front of the heel.
        first = feet[np.argmax(stance), :, 0].min()
        assert feet[np.flatnonzero(stance)[-1], :, 0].max() - first > 150.0


def test_the_swing_foot_clears_the_floor_and_lands_on_its_heel(walk_and_feet):
    _, walk, pts = walk_and_feet
    phase = np.mod(walk.time / 1.1, 1.0)
    right = _feet(pts, "r")[:, :, 1].min(axis=1)
    lo, hi = SWING_WINDOW
    mid = (phase > lo) & (phase < hi)
    assert right[mid].min() > SWING_CLEARANCE - 1.0
    swing = phase > STANCE
    # Never deeper than the stance foot sinks (3 mm, and the roll of the inclined ankle axis).
    assert right[swing].min() > -3.0 - 1.5


def test_the_walk_implies_a_ground_force_a_body_can_give(walk_and_feet):
    # Whole-body centre of mass from the segments' masses and poses: m (a + g) is the ground
    # force this walk needs. Perry's angles with a rolling support need −1.5 to +10 BW; a
    # normal walk gives 0.7–1.2 BW vertically and ±0.2–0.25 BW fore-aft (Keller et al. 1996;
    # Kirtley, BE522 notes). Ours stays in wider bounds, and positive.
    model, walk, _ = walk_and_feet
    poses = segment_poses(model, walk.angles, walk.pelvis_rotation, walk.pelvis_position)
    mass = sum(s.mass for s in model.segments.values())
    com = sum(s.mass * point_positions(poses, n, s.com)
              for n, s in model.segments.items()) / mass
    dt = walk.time[1] - walk.time[0]
    acc = np.gradient(np.gradient(com, dt, axis=0), dt, axis=0)[5:-5] / 9810.0
    vertical, fore_aft = 1.0 + acc[:, 1], acc[:, 0]
    t = walk.time[5:-5]
    strike = np.abs(np.mod(t + 0.275, 0.55) - 0.275) < 0.05   # within 50 ms of a heel strike
    assert 0.55 < vertical[~strike].min() and vertical[~strike].max() < 1.45
    assert 0.0 < vertical.min() and vertical.max() < 2.0    # the swing foot landing (1.8)
    assert np.abs(fore_aft).max() < 0.7
    assert abs(vertical.mean() - 1.0) < 0.02                 # a level walk
