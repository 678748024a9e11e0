"""OpenSim .mot/.sto tables: round trip with NaN, header checks, real JAM files, clear errors."""

from __future__ import annotations

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.io.mot import Table, read_mot, write_mot

GOOD = ("knee\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\nendheader\n"
        "time\tknee_angle_r\thip_flexion_r\n"
        "0.0\t10\t20\n0.01\t11.5\tNaN\n0.02\t13\t22\n")


def _file(tmp_path, text, name="bad.mot"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_read_hand_file(tmp_path):
    t = read_mot(_file(tmp_path, GOOD, "good.mot"))
    assert t.in_degrees is True and t.header["name"] == "knee" and t.header["version"] == "1"
    np.testing.assert_allclose(t.time, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(t.column("knee_angle_r"), [10, 11.5, 13])
    assert np.isnan(t.columns["hip_flexion_r"][1])
    with pytest.raises(KeyError, match="'ankle'.*available: knee_angle_r, hip_flexion_r"):
        t.column("ankle")


@pytest.mark.parametrize("suffix,deg", [(".mot", True), (".sto", False), (".mot", None)])
def test_round_trip_keeps_nan(tmp_path, suffix, deg):
    rng = np.random.default_rng(3)
    cols = {"knee_angle_r": rng.normal(size=7), "pelvis_tx": rng.normal(size=7)}
    cols["knee_angle_r"][[0, 4]] = np.nan
    t = Table(np.linspace(0, 0.6, 7), cols, deg, {"name": "trial", "DataType": "double"})
    back = read_mot(write_mot(tmp_path / f"rt{suffix}", t))
    assert list(back.columns) == list(cols) and back.in_degrees is deg
    assert back.header["DataType"] == "double" and back.header["nRows"] == "7"
    np.testing.assert_allclose(back.time, t.time)
    for k in cols:
        np.testing.assert_allclose(back.columns[k], cols[k], rtol=1e-11)  # NaN stays NaN
    assert np.isnan(back.columns["knee_angle_r"][[0, 4]]).all()


@pytest.mark.parametrize("text,pattern", [
    (GOOD.replace("endheader\n", ""), r"missing 'endheader'"),
    (GOOD.replace("nRows=3", "nRows=4"), r"key 'nRows': nRows says 4 but the file has 3 rows"),
    (GOOD.replace("nColumns=3", "nColumns=2"), r"key 'nColumns': nColumns says 2 but .* 3 columns"),
    (GOOD.replace("11.5", "abc"), r"line 9: non-numeric value in column 'knee_angle_r' row 2"),
    (GOOD.replace("0.02\t13\t22", "0.02\t13"), r"line 10: wrong number of fields.*expected 3"),
    (GOOD.replace("inDegrees=yes", "inDegrees=maybe"), r"key 'inDegrees'.*yes or no"),
    (GOOD.replace("time\t", "t\t"), r"line 7: first column must be 'time'"),
    (GOOD.replace("nRows=3", "nRows=three"), r"key 'nRows': not an integer"),
])
def test_malformed_names_file_and_place(tmp_path, text, pattern):
    p = _file(tmp_path, text)
    with pytest.raises(InputError, match=pattern) as e:
        read_mot(p)
    assert str(p) in str(e.value)


def test_old_style_header_and_trailing_tabs(tmp_path):
    text = ("cyclic\ndatacolumns 2\ndatarows 2\nwrap\nendheader\n\n"
            "   time\t  knee_flex_r\t\n   0.0\t  5.0\t\n   0.5\t  6.0\t\n")
    t = read_mot(_file(tmp_path, text, "old.mot"))
    assert t.header == {"name": "cyclic", "datacolumns": "2", "datarows": "2", "wrap": ""}
    np.testing.assert_allclose(t.column("knee_flex_r"), [5.0, 6.0])
    with pytest.raises(InputError, match="datarows says 3"):
        read_mot(_file(tmp_path, text.replace("datarows 2", "datarows 3"), "old2.mot"))


KFEC_COLUMNS = ["knee_flex_r", "ankle_flex_r"] + [
    f"tibia_r_{q}" for q in ("force_px", "force_py", "force_pz", "force_vx", "force_vy",
                             "force_vz", "torque_x", "torque_y", "torque_z")]


@pytest.mark.parametrize("name", ["kfec_elastic.mot", "kfec_halfhz.mot", "kfec_inertia.mot"])
def test_real_kfec_mot(jam_knee, name):
    t = read_mot(jam_knee / name)
    assert list(t.columns) == KFEC_COLUMNS
    assert len(t.time) == int(t.header["datarows"]) == 501
    assert np.all(np.diff(t.time) > 0) and t.time[0] == 0.0 and t.time[-1] == pytest.approx(5.0)
    np.testing.assert_allclose(np.diff(t.time), 0.01, atol=1e-9)  # 100 Hz
    assert t.in_degrees is None  # old-style header declares no inDegrees
    knee = t.column("knee_flex_r")
    assert knee.min() == pytest.approx(5.0) and knee.max() == pytest.approx(45.0)  # degrees
    assert np.all(t.column("ankle_flex_r") == -20.0)


def test_real_grf_mot(jam_knee):
    t = read_mot(jam_knee / "overground_17_grf.mot")
    assert t.in_degrees is False and len(t.time) == int(t.header["nRows"]) == 5150
    assert len(t.columns) + 1 == int(t.header["nColumns"]) == 28  # nColumns counts time
    assert {"ground_force_1_vy", "ground_force_2_px", "ground_torque_3_z"} <= set(t.columns)
    assert np.all(np.diff(t.time) > 0)
    assert np.isfinite(np.column_stack(list(t.columns.values()))).all()


@pytest.mark.parametrize("kind", ["elastic", "inertia", "passive"])
def test_real_sto_has_stale_nrows(jam_knee, kind):
    path = jam_knee / f"{kind}_body_transformations.sto"
    with pytest.raises(InputError, match="nRows says 48 but the file has 60 rows"):
        read_mot(path)
    t = read_mot(path, strict=False)
    assert len(t.time) == 60 and len(t.columns) + 1 == int(t.header["nColumns"]) == 49
    np.testing.assert_allclose(t.time, np.arange(1, 61))  # frame numbers, not seconds
    assert "femur_distal_r_T11" in t.columns
