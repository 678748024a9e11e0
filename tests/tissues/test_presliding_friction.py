import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.tissues import presliding_friction as pf

P = pf.SOURCE


def test_coefficient_keeps_the_source_transitions():
    assert pf.coefficient(0.0) == pytest.approx(0.8)
    assert pf.coefficient(100.0) == pytest.approx(0.8)
    assert pf.coefficient(550.0) == pytest.approx(0.75)       # cubic step midpoint
    assert pf.coefficient(1000.0) == pytest.approx(0.7)
    assert pf.coefficient(5000.0) == pytest.approx(0.7)


def test_force_never_exceeds_mu_n_and_opposes_the_slip():
    rng = np.random.default_rng(3)
    slip = rng.normal(scale=2.0, size=(500, 3))
    vel = rng.normal(scale=800.0, size=(500, 3))
    slip[:, 1] = vel[:, 1] = 0.0
    f = pf.force(slip, vel, 100.0)
    mu = pf.coefficient(np.linalg.norm(vel, axis=1))
    assert np.all(np.linalg.norm(f, axis=1) <= mu * 100.0 + 1e-12)
    s = slip + P.damping_time * vel
    assert np.all(np.einsum("ij,ij->i", f, s) <= 0.0)


def test_small_slip_is_a_spring_of_mu_n_over_delta():
    f = pf.force([1e-4, 0.0, 0.0], [0.0, 0.0, 0.0], 50.0)
    assert f[0] == pytest.approx(-0.8 * 50.0 / P.presliding * 1e-4, rel=1e-6)
    # Smooth through zero: the gradient from either side is the same.
    h = 1e-7
    left = (pf.force([0, 0, 0], [0, 0, 0], 50.0)[0] - pf.force([-h, 0, 0], [0, 0, 0], 50.0)[0]) / h
    right = (pf.force([h, 0, 0], [0, 0, 0], 50.0)[0] - pf.force([0, 0, 0], [0, 0, 0], 50.0)[0]) / h
    assert left == pytest.approx(right, rel=1e-6)


def test_stick_deflection_balances_the_load():
    d = pf.stick_deflection(0.6)
    assert -pf.force([d, 0, 0], [0, 0, 0], 10.0)[0] == pytest.approx(0.6 * 0.8 * 10.0)


def test_the_anchor_follows_a_sliding_point_only():
    limit = pf.SLIDE_DEFLECTIONS * P.presliding
    a = pf.slide_anchor([[0.0, 0, 0]], [[0.5 * limit, 0, 0]])
    np.testing.assert_allclose(a, [[0.0, 0, 0]])
    a = pf.slide_anchor([[0.0, 0, 0]], [[10.0, 0, 0]])
    np.testing.assert_allclose(a, [[10.0 - limit, 0, 0]])
    # Sliding friction is then within 0.5 % of μN.
    f = pf.force(np.array([limit, 0, 0]), np.array([2000.0, 0, 0]), 1.0)
    assert -f[0] == pytest.approx(0.7, rel=5e-3)


def test_transitions_out_of_order_are_refused():
    with pytest.raises(InputError, match="friction_velocity"):
        pf.PreslidingFriction(stiction_velocity=500.0, friction_velocity=100.0)
