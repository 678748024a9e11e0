"""Candidate effects: neutral values change nothing, values change exactly what they name."""

import pytest

from kneeexu import effects, scenario
from kneeexu.errors import InputError
from kneeexu.paths import PROJECT_ROOT

FLEXION = PROJECT_ROOT / "scenarios" / "knee_passive_flexion.yaml"
JW = PROJECT_ROOT / "scenarios" / "gait_normal_jw.yaml"


@pytest.fixture(scope="module")
def base():
    return scenario.load(FLEXION)


@pytest.mark.parametrize("name", [n for n, e in effects.EFFECTS.items() if e.level == "knee"])
def test_neutral_values_leave_the_scenario_as_it_is(base, name):
    ov = effects.get(name).overrides(base)
    assert scenario.to_plain(scenario.load(FLEXION, overrides=ov)) == scenario.to_plain(base)


@pytest.mark.parametrize("name", [n for n, e in effects.EFFECTS.items() if e.level == "gait"])
def test_gait_effects_are_neutral_on_a_walk_and_refused_on_a_knee(base, name, gc4_jw):
    walk = scenario.load(JW)
    ov = effects.get(name).overrides(walk)
    assert scenario.to_plain(scenario.load(JW, overrides=ov)) == scenario.to_plain(walk)
    with pytest.raises(InputError, match="gait forward dynamics") as err:
        effects.get(name).overrides(base)
    assert "experiment.kind" in str(err.value)


def test_prestrain_shortens_the_group_through_reference_strain_or_l0(base):
    ov = effects.get("prestrain_cruciates").overrides(base, {"strain": 0.05})
    sc = scenario.load(FLEXION, overrides=ov)
    for name in effects.GROUPS["cruciates"]:
        assert sc.ligaments.bundles[name].reference_strain == pytest.approx(0.05)
    assert sc.ligaments.bundles["LCL_A"] == base.ligaments.bundles["LCL_A"]
    # A bundle with an explicit l0 (a calibrated scenario) is shortened directly.
    calibrated = scenario.load(FLEXION, overrides={"ligaments": {"bundles": {"ACL_AM": {"l0": 33.0}}}})
    ov = effects.get("prestrain_cruciates").overrides(calibrated, {"strain": 0.05})
    sc = scenario.load(FLEXION, overrides=effects._merge(
        {"ligaments": {"bundles": {"ACL_AM": {"l0": 33.0}}}}, ov))
    assert sc.ligaments.bundles["ACL_AM"].l0 == pytest.approx(33.0 / 1.05)


def test_contact_stiffness_and_tone_scale(base):
    sc = scenario.load(FLEXION, overrides=effects.overrides(
        base, {"contact_stiffness": {"scale": 2.0}, "quadriceps_tone": {"scale": 0.5}}))
    kinds = set()
    for name, pair in sc.contacts.items():
        key = "stiffness" if hasattr(pair.law, "stiffness") else "youngs_modulus"
        kinds.add(key)
        assert getattr(pair.law, key) == pytest.approx(2.0 * getattr(base.contacts[name].law, key))
    assert kinds == {"stiffness", "youngs_modulus"}  # Hertz pairs and the spines' foundation
    assert sc.knee.quadriceps.force_per_line == pytest.approx(3.75)


def test_a_comparison_effect_leaves_the_model_alone(base):
    clock = effects.get("clock_offset")
    assert clock.comparison and clock.overrides(base, {"offset": 0.1}) == {}
    assert clock.values({"offset": 0.1}) == {"offset": 0.1}


def test_bad_values_are_refused_with_the_effect_and_bounds(base):
    with pytest.raises(InputError, match="out of bounds") as err:
        effects.get("prestrain_horns").overrides(base, {"strain": 0.5})
    assert "prestrain_horns.strain" in str(err.value)
    with pytest.raises(InputError, match="no parameter"):
        effects.get("contact_stiffness").values({"factor": 2.0})
    with pytest.raises(InputError, match="unknown effect"):
        effects.get("gravity_off")
    # Two effects changing the same values are refused, not stacked.
    two = dict(effects.EFFECTS)
    dup = effects.Effect("stiff_again", "same values again", two["contact_stiffness"].parameters,
                         two["contact_stiffness"].build)
    effects.EFFECTS["stiff_again"] = dup
    try:
        with pytest.raises(InputError, match="both change"):
            effects.overrides(base, {"contact_stiffness": {"scale": 2.0},
                                     "stiff_again": {"scale": 1.5}})
    finally:
        del effects.EFFECTS["stiff_again"]


def test_parameter_counts_are_declared():
    # The attribution penalises free parameters: every effect states how many it has.
    assert all(e.n_parameters >= 1 for e in effects.EFFECTS.values())
    assert effects.get("prestrain_collaterals").n_parameters == 1


def test_new_model_effects_change_what_they_name(base):
    sc = scenario.load(FLEXION, overrides=effects.overrides(base, {
        "tibial_load": {"anterior": 12.0, "lateral": -3.0},
        "capsule_and_corners": {"scale": 0.7}}))
    assert sc.experiment.tibial_force == pytest.approx((12.0, 0.0, -3.0))
    assert sc.ligaments.extra_strands.stiffness_scale == pytest.approx(0.7)
    # The patellar tendon may be lengthened by up to 20 % (patella alta), ligaments by 8 %.
    assert effects.get("prestrain_patellar_tendon").parameters[0].lower == -0.2
    assert effects.get("prestrain_cruciates").parameters[0].lower == -0.08


def test_comparison_effects_adjust_the_predictions_not_the_model(base):
    import numpy as np

    from kneeexu.residuals import Series

    t = np.linspace(0.0, 1.0, 11)
    pred = {"tibia_anterior": Series("tibia_anterior", "mm", t, np.zeros(11)),
            "tibia_internal_rotation": Series("tibia_internal_rotation", "deg", t, np.zeros(11)),
            "patella_lateral": Series("patella_lateral", "mm", t, np.zeros(11))}
    shifted = effects.get("clock_offset").adjusted(pred, {"offset": 0.05})
    assert np.allclose(shifted["tibia_anterior"].time, t + 0.05)
    frame = effects.get("tibial_frame_offset")
    assert frame.overrides(base, {"anterior": 1.0}) == {}
    out = frame.adjusted(pred, {"anterior": 1.5, "internal_rotation": np.radians(2.0)})
    assert np.allclose(out["tibia_anterior"].values, 1.5)
    assert np.allclose(out["tibia_internal_rotation"].values, 2.0)  # the channel is in deg
    assert out["patella_lateral"] is pred["patella_lateral"]
    # A model effect leaves the predictions alone.
    assert effects.get("contact_stiffness").adjusted(pred, {"scale": 2.0}) == pred


def test_gait_effects_change_the_muscles_they_name(gc4_jw):
    base = scenario.load(JW)
    sc = scenario.load(JW, overrides=effects.overrides(
        base, {"co_contraction": {"share": 0.04}, "muscle_gains": {"scale": 0.5},
               "stabiliser": {"scale": 0.5}}))
    st = sc.experiment.fd.stabiliser
    assert st.stiffness == pytest.approx(0.5 * base.experiment.fd.stabiliser.stiffness)
    assert st.rotational_stiffness == pytest.approx(
        0.5 * base.experiment.fd.stabiliser.rotational_stiffness)
    assert st.damping == base.experiment.fd.stabiliser.damping
    m = sc.experiment.fd.muscles
    assert dict(m.tone) == {name: pytest.approx(0.04) for name in effects.KNEE_FLEXORS}
    # Half the gains: full force at twice the length error.
    assert m.full_force_error == pytest.approx(2.0 * base.experiment.fd.muscles.full_force_error)


def test_the_implant_offset_moves_load_between_the_dishes_total_unchanged():
    import numpy as np

    from kneeexu.residuals import Series

    t = np.linspace(0.0, 1.0, 5)
    pred = {f"tray_{p}": Series(f"tray_{p}", "N", t, np.full(5, v))
            for p, v in (("medial", 600.0), ("lateral", 400.0), ("total", 1000.0))}
    shift = effects.get("implant_ml_offset")
    assert shift.comparison
    # By hand: lines of action at ±21.4 mm; a centre of pressure 2.14 mm more medial moves
    # 1000 N · 2.14 / 42.8 = 50 N from the lateral dish to the medial one.
    out = shift.adjusted(pred, {"medial": 2.14})
    assert np.allclose(out["tray_medial"].values, 650.0)
    assert np.allclose(out["tray_lateral"].values, 350.0)
    assert out["tray_total"] is pred["tray_total"]
    assert shift.adjusted(pred, {"medial": 0.0}) == pred


def test_model_part_and_adjusted_split_the_chosen_effects():
    import numpy as np

    from kneeexu.residuals import Series

    chosen = {"contact_stiffness": {"scale": 2.0}, "clock_offset": {"offset": 0.1}}
    assert effects.model_part(chosen) == {"contact_stiffness": {"scale": 2.0}}
    t = np.linspace(0.0, 1.0, 3)
    pred = {"x": Series("x", "mm", t, np.zeros(3))}
    assert np.allclose(effects.adjusted(pred, chosen)["x"].time, t + 0.1)
