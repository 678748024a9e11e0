"""C3D marker files via ezc3d: round trip, NaN gaps, POINT:UNITS honoured, clear errors."""

from __future__ import annotations

import ezc3d
import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.io.c3d import read_c3d, write_c3d
from kneeexu.io.markers import MarkerData


def _data(t0=0.0):
    rng = np.random.default_rng(2)
    pos = rng.uniform(-1500, 1500, (6, 2, 3))
    pos[2, 1] = np.nan
    pos[4, 0, 2] = np.nan  # one NaN coordinate makes the whole point a gap
    return MarkerData(t0 + np.arange(6) / 100.0, pos, ["R.Knee", "L.Knee"], 100.0)


def _raw(path, pts, units="mm", residuals=None, labels=("A", "B")):
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [50.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = labels
    c["parameters"]["POINT"]["UNITS"]["value"] = [units]
    full = np.ones((4,) + pts.shape[1:])
    full[:3] = pts
    c["data"]["points"] = full
    if residuals is not None:
        c["data"]["meta_points"]["residuals"] = residuals
    c.write(str(path))
    return path


@pytest.mark.parametrize("t0", [0.0, 0.25])
def test_round_trip_keeps_nan_gaps(tmp_path, t0):
    d = _data(t0)
    back = read_c3d(write_c3d(tmp_path / "rt.c3d", d))
    assert back.names == d.names and back.rate == 100.0
    np.testing.assert_allclose(back.time, d.time, atol=1e-9)
    expected = d.positions.copy()
    expected[d.gaps()] = np.nan
    np.testing.assert_allclose(back.positions, expected, atol=1e-3)  # C3D stores float32
    np.testing.assert_array_equal(back.gaps(), d.gaps())
    raw = ezc3d.c3d(str(tmp_path / "rt.c3d"))
    assert raw["parameters"]["POINT"]["UNITS"]["value"] == ["mm"]


def test_units_metres_times_1000_and_zero_points_are_gaps(tmp_path):
    pts = np.zeros((3, 2, 3))
    pts[:, 0, :] = [[0.1], [0.2], [0.3]]  # marker A at (0.1, 0.2, 0.3) m in every frame
    pts[:, 1, 1] = [0.5, 0.5, 0.5]  # marker B seen only in frame 1; zeros elsewhere are gaps
    d = read_c3d(_raw(tmp_path / "m.c3d", pts, units="m"))
    assert d.rate == 50.0
    np.testing.assert_allclose(d.time, [0.0, 0.02, 0.04])
    np.testing.assert_allclose(d.marker("A"), [[100.0, 200.0, 300.0]] * 3, rtol=1e-6)
    np.testing.assert_allclose(d.marker("B")[1], [500.0] * 3, rtol=1e-6)
    np.testing.assert_array_equal(d.gaps()[:, 1], [True, False, True])


def test_negative_residual_is_gap(tmp_path):
    pts = np.full((3, 1, 4), 7.0)
    res = np.zeros((1, 1, 4))
    res[0, 0, 2] = -1.0
    d = read_c3d(_raw(tmp_path / "r.c3d", pts, residuals=res, labels=("A",)))
    np.testing.assert_array_equal(d.gaps()[:, 0], [False, False, True, False])
    assert np.isnan(d.positions[2, 0]).all()


def test_unknown_units(tmp_path):
    p = _raw(tmp_path / "inch.c3d", np.ones((3, 2, 2)), units="inch")
    with pytest.raises(InputError, match=r"inch\.c3d: key 'POINT:UNITS': unknown units 'inch'"):
        read_c3d(p)


def test_garbage_and_missing_file(tmp_path):
    p = tmp_path / "junk.c3d"
    p.write_bytes(b"not a c3d" * 20)
    with pytest.raises(InputError, match=r"junk\.c3d: not a readable C3D file"):
        read_c3d(p)
    with pytest.raises(InputError, match=r"absent\.c3d: no such C3D file"):
        read_c3d(tmp_path / "absent.c3d")


def test_write_rejects_non_uniform_time(tmp_path):
    d = MarkerData([0.0, 0.01, 0.05], np.zeros((3, 1, 3)), ["A"], 100.0)
    with pytest.raises(InputError, match=r"nu\.c3d: key 'time'.*uniform samples at 100 Hz"):
        write_c3d(tmp_path / "nu.c3d", d)
