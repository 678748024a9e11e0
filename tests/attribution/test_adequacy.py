"""The floor, the uncertainties and the fold agreement against closed forms."""

import math

import numpy as np
import pytest

from kneeexu.attribution.adequacy import (Floor, agreement, curvature_sd, response,
                                          sandwich_sd, uncertainty)
from kneeexu.attribution.fit import Linearisation, rss

N = 400
T = np.linspace(0.0, 2.0, N)
J = np.column_stack([np.ones(N), np.sin(np.pi * T)])
WIDE = (np.full(2, -100.0), np.full(2, 100.0), np.ones(2))


def _lin(r, p=np.zeros(2), jac=J):
    return Linearisation(p, r, jac, *WIDE)


def test_white_floor_is_the_chi_square_of_n_samples():
    f = Floor.white(N)
    assert (f.mean, f.scatter) == (N, pytest.approx(math.sqrt(2 * N)))
    assert not f.controlled and f.z(N + 2 * math.sqrt(2 * N)) == pytest.approx(2.0)


def test_controls_floor_is_their_mean_and_spread_never_below_chi_square():
    arts = [np.full(N, a) for a in (1.0, 1.5, 2.0)]  # sums of squares 400, 900, 1600
    f = Floor.from_controls(N, arts)
    assert f.mean == pytest.approx(2900 / 3)
    assert f.scatter == pytest.approx(np.std([400, 900, 1600], ddof=1))
    quiet = Floor.from_controls(N, [np.ones(N), np.ones(N)])
    assert quiet.scatter == pytest.approx(math.sqrt(2 * N))
    with pytest.raises(ValueError):
        Floor.from_controls(N, [np.ones(N)])


def test_curvature_sd_is_the_regression_standard_error():
    rng = np.random.default_rng(0)
    r = rng.normal(0.0, 2.0, N)
    lin = _lin(r)
    s2 = max(1.0, rss(r) / (N - 2))
    assert np.allclose(curvature_sd(lin), np.sqrt(np.diag(np.linalg.inv(J.T @ J)) * s2))


def test_response_is_the_least_squares_answer_to_an_added_residual():
    e = 0.3 * J[:, 0] - 0.7 * J[:, 1]
    assert np.allclose(response(_lin(np.zeros(N)), e), [-0.3, 0.7])


def test_sandwich_sees_a_residual_correlated_in_time():
    # A slow wave (one period over the motion) is one residual, not N independent ones.
    r = 0.5 * np.sin(2 * np.pi * T / 2.0 + 0.3) + np.random.default_rng(1).normal(0, 1, N)
    lin = _lin(r)
    assert sandwich_sd(lin, T)[0] > 2.0 * curvature_sd(lin)[0]


def test_uncertainty_with_controls_is_the_spread_of_their_fits():
    rng = np.random.default_rng(2)
    arts = [0.4 * rng.normal() * J[:, 1] + rng.normal(0, 1, N) for _ in range(12)]
    lin = _lin(np.zeros(N))
    sd, how = uncertainty(lin, Floor.from_controls(N, arts), T)
    spread = np.std([response(lin, a) for a in arts], axis=0, ddof=1)
    assert how == "scatter over the controls"
    assert np.allclose(sd, np.maximum(spread, curvature_sd(lin)))
    assert sd[1] > 3 * curvature_sd(lin)[1]  # the lab's own scatter, not the curvature's


def test_fold_fits_that_differ_beyond_their_spread_disagree():
    rng = np.random.default_rng(3)
    halves = {"halves": (T > 1.0).astype(int)}
    same = _lin(-(J @ [1.0, 2.0]) + rng.normal(0, 1, N))
    a, = agreement(same, halves, Floor.white(N), T, limit=3.0)
    assert a.ok and np.allclose(a.fold_values[0], [1.0, 2.0], atol=0.5)
    # The second half has another offset: each fold fits its own, far apart.
    step = np.where(T > 1.0, 3.0, 0.0)
    split = _lin(-(J @ [1.0, 2.0]) - step + rng.normal(0, 1, N))
    b, = agreement(split, halves, Floor.white(N), T, limit=3.0)
    assert not b.ok and b.ratio > 3.0
    # A scheme with an empty fold says nothing.
    assert agreement(same, {"none": np.zeros(N, int)}, Floor.white(N), T, 3.0) == []
