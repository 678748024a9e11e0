"""The rigid-tendon Hill muscle against hand values of Thelen 2003's curves."""

import math

import pytest

from kneeexu.tissues.hill_rigid_tendon import (HillMuscle, active_force_length,
                                               passive_force_length)


def test_the_curves_at_their_anchors():
    assert active_force_length(1.0) == 1.0
    assert active_force_length(1.5) == pytest.approx(math.exp(-0.25 / 0.45))
    assert passive_force_length(1.0) == 0.0 and passive_force_length(0.7) == 0.0
    assert passive_force_length(1.6) == pytest.approx(1.0)  # 60 % strain: Fmax


def test_a_parallel_fibred_muscle_at_its_optimal_length_pulls_activation_times_fmax():
    m = HillMuscle(1000.0, 100.0, 200.0, 0.0, 0.02)
    assert m.fiber(300.0) == pytest.approx((1.0, 1.0))
    assert m.force(300.0) == pytest.approx(20.0)
    # 20 % longer: less active force, some passive force.
    expected = 1000.0 * (0.02 * math.exp(-0.04 / 0.45)
                         + (math.exp(4 * 0.2 / 0.6) - 1) / (math.exp(4) - 1))
    assert m.force(320.0) == pytest.approx(expected)


def test_pennation_keeps_the_fibres_thickness_and_tilts_the_force():
    alpha0 = math.radians(30.0)
    m = HillMuscle(1000.0, 100.0, 200.0, alpha0, 0.02)
    along = 100.0 * math.cos(alpha0)  # at optimal fibre length
    l_norm, cos_a = m.fiber(200.0 + along)
    assert l_norm == pytest.approx(1.0) and cos_a == pytest.approx(math.cos(alpha0))
    assert m.force(200.0 + along) == pytest.approx(20.0 * math.cos(alpha0))


def test_a_unit_shorter_than_its_tendon_pulls_nothing():
    assert HillMuscle(1000.0, 100.0, 200.0, 0.1, 0.02).force(150.0) == 0.0
