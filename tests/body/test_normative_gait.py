import numpy as np
import pytest

from kneeexu.body import describe_body
from kneeexu.body.kinematics import point_positions, segment_poses
from kneeexu.body.normative_gait import KEYPOINTS, STANCE, _floor_points, curve, normative_walk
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


def test_the_stance_foot_neither_slides_nor_leaves_the_floor(walk_and_feet):
    _, walk, pts = walk_and_feet
    phase = walk.time / 1.1
    for side, shift in (("_r", 0.0), ("_l", 0.5)):
        mid = (np.mod(phase - shift, 1.0) > 0.2) & (np.mod(phase - shift, 1.0) < 0.35)
        feet = np.stack([p for k, p in pts.items() if side in k], axis=1)
        low = feet[mid, :, 1].min(axis=1)
        assert np.all(np.abs(low + 3.0) < 0.5)   # on the floor, 3 mm sink (the default)
        # The lowest point barely moves forward in mid stance.
        j = np.argmin(feet[mid, :, 1], axis=1)
        x = feet[mid][np.arange(mid.sum()), j, 0]
        assert np.ptp(x) < 5.0


def test_the_swing_foot_clears_the_floor(walk_and_feet):
    _, walk, pts = walk_and_feet
    phase = np.mod(walk.time / 1.1, 1.0)
    swing = (phase > STANCE + 0.05) & (phase < 0.97)
    right = np.stack([p for k, p in pts.items() if "_r" in k], axis=1)[swing, :, 1].min(axis=1)
    assert right.min() > -3.0 + 2.0
