"""Forward kinematics against closed forms and against the built Exudyn model."""

import exudyn as exu
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kneeexu.body import describe_body
from kneeexu.body.kinematics import coordinates, point_positions, segment_poses
from kneeexu.body.parts import body_parts, posed
from kneeexu.mbs import build
from kneeexu.scenario.body_schema import Body, Knees


@pytest.fixture(scope="module")
def model():
    return describe_body(Body(knees=Knees(right="hinge", left="spherical")))


def _one(model, angles):
    eye = np.eye(3)[None]
    return segment_poses(model, {k: np.atleast_1d(v) for k, v in angles.items()}, eye,
                         np.array([model.segments["pelvis"].origin]))


def test_zero_angles_give_the_build_pose(model):
    poses = _one(model, {})
    for name, seg in model.segments.items():
        np.testing.assert_allclose(poses[name][1][0], seg.origin, atol=1e-9)
        np.testing.assert_allclose(poses[name][0][0], np.eye(3), atol=1e-12)


def test_hip_flexion_swings_the_knee_forward_about_the_hip(model):
    q = np.radians(30.0)
    poses = _one(model, {"hip_r_flexion": q})
    hjc, kjc = (np.asarray(model.landmarks[k]) for k in ("HJC_r", "KJC_r"))
    expected = hjc + Rotation.from_rotvec([0, 0, q]).apply(kjc - hjc)
    np.testing.assert_allclose(poses["shank_r"][1][0], expected, atol=1e-9)
    assert expected[0] > hjc[0]           # forward
    knee_site = point_positions(poses, "thigh_r", model.sites["thigh_r/knee"].point)[0]
    np.testing.assert_allclose(knee_site, expected, atol=1e-9)


def test_the_builder_reads_back_the_angles_forward_kinematics_used(model):
    rng = np.random.default_rng(11)
    angles = {name: float(rng.uniform(-0.6, 0.6)) for name, _ in coordinates(model)}
    root_r = Rotation.from_rotvec([0.1, -0.3, 0.2]).as_matrix()[None]
    poses = segment_poses(model, {k: np.array([v]) for k, v in angles.items()}, root_r,
                          np.array([[100.0, 900.0, -50.0]]))
    bp = body_parts(model, floor=False)
    parts = posed(bp.parts, {k: (r[0], t[0]) for k, (r, t) in poses.items()})
    mbs = exu.SystemContainer().AddSystem()
    handles = build(mbs, parts, sensors=False)
    from kneeexu.mbs.joints import joint_angle
    for name, q in angles.items():
        assert joint_angle(mbs, handles[name]) == pytest.approx(q, abs=1e-9), name
    # Every constraint is satisfied at that pose: the revolute joints' position error is 0.
    for h in handles.joints.values():
        err = mbs.GetObjectOutput(h.joint, exu.OutputVariableType.DisplacementLocal)
        assert np.linalg.norm(err) < 1e-9
