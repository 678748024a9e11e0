"""Blankevoort 1991 ligament law: hand values, branches, damping, derivatives, inversion."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.tissues import blankevoort1991 as blk

K, L0, EPS1 = 2000.0, 50.0, 0.03  # N, mm, -


def length_at(eps, l0=L0):
    return l0 * (1.0 + np.asarray(eps, dtype=float))


def test_strain_is_engineering_strain():
    assert blk.strain(55.0, 50.0) == pytest.approx(0.1)
    assert blk.strain(45.0, 50.0) == pytest.approx(-0.1)


@pytest.mark.parametrize("eps, expected", [
    (-0.2, 0.0),
    (-1e-12, 0.0),
    (0.0, 0.0),
    (0.03, 0.25 * 2000.0 * 0.03**2 / 0.03),   # 15 N, middle of the toe
    (0.06, 2000.0 * 0.03),                    # 60 N = k·ε₁ where the branches meet
    (0.10, 2000.0 * (0.10 - 0.03)),           # 140 N, linear
])
def test_spring_force_hand_values(eps, expected):
    assert blk.spring_force(length_at(eps), L0, K, EPS1) == pytest.approx(expected, rel=1e-12,
                                                                          abs=1e-12)


def test_branches_meet_with_equal_value_and_slope_at_twice_eps1():
    l_t = length_at(2 * EPS1)
    toe = 0.25 * K * (2 * EPS1) ** 2 / EPS1
    linear = K * (2 * EPS1 - EPS1)
    assert toe == pytest.approx(linear) == pytest.approx(K * EPS1)
    h = 1e-4  # mm; the one-sided toe difference is off by K·h/(4ε₁L0²) ≈ 2e-5 relative
    below = (blk.spring_force(l_t, L0, K, EPS1) - blk.spring_force(l_t - h, L0, K, EPS1)) / h
    above = (blk.spring_force(l_t + h, L0, K, EPS1) - blk.spring_force(l_t, L0, K, EPS1)) / h
    assert below == pytest.approx(K / L0, rel=1e-4)
    assert above == pytest.approx(K / L0, rel=1e-7)
    assert blk.force_derivatives(l_t, 0.0, L0, K, EPS1)[0] == pytest.approx(K / L0, rel=1e-12)


def test_linear_region_has_slope_k_per_l0():
    f1 = blk.spring_force(length_at(0.08), L0, K, EPS1)
    f2 = blk.spring_force(length_at(0.15), L0, K, EPS1)
    assert (f2 - f1) / (length_at(0.15) - length_at(0.08)) == pytest.approx(K / L0, rel=1e-12)


def test_damping_uses_direction_coefficient_only_when_taut():
    taut, slack = length_at(0.04), length_at(-0.01)
    assert blk.damping_force(taut, 10.0, L0, 0.5, 0.01) == pytest.approx(5.0)
    assert blk.damping_force(taut, -10.0, L0, 0.5, 0.01) == pytest.approx(-0.1)
    assert blk.damping_force(slack, 10.0, L0, 0.5, 0.01) == 0.0
    assert blk.damping_force(slack, -10.0, L0, 0.5, 0.01) == 0.0
    assert blk.damping_force(L0, 10.0, L0, 0.5, 0.01) == 0.0  # ε = 0 is not taut
    # source defaults: 0.5 lengthening, 0.01 shortening
    assert blk.damping_force(taut, 2.0, L0) == pytest.approx(1.0)
    assert blk.damping_force(taut, -2.0, L0) == pytest.approx(-0.02)


def test_total_is_spring_plus_damping_when_positive():
    l, v = length_at(0.08), -30.0
    expected = K * (0.08 - EPS1) + 0.01 * v
    assert blk.force(l, v, L0, K, EPS1, 0.5, 0.01) == pytest.approx(expected, rel=1e-12)
    assert blk.force(l, 7.0, L0, K, EPS1, 0.5, 0.01) == pytest.approx(K * 0.05 + 3.5, rel=1e-12)


def test_total_never_pushes_when_fast_shortening_outweighs_a_barely_taut_spring():
    l, v = length_at(1e-4), -1e4  # spring ≈ 3e-4 N, damper −100 N
    assert blk.spring_force(l, L0, K, EPS1) > 0.0
    assert blk.damping_force(l, v, L0) < -blk.spring_force(l, L0, K, EPS1)
    assert blk.force(l, v, L0, K, EPS1) == 0.0
    assert blk.force_derivatives(l, v, L0, K, EPS1) == (0.0, 0.0)


def test_slack_bundle_carries_nothing_at_any_speed():
    f = blk.force(length_at(-0.05), np.array([-100.0, 0.0, 100.0]), L0, K, EPS1)
    np.testing.assert_array_equal(f, 0.0)


def test_vectorised_over_bundles_and_broadcasting():
    eps = np.array([-0.01, 0.0, 0.02, 0.06, 0.1])
    stiffness = np.array([1000.0, 2000.0, 3000.0, 4000.0, 5000.0])
    l0 = np.array([20.0, 30.0, 40.0, 50.0, 60.0])
    f = blk.force(length_at(eps, l0), np.zeros(5), l0, stiffness, EPS1)
    expected = [blk.spring_force(length_at(e, a), a, k, EPS1)
                for e, k, a in zip(eps, stiffness, l0)]
    assert f.shape == (5,)
    np.testing.assert_allclose(f, expected, rtol=1e-12)
    grid = blk.force(length_at(np.linspace(0, 0.1, 4))[None, :], np.array([[-1.0], [0.0], [1.0]]),
                     L0, K, EPS1)
    assert grid.shape == (3, 4)
    dl, dv = blk.force_derivatives(np.full((2, 3), 52.0), np.ones((2, 3)), L0, K, EPS1)
    assert dl.shape == dv.shape == (2, 3)
    assert isinstance(blk.force(52.0, 1.0, L0, K), float)


@pytest.mark.parametrize("ramp", [0.0, 0.01])
@pytest.mark.parametrize("eps, v", [(0.004, 3.0), (0.01, 3.0), (0.05, -2.0), (0.09, 5.0),
                                    (0.2, -40.0), (0.03, 0.5), (0.007, -0.5)])
def test_derivatives_match_finite_differences(eps, v, ramp):
    l = length_at(eps)
    args = (L0, K, EPS1, 0.5, 0.01, ramp)
    dl, dv = blk.force_derivatives(l, v, *args)
    # F is linear in l̇ on each side of l̇ = 0, so h_v can be large; h_l stays inside a branch.
    h_l, h_v = 1e-5, 1e-2 * abs(v)
    fd_l = (blk.force(l + h_l, v, *args) - blk.force(l - h_l, v, *args)) / (2 * h_l)
    fd_v = (blk.force(l, v + h_v, *args) - blk.force(l, v - h_v, *args)) / (2 * h_v)
    assert dl == pytest.approx(fd_l, rel=1e-6)
    assert dv == pytest.approx(fd_v, rel=1e-9)


def test_sharp_switch_is_the_source_law_and_ramp_makes_the_damper_continuous():
    v = 100.0
    just_taut, just_slack = length_at(1e-9), length_at(-1e-9)
    sharp = blk.damping_force(just_taut, v, L0) - blk.damping_force(just_slack, v, L0)
    assert sharp == pytest.approx(0.5 * v)  # the source's jump of c·l̇ at ε = 0
    smooth = (blk.damping_force(just_taut, v, L0, ramp=0.01)
              - blk.damping_force(just_slack, v, L0, ramp=0.01))
    assert abs(smooth) < 1e-12
    # quintic step: half way at half the ramp, full beyond it
    assert blk.damping_force(length_at(0.005), v, L0, ramp=0.01) == pytest.approx(0.25 * v)
    assert blk.damping_force(length_at(0.02), v, L0, ramp=0.01) == pytest.approx(0.5 * v)
    assert blk.damping_force(length_at(0.001), v, L0, ramp=0.01) == pytest.approx(
        0.5 * v * (10e-3 - 15e-4 + 6e-5))


def test_derivatives_are_zero_when_slack():
    assert blk.force_derivatives(length_at(-0.02), 5.0, L0, K, EPS1) == (0.0, 0.0)


def test_l0_for_force_round_trip_over_both_branches():
    rng = np.random.default_rng(7)
    l0 = rng.uniform(10.0, 60.0, 200)
    eps = rng.uniform(0.0, 0.25, 200)  # toe and linear
    stiffness = rng.uniform(150.0, 12500.0, 200)
    eps1 = rng.uniform(0.02, 0.05, 200)
    length = length_at(eps, l0)
    f = blk.spring_force(length, l0, stiffness, eps1)
    assert np.any(eps < 2 * eps1) and np.any(eps > 2 * eps1)
    np.testing.assert_allclose(blk.l0_for_force(length, f, stiffness, eps1), l0, rtol=1e-10)


def test_l0_for_force_hand_values_and_edge_cases():
    # toe: F = 15 N with k = 2000, ε₁ = 0.03 → ε = 2·sqrt(0.03·15/2000) = 0.03
    assert blk.l0_for_force(51.5, 15.0, K, EPS1) == pytest.approx(50.0, rel=1e-12)
    # linear: F = 140 N → ε = 0.07 + 0.03 = 0.1
    assert blk.l0_for_force(55.0, 140.0, K, EPS1) == pytest.approx(50.0, rel=1e-12)
    assert blk.l0_for_force(53.0, 60.0, K, EPS1) == pytest.approx(50.0, rel=1e-12)
    assert blk.l0_for_force(40.0, 0.0, K, EPS1) == 40.0  # just taut
    with pytest.raises(InputError, match="compressive"):
        blk.l0_for_force(40.0, [-1.0, 5.0], K, EPS1)
    with pytest.raises(InputError, match="length"):
        blk.l0_for_force(0.0, 5.0, K, EPS1)


def test_params_defaults_are_the_source_values_and_carry_units():
    p = blk.Blankevoort1991Params(stiffness=6200.0)
    assert (p.transition_strain, p.damping_lengthening, p.damping_shortening) == (0.03, 0.5, 0.01)
    meta = {f.name: f.metadata for f in dataclasses.fields(p)}
    assert meta["stiffness"] == {"unit": "N", "positive": True}
    assert meta["transition_strain"]["unit"] == "1" and meta["transition_strain"]["positive"]
    assert meta["damping_lengthening"] == {"unit": "N*s/mm", "nonnegative": True}
    assert meta["damping_shortening"] == {"unit": "N*s/mm", "nonnegative": True}
    assert meta["damping_ramp_strain"] == {"unit": "1", "nonnegative": True}
    assert p.damping_ramp_strain == 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.stiffness = 1.0


@pytest.mark.parametrize("kwargs, key", [
    ({"stiffness": 0.0}, "stiffness"),
    ({"stiffness": 100.0, "transition_strain": 0.0}, "transition_strain"),
    ({"stiffness": 100.0, "damping_shortening": -0.1}, "damping_shortening"),
    ({"stiffness": float("nan")}, "stiffness"),
])
def test_params_reject_out_of_range(kwargs, key):
    with pytest.raises(InputError) as info:
        blk.Blankevoort1991Params(**kwargs)
    assert info.value.key == key


def test_params_from_opensim_converts_transition_and_damping():
    p = blk.params_from_opensim(linear_stiffness=1000.0, transition_strain=0.06,
                                damping_coefficient=3.0, l0=20.0)
    assert p.stiffness == 1000.0
    assert p.transition_strain == pytest.approx(0.03)
    assert p.damping_lengthening == pytest.approx(0.15)  # 3 N·s/strain over 20 mm
    assert p.damping_shortening == 0.0
    assert p.damping_ramp_strain == 0.01
    with pytest.raises(InputError):
        blk.params_from_opensim(1000.0, 0.06, 3.0, 0.0)


# --- peer: opensim.Blankevoort1991Ligament (4.6) ----------------------------------------------
# One straight ligament from ground to a body on a slider along x, so the coordinate is the
# ligament length (m) and its speed the lengthening speed (m/s). OpenSim works in m, ours in mm;
# both use N and force per unit strain for the stiffness.

OS_K = 1000.0  # N per unit strain
OS_L0_M = 0.02  # m
OS_L0 = 20.0  # mm
C_OPENSIM = 3.0  # N·s per unit strain


def _ligament_model(opensim, damping_coefficient):
    model = opensim.Model()
    body = opensim.Body("slider_body", 1.0, opensim.Vec3(0), opensim.Inertia(1e-3))
    model.addBody(body)
    joint = opensim.SliderJoint("slider", model.getGround(), opensim.Vec3(0), opensim.Vec3(0),
                                body, opensim.Vec3(0), opensim.Vec3(0))
    model.addJoint(joint)
    lig = opensim.Blankevoort1991Ligament()
    lig.setName("lig")
    path = lig.updGeometryPath()
    path.appendNewPathPoint("origin", model.getGround(), opensim.Vec3(0))
    path.appendNewPathPoint("insertion", body, opensim.Vec3(0))
    lig.set_linear_stiffness(OS_K)
    lig.set_slack_length(OS_L0_M)
    lig.set_transition_strain(2.0 * EPS1)  # OpenSim's transition strain is the toe's end, 2ε₁
    lig.set_damping_coefficient(damping_coefficient)
    model.addForce(lig)
    state = model.initSystem()
    return model, state, joint.getCoordinate(), lig


def _evaluate(model, state, coord, lig, length_m, speed_m_s):
    coord.setValue(state, length_m)
    coord.setSpeedValue(state, speed_m_s)
    model.realizeVelocity(state)
    assert lig.getLength(state) == pytest.approx(length_m, rel=1e-14)
    return lig.getSpringForce(state), lig.getDampingForce(state), lig.getTotalForce(state)


# The dense start samples OpenSim's damper ramp (0–0.01 strain).
OS_STRAINS = np.concatenate([np.linspace(-0.05, 0.25, 61), np.linspace(0.0, 0.012, 13),
                             [EPS1, 2 * EPS1, 2 * EPS1 + 1e-9]])


@pytest.mark.peer
def test_spring_force_matches_opensim_over_a_strain_sweep():
    opensim = pytest.importorskip("opensim")
    model, state, coord, lig = _ligament_model(opensim, 0.0)
    ours_p = blk.params_from_opensim(lig.get_linear_stiffness(), lig.get_transition_strain(),
                                     lig.get_damping_coefficient(), OS_L0)
    for eps in OS_STRAINS:
        spring, _, total = _evaluate(model, state, coord, lig, OS_L0_M * (1 + eps), 0.0)
        length = OS_L0 * (1 + eps)
        ours = blk.spring_force(length, OS_L0, ours_p.stiffness, ours_p.transition_strain)
        assert ours == pytest.approx(spring, rel=1e-9, abs=1e-9), eps
        assert blk.force(length, 0.0, OS_L0, ours_p.stiffness, ours_p.transition_strain) == \
            pytest.approx(total, rel=1e-9, abs=1e-9)


@pytest.mark.peer
def test_total_force_with_damping_matches_opensim():
    opensim = pytest.importorskip("opensim")
    model, state, coord, lig = _ligament_model(opensim, C_OPENSIM)
    p = blk.params_from_opensim(OS_K, 2.0 * EPS1, C_OPENSIM, OS_L0)
    checked_damping = 0
    for eps in OS_STRAINS:
        for speed in (-0.5, -0.01, 0.0, 0.01, 0.5):  # m/s
            spring, damping, total = _evaluate(model, state, coord, lig, OS_L0_M * (1 + eps), speed)
            length, velocity = OS_L0 * (1 + eps), 1000.0 * speed
            ours_d = blk.damping_force(length, velocity, OS_L0, p.damping_lengthening,
                                       p.damping_shortening, p.damping_ramp_strain)
            ours = blk.force(length, velocity, OS_L0, p.stiffness, p.transition_strain,
                             p.damping_lengthening, p.damping_shortening, p.damping_ramp_strain)
            assert ours_d == pytest.approx(damping, rel=1e-9, abs=1e-9), (eps, speed)
            assert ours == pytest.approx(total, rel=1e-9, abs=1e-9), (eps, speed)
            checked_damping += damping > 0.0
    assert checked_damping > 50  # the sweep really exercised the damper
