"""Hand-computed residual metrics, alignment, clock offset, units and NaN handling."""

import math

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.residuals import Series, align, binned, compare, find_clock_offset, metrics
from kneeexu.residuals.compare import internal_unit

A, W = 20.0, 2 * np.pi  # amplitude [deg], 1 Hz
T = np.arange(400) / 200.0  # two whole periods, endpoint excluded: mean 0, var A²/2 exactly


def sine(t, amp=A, offset=0.0, unit="deg", name="flexion", shift=0.0):
    return Series(name, unit, t, amp * np.sin(W * (t + shift)) + offset)


def test_series_validation_and_internal_units():
    s = Series("x", "m", [0, 1, 2], [1.0, np.nan, 2.0])
    i = s.to_internal()
    assert i.unit == "mm" and i.values[0] == 1000.0 and np.isnan(i.values[1])
    d = Series("f", "deg", [0, 1], [180.0, 90.0]).to_internal()
    assert d.unit == "rad" and np.allclose(d.values, [np.pi, np.pi / 2])
    assert internal_unit("kN") == "N" and internal_unit("%") == "1"
    with pytest.raises(InputError, match="strictly increasing"):
        Series("x", "mm", [0, 2, 1], [0, 0, 0])
    with pytest.raises(InputError, match="differ in shape"):
        Series("x", "mm", [0, 1, 2], [0, 0])
    with pytest.raises(InputError, match="NaN or inf"):
        Series("x", "mm", [0, np.inf], [0, 0])
    with pytest.raises(InputError, match="unknown unit"):
        Series("x", "furlong", [0, 1], [0, 0])


@pytest.mark.parametrize("b", [0.5, -2.0])
def test_constant_offset_closed_form(b):
    m = metrics(align(sine(T, offset=b), sine(T)))
    d = m.as_dict()
    assert d["unit"] == "deg" and d["n"] == len(T)
    assert d["rms"] == pytest.approx(abs(b), rel=1e-12)
    assert d["bias"] == pytest.approx(b, rel=1e-12)
    assert d["peak"] == pytest.approx(abs(b), rel=1e-12)
    assert m.r2 == pytest.approx(1 - b ** 2 / (A ** 2 / 2), rel=1e-12)
    # internal values are in rad
    assert m.rms == pytest.approx(math.radians(abs(b)), rel=1e-12)


def test_scaled_sinusoid_closed_form():
    k = 1.1
    a = align(sine(T, amp=k * A), sine(T))
    m = metrics(a, "deg").as_dict()
    assert m["rms"] == pytest.approx((k - 1) * A / math.sqrt(2), rel=1e-10)
    assert m["bias"] == pytest.approx(0.0, abs=1e-10)
    assert m["peak"] == pytest.approx((k - 1) * A, rel=1e-10)
    assert m["r2"] == pytest.approx(1 - (k - 1) ** 2, rel=1e-10)
    assert math.sin(W * m["t_peak_s"]) ** 2 == pytest.approx(1.0)


def test_r2_nan_for_constant_measurement():
    t = np.linspace(0, 1, 11)
    m = metrics(align(Series("c", "N", t, t), Series("c", "N", t, np.ones_like(t))))
    assert math.isnan(m.r2)


@pytest.mark.parametrize("h_pred,h_meas", [(1e-3, 2e-2), (2e-2, 1e-3)])
def test_resampling_matches_analytic_to_interpolation_error(h_pred, h_meas):
    b = 0.3
    tp = np.arange(0, 2 + h_pred / 2, h_pred)
    tm = np.arange(0.0031, 1.99, h_meas)  # off-grid measurement clock
    d = metrics(align(sine(tp, offset=b), sine(tm))).as_dict()
    err = A * W ** 2 * h_pred ** 2 / 8  # bound on the linear interpolation error [deg]
    assert abs(d["bias"] - b) <= err
    assert abs(d["rms"] - b) <= err
    assert d["dropped_outside"] == 0


def test_linear_signal_resampled_exactly():
    tp = np.linspace(0, 1, 7)
    tm = np.linspace(0, 1, 101)
    a = align(Series("x", "mm", tp, 3 * tp + 1), Series("x", "mm", tm, 3 * tm + 1))
    assert np.allclose(a.residual, 0.0, atol=1e-12) and len(a.time) == 101


def test_find_clock_offset_recovers_shift():
    d, step = 0.037, 0.01
    tp = np.arange(-0.5, 2.5, 1e-3)
    pred = sine(tp, shift=d)  # prediction leads the measurement by d
    meas = sine(np.arange(0, 2, 5e-3))
    c = find_clock_offset(pred, meas, max_shift=0.1, step=step)
    assert abs(c - d) <= step / 10
    assert metrics(align(pred, meas, clock_offset=c)).as_dict()["rms"] < 0.05
    assert metrics(align(pred, meas)).as_dict()["rms"] > 1.0


def test_rad_prediction_vs_deg_measurement_same_as_deg_deg():
    t = np.linspace(0, 2, 301)
    meas = sine(t)
    pred_deg = Series("flexion", "deg", t, 1.05 * meas.values + 0.7)
    pred_rad = Series("flexion", "rad", t, np.radians(pred_deg.values))
    a = metrics(align(pred_deg, meas)).as_dict("deg")
    b = metrics(align(pred_rad, meas)).as_dict("deg")
    for key in ("rms", "bias", "peak", "t_peak_s", "r2", "n"):
        assert a[key] == pytest.approx(b[key], rel=1e-12)


def test_dimension_mismatch_names_channel():
    t = np.linspace(0, 1, 5)
    with pytest.raises(InputError, match="varus") as e:
        align(Series("varus", "mm", t, t), Series("varus", "deg", t, t))
    assert "mm" in str(e.value) and "deg" in str(e.value)
    with pytest.raises(InputError, match="valgus"):
        compare({"valgus": Series("v", "N", t, t)}, {"valgus": Series("v", "deg", t, t)})


def test_nan_gaps_and_out_of_span_dropped_and_counted():
    tm = np.arange(0.0, 11.0)
    vm = tm.copy()
    vm[3] = np.nan
    tp = np.arange(2.0, 8.01, 0.5)
    vp = tp.copy()
    vp[tp == 6.0] = np.nan  # spoils the measurement sample at 6
    vp[tp == 7.5] = np.nan  # lies between samples 7 and 8, which are nodes: both kept
    a = align(Series("x", "mm", tp, vp), Series("x", "mm", tm, vm))
    assert a.dropped_outside == 4  # t = 0, 1, 9, 10
    assert a.dropped_nan == 2  # measured NaN at 3, predicted NaN at 6
    assert list(a.time) == [2, 4, 5, 7, 8]
    assert np.allclose(a.residual, 0.0)
    m = metrics(a)
    assert (m.n, m.dropped_outside, m.dropped_nan) == (5, 4, 2)


def test_window_and_too_small_overlap():
    t = np.linspace(0, 10, 101)
    a = align(sine(t), sine(t), window=(2.0, 4.0))
    assert a.time[0] == pytest.approx(2.0) and a.time[-1] == pytest.approx(4.0)
    assert len(a.time) == 21
    with pytest.raises(InputError, match=r"fewer than 3.*\[0, 10\].*\[9\.9, 19\.9\]"):
        align(sine(t), sine(t + 9.9))


def test_binned_locates_localized_bias():
    t = np.linspace(0, 1, 1001)
    meas = Series("force", "N", t, np.zeros_like(t))
    bump = np.where((t >= 0.4) & (t < 0.6), 5.0, 0.0)
    a = align(Series("force", "N", t, bump), meas)
    bins = binned(a, a.time, [0, 0.2, 0.4, 0.6, 0.8, 1.0])
    worst = max(range(len(bins)), key=lambda k: bins[k][3])
    assert worst == 2
    lo, hi, n, rms, bias = bins[2]
    assert (lo, hi, n) == (0.4, 0.6, 200) and rms == pytest.approx(5.0) and bias == 5.0
    assert all(b[3] == 0.0 for k, b in enumerate(bins) if k != 2)
    assert sum(b[2] for b in bins) == len(t)
    # by a flexion Series in deg: converted to rad, resampled onto the aligned clock
    flex = Series("flexion", "deg", t, 100 * t)
    edges = np.radians([0, 40, 60, 100])
    by_flex = binned(a, flex, edges)
    assert by_flex[1][2] == 200 and by_flex[1][4] == pytest.approx(5.0)
    with pytest.raises(InputError):
        binned(a, a.time[:-1], [0, 1])


def test_compare_reports_missing_and_display_units():
    t = np.linspace(0, 2, 201)
    pred = {"flexion": Series("flexion", "rad", t, np.radians(sine(t).values + 1.0)),
            "force": Series("force", "N", t, 1000 + 0 * t), "only_model": sine(t)}
    meas = {"flexion": sine(t), "force": Series("force", "kN", t, 0.9 + 0 * t),
            "only_lab": sine(t)}
    res = compare(pred, meas, display_units={"force": "N"})
    assert set(res) == {"flexion", "force"}
    assert res.missing_predicted == ["only_lab"] and res.missing_measured == ["only_model"]
    assert res.missing == ["only_lab", "only_model"]
    a, m = res["flexion"]
    assert m.as_dict()["bias"] == pytest.approx(1.0) and m.unit == "deg"
    d = res["force"][1].as_dict()
    assert d["unit"] == "N" and d["bias"] == pytest.approx(100.0)
    with pytest.raises(InputError, match="display unit"):
        compare(pred, meas, display_units={"force": "deg"})
