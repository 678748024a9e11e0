"""Muscle paths: straight pieces between path points; the anthropometric body's lengths from
lenhart2015.osim change with knee flexion as extensors and flexors must."""

import numpy as np
import pytest

from kneeexu.body import describe_body
from kneeexu.body.kinematics import segment_poses
from kneeexu.body.muscles import MusclePath, path_lengths
from kneeexu.scenario.body_schema import Body, Knees


def test_a_path_across_a_hinge_follows_the_law_of_cosines():
    model = describe_body(Body(knees=Knees(right="hinge"), muscles="none"))
    kjc = np.asarray(model.segments["shank_r"].origin)
    thigh_o = np.asarray(model.segments["thigh_r"].origin)
    # 100 mm above the knee centre on the thigh's front, 80 mm below it on the shank's.
    a, b = np.array([0.0, 100.0, 0.0]), np.array([0.0, -80.0, 0.0])
    m = MusclePath("test", (("thigh_r", tuple(kjc + a - thigh_o)), ("shank_r", tuple(b))),
                   1000.0, 100.0, 200.0)
    q = np.radians([0.0, -30.0, -90.0])
    n = len(q)
    poses = segment_poses(model, {"knee_r": q}, np.broadcast_to(np.eye(3), (n, 3, 3)),
                          np.tile(model.segments["pelvis"].origin, (n, 1)))
    expected = np.sqrt(100.0 ** 2 + 80.0 ** 2 + 2 * 100.0 * 80.0 * np.cos(q))
    np.testing.assert_allclose(path_lengths([m], poses)["test"], expected, rtol=1e-12)


@pytest.mark.shared_data
def test_lenhart_muscles_lengthen_and_shorten_with_knee_flexion(shared_data):
    model = describe_body(Body(knees=Knees(right="hinge")))
    assert len(model.muscles) == 44
    q = np.radians([0.0, -30.0])
    poses = segment_poses(model, {"knee_r": q}, np.broadcast_to(np.eye(3), (2, 3, 3)),
                          np.tile(model.segments["pelvis"].origin, (2, 1)))
    L = path_lengths(model.muscles, poses)
    arm = {k: (v[1] - v[0]) / np.radians(30.0) for k, v in L.items()}   # mm per rad
    # Knee extensors lengthen, flexors shorten, with moment arms of a few centimetres.
    for k in ("vasint_r", "vaslat_r", "vasmed_r", "recfem_r"):
        assert 20.0 < arm[k] < 70.0, k
    for k in ("bflh_r", "semiten_r", "semimem_r"):
        assert -70.0 < arm[k] < -15.0, k
    for k in ("soleus_r", "glmax1_r", "iliacus_r"):   # not crossing the knee
        assert abs(arm[k]) < 1e-9, k
