"""Hertz contact with the Adams IMPACT damping ramp."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.tissues import hertz_contact as hz
from kneeexu.tissues.hertz_contact import CARTILAGE, MENISCUS_CARTILAGE, HertzParams


def test_source_constants():
    assert (CARTILAGE.stiffness, CARTILAGE.exponent, CARTILAGE.damping_max,
            CARTILAGE.damping_depth) == (327.0, 2.07, 5.0, 0.1)
    m = MENISCUS_CARTILAGE
    assert (m.stiffness, m.exponent, m.damping_max, m.damping_depth) == (19.0, 3.37, 0.1, 0.1)
    assert (hz.FOOT_GROUND.stiffness, hz.FOOT_GROUND.exponent, hz.FOOT_GROUND.damping_max) == \
        (50.0, 1.5, 0.1)
    assert hz.FOOT_BALL_GROUND.stiffness == 200.0


def test_hand_values_beyond_the_damping_depth():
    assert hz.force(0.2, 0.0, CARTILAGE) == pytest.approx(327.0 * 0.2 ** 2.07, rel=1e-12)
    assert hz.force(0.2, 3.0, CARTILAGE) == pytest.approx(327.0 * 0.2 ** 2.07 + 5.0 * 3.0,
                                                          rel=1e-12)
    assert hz.force(1.0, 2.0, MENISCUS_CARTILAGE) == pytest.approx(19.0 + 0.2, rel=1e-12)


def test_hand_value_half_way_up_the_damping_ramp():
    # s = 0.5: 3s² − 2s³ = 0.5 → B = 2.5 N·s/mm
    assert hz.damping_coefficient(0.05, CARTILAGE) == pytest.approx(2.5)
    assert hz.force(0.05, 4.0, CARTILAGE) == pytest.approx(327.0 * 0.05 ** 2.07 + 10.0, rel=1e-12)


def test_damping_step_endpoints():
    b = hz.damping_coefficient(np.array([-1.0, 0.0, 0.1, 0.15, 10.0]), CARTILAGE)
    np.testing.assert_allclose(b, [0.0, 0.0, 5.0, 5.0, 5.0], atol=1e-15)


def test_damping_step_is_c1_at_both_ends():
    h = 1e-7
    d = CARTILAGE.damping_depth
    b = lambda x: hz.damping_coefficient(x, CARTILAGE)  # noqa: E731
    slope_at_0 = (b(h) - b(0.0)) / h
    slope_below_d = (b(d) - b(d - h)) / h
    slope_above_d = (b(d + h) - b(d)) / h
    mid_slope = (b(0.5 * d + h) - b(0.5 * d - h)) / (2 * h)
    assert mid_slope == pytest.approx(1.5 * 5.0 / d, rel=1e-6)  # 6s(1−s)/d at s = 1/2
    # one-sided differences of a zero slope are O(h): 15·h/d² relative to the 75 of mid-ramp
    assert abs(slope_at_0) < 1e-5 * mid_slope and abs(slope_below_d) < 1e-5 * mid_slope
    assert slope_above_d == 0.0


def test_force_continuous_at_first_touch_even_when_approaching_fast():
    assert hz.force(0.0, 1e3, CARTILAGE) == 0.0
    # B(δ)·δ̇ ≈ 3·B_max·(δ/d)²·δ̇ near 0: vanishes with δ although δ̇ is large
    assert hz.force(1e-6, 1e3, CARTILAGE) == pytest.approx(
        327.0 * 1e-6 ** 2.07 + 5.0 * (3e-10 - 2e-15) * 1e3, rel=1e-9)
    assert hz.force(1e-9, 1e3, CARTILAGE) < 1e-11


def test_no_force_without_penetration():
    f = hz.force(np.array([-1.0, -1e-12, 0.0]), np.array([100.0, 100.0, 100.0]), CARTILAGE)
    np.testing.assert_array_equal(f, 0.0)
    np.testing.assert_array_equal(hz.force_derivatives(-0.5, 10.0, CARTILAGE), (0.0, 0.0))


def test_no_pulling_force_when_separating_fast():
    delta, rate = 0.2, -1000.0
    assert 327.0 * delta ** 2.07 + 5.0 * rate < 0.0
    assert hz.force(delta, rate, CARTILAGE) == 0.0
    assert hz.force_derivatives(delta, rate, CARTILAGE) == (0.0, 0.0)
    assert hz.force(delta, -1.0, CARTILAGE) == pytest.approx(327.0 * delta ** 2.07 - 5.0)


@pytest.mark.parametrize("params", [CARTILAGE, MENISCUS_CARTILAGE, hz.FOOT_GROUND])
@pytest.mark.parametrize("delta, rate", [(0.02, 5.0), (0.07, -0.3), (0.3, 2.0), (1.2, -1.0)])
def test_derivatives_match_finite_differences(params, delta, rate):
    dd, dr = hz.force_derivatives(delta, rate, params)
    h = 1e-7
    fd_d = (hz.force(delta + h, rate, params) - hz.force(delta - h, rate, params)) / (2 * h)
    fd_r = (hz.force(delta, rate + 1e-3, params) - hz.force(delta, rate - 1e-3, params)) / 2e-3
    assert dd == pytest.approx(fd_d, rel=1e-5)
    assert dr == pytest.approx(fd_r, rel=1e-8)


def test_derivative_finite_and_zero_at_zero_penetration():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dd, dr = hz.force_derivatives(np.array([0.0, 1e-300]), np.array([1.0, 1.0]), CARTILAGE)
    assert np.all(np.isfinite(dd)) and np.all(np.isfinite(dr))
    assert dd[0] == 0.0 and dr[0] == 0.0
    assert dd[1] == pytest.approx(0.0, abs=1e-12)


def test_vectorised_shapes():
    delta = np.linspace(-0.1, 0.5, 12).reshape(3, 4)
    assert hz.force(delta, 1.0, CARTILAGE).shape == (3, 4)
    dd, dr = hz.force_derivatives(delta, np.ones((3, 4)), CARTILAGE)
    assert dd.shape == dr.shape == (3, 4)
    assert isinstance(hz.force(0.1, 0.0, CARTILAGE), float)


def test_params_metadata_and_validation():
    meta = {f.name: f.metadata for f in dataclasses.fields(HertzParams)}
    assert meta["stiffness"]["positive"] and meta["damping_max"]["nonnegative"]
    assert meta["damping_depth"] == {"unit": "mm", "positive": True}
    with pytest.raises(InputError) as info:
        HertzParams(stiffness=10.0, exponent=0.8, damping_max=1.0)
    assert info.value.key == "exponent"
    with pytest.raises(InputError) as info:
        HertzParams(stiffness=10.0, exponent=2.0, damping_max=-1.0)
    assert info.value.key == "damping_max"
    with pytest.raises(InputError, match="N/mm\\^2.0"):
        HertzParams(stiffness=0.0, exponent=2.0, damping_max=1.0)
