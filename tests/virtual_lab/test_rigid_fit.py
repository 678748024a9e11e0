import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kneeexu.errors import InputError
from kneeexu.virtual_lab import fit_rigid, fit_track, localizer_cluster

NAMES = ["a", "b", "c", "d"]


def _known():
    rng = np.random.default_rng(3)
    local = rng.uniform(-30, 30, size=(4, 3))
    r = Rotation.random(random_state=7).as_matrix()
    t = np.array([120.0, -45.5, 300.25])
    return local, r, t, local @ r.T + t


def test_recovers_known_pose_exactly():
    local, r, t, obs = _known()
    r_fit, t_fit, rms = fit_rigid(local, obs)
    assert np.allclose(r_fit, r, atol=1e-9) and np.allclose(t_fit, t, atol=1e-9)
    assert rms < 1e-9 and np.isclose(np.linalg.det(r_fit), 1.0)


def test_recovers_known_pose_with_one_marker_missing():
    local, r, t, obs = _known()
    obs[2] = np.nan
    r_fit, t_fit, rms = fit_rigid(local, obs, NAMES)
    assert np.allclose(r_fit, r, atol=1e-9) and np.allclose(t_fit, t, atol=1e-9) and rms < 1e-9


def test_mirror_data_still_gives_proper_rotation():
    local, _, _, _ = _known()
    r_fit, _, rms = fit_rigid(local, local * np.array([1.0, 1.0, -1.0]))
    assert np.isclose(np.linalg.det(r_fit), 1.0) and rms > 0


def test_two_visible_markers_raise_naming_the_missing():
    local, _, _, obs = _known()
    obs[[1, 3]] = np.nan
    with pytest.raises(InputError, match=r"only 2 markers visible, missing: b, d"):
        fit_rigid(local, obs, NAMES)


def test_collinear_markers_raise():
    local = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    obs = local.copy()
    obs[3] = np.nan
    with pytest.raises(InputError, match="collinear"):
        fit_rigid(local, obs, NAMES)


def test_fit_track_marks_frames_with_too_few_markers():
    loc = localizer_cluster("F", "femur", (0, 0, 0), (0, 0, 1))
    local = loc.local()
    rots = Rotation.from_rotvec(np.outer(np.linspace(0, 1, 5), [0.2, -0.1, 0.5])).as_matrix()
    ts = np.outer(np.arange(5), [1.0, 2.0, 3.0])
    obs = np.einsum("nij,mj->nmi", rots, local) + ts[:, None, :]
    obs[1, :2] = np.nan  # 2 visible: unusable
    obs[3, 0] = np.nan  # 3 visible: still fine
    r, t, rms, ok = fit_track(local, obs, loc.names)
    assert ok.tolist() == [True, False, True, True, True]
    assert np.all(np.isnan(r[1])) and np.all(np.isnan(t[1])) and np.isnan(rms[1])
    assert np.allclose(r[ok], rots[ok], atol=1e-9) and np.allclose(t[ok], ts[ok], atol=1e-9)
