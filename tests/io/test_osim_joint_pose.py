"""Joint poses from .osim CustomJoint spatial transforms, checked by hand and against OpenSim."""

import numpy as np
import pytest

from kneeexu.io.osim import read_osim
from kneeexu.io.osim_joints import child_pose_in_parent_body

from .test_osim import opensim_model

KNEE_STATE = {"knee_flex_r": 0.5, "knee_add_r": 0.1, "knee_rot_r": 0.2,
              "knee_tx_r": 1.0, "knee_ty_r": 2.0, "knee_tz_r": 3.0}  # rad, mm


@pytest.fixture(scope="module")
def lenhart(jam_knee):
    return read_osim(jam_knee / "lenhart2015.osim")


def test_default_patella_pose_is_its_default_translation(lenhart):
    r, t = child_pose_in_parent_body(lenhart.joints["pf_r"])
    assert np.allclose(r, np.eye(3)) and np.allclose(t, [53.0, 5.0, 4.0])


def test_pure_flexion_is_a_rotation_about_the_joint_axis(lenhart):
    r, t = child_pose_in_parent_body(lenhart.joints["knee_r"], {"knee_flex_r": 0.3})
    assert np.allclose(t, 0.0)
    assert np.isclose(np.trace(r), 1 + 2 * np.cos(0.3))


@pytest.mark.peer
def test_knee_pose_matches_opensim(lenhart, jam_knee, tmp_path):
    osim = pytest.importorskip("opensim")
    m = opensim_model(osim, jam_knee / "lenhart2015.osim", tmp_path / "m.osim")
    s = m.initSystem()
    for name, v in KNEE_STATE.items():
        m.getCoordinateSet().get(name).setValue(s, v / 1000.0 if name.split("_")[1].startswith("t") else v, False)
    m.realizePosition(s)
    x = m.getBodySet().get("tibia_proximal_r").findTransformBetween(
        s, m.getBodySet().get("femur_distal_r"))
    r_peer = np.array([[x.R().get(i, j) for j in range(3)] for i in range(3)])
    t_peer = np.array([x.p().get(i) for i in range(3)]) * 1000.0
    r, t = child_pose_in_parent_body(lenhart.joints["knee_r"], KNEE_STATE)
    assert np.allclose(r, r_peer, atol=1e-12) and np.allclose(t, t_peer, atol=1e-9)
