"""TRC marker files: round trips in every unit, NaN gaps, unit conversion, clear errors."""

from __future__ import annotations

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.io.markers import MarkerData
from kneeexu.io.trc import read_trc, write_trc

HEAD = ("PathFileType\t4\t(X/Y/Z)\tt.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
        "OrigNumFrames\n"
        "100\t100\t{n}\t2\t{units}\t100\t1\t{n}\n"
        "Frame#\tTime\tKNEE\t\t\tANKLE\t\t\n"
        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
        "\n")
ROWS = ["1\t0.00\t1.5\t2\t3\t4\t5\t6", "2\t0.01\t\t\t\t4.5\t5\t6", "3\t0.02\tnan\t1\t1\t7\t8\t9"]


def _file(tmp_path, rows=ROWS, units="m", n=None, name="t.trc"):
    p = tmp_path / name
    p.write_text(HEAD.format(n=len(rows) if n is None else n, units=units) + "\n".join(rows) + "\n")
    return p


def _data():
    rng = np.random.default_rng(1)
    pos = rng.uniform(-1500, 1500, (5, 3, 3))
    pos[1, 0] = np.nan
    pos[3, 2, 1] = np.nan
    return MarkerData(np.arange(5) / 200.0, pos, ["R.Knee", "L.Knee", "S2"], 200.0)


def test_metres_read_as_mm_with_nan_gaps(tmp_path):
    d = read_trc(_file(tmp_path, units="m"))
    assert d.names == ["KNEE", "ANKLE"] and d.rate == 100.0
    np.testing.assert_allclose(d.time, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(d.marker("KNEE")[0], [1500.0, 2000.0, 3000.0])
    np.testing.assert_allclose(d.marker("ANKLE")[1], [4500.0, 5000.0, 6000.0])
    assert np.isnan(d.marker("KNEE")[1]).all()  # empty fields are gaps, not 0
    assert np.isnan(d.positions[2, 0, 0]) and d.positions[2, 0, 1] == 1000.0
    np.testing.assert_array_equal(d.gaps(), [[False, False], [True, False], [True, False]])


@pytest.mark.parametrize("units,scale", [("mm", 1.0), ("cm", 10.0), ("m", 1000.0)])
def test_units_hand_values(tmp_path, units, scale):
    d = read_trc(_file(tmp_path, units=units))
    assert d.positions[0, 0, 0] == pytest.approx(1.5 * scale)


@pytest.mark.parametrize("units,raw", [("mm", 1.0), ("cm", 0.1), ("m", 0.001)])
def test_round_trip_each_unit(tmp_path, units, raw):
    d = _data()
    p = write_trc(tmp_path / f"rt_{units}.trc", d, units=units)
    first_row = p.read_text().splitlines()[6].split("\t")
    assert float(first_row[2]) == pytest.approx(d.positions[0, 0, 0] * raw)
    back = read_trc(p)
    assert back.names == d.names and back.rate == d.rate
    np.testing.assert_allclose(back.time, d.time)
    np.testing.assert_allclose(back.positions, d.positions, rtol=1e-8)  # NaN compared as NaN
    np.testing.assert_array_equal(back.gaps(), d.gaps())
    assert not np.any(back.positions == 0.0)


def test_gap_written_as_empty_field(tmp_path):
    p = write_trc(tmp_path / "g.trc", _data())
    row = p.read_text().splitlines()[7].split("\t")  # frame 2, marker 1 is a gap
    assert row[2:5] == ["", "", ""]


def test_real_trc(jam_knee):
    d = read_trc(jam_knee / "overground_17.trc")
    assert d.positions.shape == (515, 40, 3) and d.rate == 200.0
    assert d.names[:2] == ["R.Shoulder", "R.Clavicle"]
    np.testing.assert_allclose(np.diff(d.time), 0.005, atol=1e-9)
    assert 500 < np.nanmax(np.abs(d.positions)) < 5000  # a lab in mm, not m


def test_marker_data_validation():
    d = _data()
    with pytest.raises(KeyError, match="'HIP'.*available: R.Knee, L.Knee, S2"):
        d.marker("HIP")
    with pytest.raises(ValueError, match="strictly increasing"):
        MarkerData([0.0, 0.0], np.zeros((2, 1, 3)), ["A"], 100)
    with pytest.raises(ValueError, match="shape"):
        MarkerData([0.0, 0.1], np.zeros((2, 2, 3)), ["A"], 100)
    with pytest.raises(ValueError, match="unique.*'A'"):
        MarkerData([0.0, 0.1], np.zeros((2, 2, 3)), ["A", "A"], 100)


@pytest.mark.parametrize("kwargs,rows,pattern", [
    ({"units": "inch"}, ROWS, r"key 'Units': unknown units 'inch'"),
    ({"n": 5}, ROWS, r"NumFrames says 5 but 3 rows"),
    ({}, ROWS[:1] + ["2\t0.01\t1\t2\t3\t4"], r"line 8: wrong number of fields.*expected 8"),
    ({}, ROWS[:2] + ["3\t0.02\t1\tabc\t1\t7\t8\t9"], r"line 9: non-numeric value in column 'KNEE.Y'"),
    ({}, ROWS[::-1], r"strictly increasing"),
])
def test_malformed_names_file_and_place(tmp_path, kwargs, rows, pattern):
    p = _file(tmp_path, rows=rows, name="bad.trc", **kwargs)
    with pytest.raises(InputError, match=pattern) as e:
        read_trc(p)
    assert str(p) in str(e.value)


def test_not_a_trc(tmp_path):
    p = tmp_path / "x.trc"
    p.write_text("hello\n1\n2\n3\n4\n5\n")
    with pytest.raises(InputError, match=r"x\.trc: line 1: not a TRC file"):
        read_trc(p)


def test_write_unknown_unit(tmp_path):
    with pytest.raises(InputError, match="unknown units 'ft'"):
        write_trc(tmp_path / "u.trc", _data(), units="ft")
