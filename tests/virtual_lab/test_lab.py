import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kneeexu.errors import InputError
from kneeexu.io.c3d import read_c3d
from kneeexu.io.trc import read_trc
from kneeexu.virtual_lab import (Localizer, Realism, localizer_cluster, marker_trajectories,
                                 misplaced, record)


def _motion(n=201, duration=1.0):
    """Femur still at the lab origin; tibia flexing 0..60 deg about z and sliding along x."""
    time = np.linspace(0.0, duration, n)
    ang = np.radians(60.0) * 0.5 * (1 - np.cos(np.pi * time / duration))
    r_tib = Rotation.from_rotvec(np.outer(ang, [0, 0, 1.0])).as_matrix()
    t_tib = np.stack([5.0 * time, -20.0 + 0 * time, 0 * time], axis=-1)
    poses = {"femur": (np.tile(np.eye(3), (n, 1, 1)), np.zeros((n, 3))),
             "tibia": (r_tib, t_tib)}
    locs = [localizer_cluster("F", "femur", (40, 100, 0), (1, 0, 0)),
            misplaced(localizer_cluster("T", "tibia", (40, -100, 0), (1, 0, 0)), (3, 0, 0),
                      (0, 5, 0))]
    driver = 2 * ang / np.radians(60.0) - 1
    return time, poses, locs, driver


def test_marker_trajectories_exact():
    time, poses, locs, _ = _motion(n=5)
    data = marker_trajectories(time, poses, locs)
    assert data.names == ["F1", "F2", "F3", "F4", "T1", "T2", "T3", "T4"]
    r, t = poses["tibia"]
    p = locs[1].markers["T3"]
    assert np.allclose(data.marker("T3")[3], r[3] @ p + t[3])
    assert np.allclose(data.marker("F2"), locs[0].markers["F2"])


def test_resampling_of_linear_motion(tmp_path):
    # A marker moving linearly at (10, -4, 2) mm/s, truth at 7 irregular samples over 0.3 s:
    # at 20 Hz the lab sees frames at 0.05 s steps from time[0] = 0.1 to <= 0.4.
    time = np.array([0.1, 0.13, 0.2, 0.25, 0.31, 0.38, 0.4])
    n = len(time)
    poses = {"femur": (np.tile(np.eye(3), (n, 1, 1)),
                       np.outer(time - 0.1, [10.0, -4.0, 2.0]) + [1, 2, 3])}
    loc = Localizer("P", "femur", {"P1": (0.0, 0.0, 0.0)})
    rec = record(time, poses, [loc], rate=20.0, out_dir=tmp_path, stem="lin", formats=("trc",))
    assert np.allclose(rec.data.time, [0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4])
    expected = np.outer(rec.data.time - 0.1, [10.0, -4.0, 2.0]) + [1, 2, 3]
    assert np.allclose(rec.data.marker("P1"), expected, atol=1e-12)
    assert rec.data.rate == 20.0


@pytest.mark.parametrize("units", ["mm", "m"])
def test_record_round_trip(tmp_path, units):
    time, poses, locs, driver = _motion()
    realism = Realism(noise_sd=0.3, dropout_rate=1.0, dropout_duration=0.05, skin_artifact=2.0,
                      seed=9)
    rec = record(time, poses, locs, rate=100.0, realism=realism, driver=driver, out_dir=tmp_path,
                 stem="walk", units=units)
    assert set(rec.paths) == {"trc", "c3d"}
    gaps = rec.data.gaps()
    assert gaps.any() and rec.truth["realism"]["gaps"]
    for data, atol in ((read_trc(rec.paths["trc"]), 1e-6), (read_c3d(rec.paths["c3d"]), 1e-3)):
        assert data.names == rec.data.names
        assert np.allclose(data.time, rec.data.time, atol=1e-9)
        assert np.array_equal(data.gaps(), gaps)
        assert np.allclose(data.positions[~gaps], rec.data.positions[~gaps], rtol=0, atol=atol)
    truth = json.loads(rec.truth_path.read_text())
    assert truth == json.loads(json.dumps(rec.truth))
    assert truth["rate"] == 100.0 and truth["marker_names"] == rec.data.names
    assert truth["localizers"][1]["markers"]["T1"] == locs[1].markers["T1"].tolist()
    assert set(truth["realism"]["artifact_directions"]) == set(rec.data.names)


def test_record_rejects_bad_input(tmp_path):
    time, poses, locs, _ = _motion(n=11)
    kw = dict(out_dir=tmp_path, stem="x")
    with pytest.raises(InputError, match="unknown output format"):
        record(time, poses, locs, rate=100.0, formats=("csv",), **kw)
    with pytest.raises(InputError, match="rate"):
        record(time, poses, locs, rate=0.0, **kw)
    with pytest.raises(InputError, match="'patella', which has no pose"):
        record(time, poses, [localizer_cluster("P", "patella", (0, 0, 0), (1, 0, 0))],
               rate=100.0, **kw)
    assert not list(tmp_path.iterdir())  # nothing written on a refused call
