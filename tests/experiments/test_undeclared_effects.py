"""Undeclared effects on the real (tibiofemoral) knee: a truth run carries an effect the fitted
model is not told about, a virtual lab films it (0.3 mm marker noise, dropouts, 0.5 mm skin
artifact, TRC written and read back, localizers fitted per frame), and the loop must name the
effect, size it and cut the residual — or say "unexplained" for one outside its library.

Tolerances: measured on this set-up, the loop lands within 0.0002 strain, 0.5 N and 1 ms of
the truth (benchmarks/undeclared_effects.py); the tests allow 10 % of each truth."""

import pytest

from kneeexu import effects
from kneeexu.attribution import Settings, run_loop
from kneeexu.experiments.flexion_model import FlexionModel, tibia_trajectory
from kneeexu.experiments.virtual_kinematics import measure
from kneeexu.paths import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "undeclared_effects.yaml"
LOOP = FlexionModel(SCENARIO).scenario.experiment.loop


def _measure(tmp_path, truth_effects, **artifacts):
    truth = FlexionModel(SCENARIO)
    run = truth.run(effects.overrides(truth.scenario, truth_effects))
    t, r, p = tibia_trajectory(run)
    meas = measure(run.system.knee, t, r, p, tmp_path, **artifacts)
    meas.pop("tibia_flexion")  # prescribed: the same on both sides
    return meas


def _loop(meas):
    return run_loop(FlexionModel(SCENARIO), meas, Settings.from_scenario(LOOP),
                    progress=lambda _m: None)


@pytest.mark.parametrize("name,values,artifacts,tolerance", [
    ("prestrain_cruciates", {"strain": 0.03}, {}, {"strain": 0.003}),
    ("prestrain_collaterals", {"strain": -0.03}, {}, {"strain": 0.003}),
    # A load with a lateral part: a purely anterior 15 N load is named as cruciate pre-strain
    # (score 0.76) on this knee, whose cruciate sites lie within 2-8 mm of the flexion axis, so
    # both move the tibia anteriorly alone and the one-parameter effect wins by the penalty.
    ("tibial_load", {"anterior": 15.0, "lateral": 10.0}, {}, {"anterior": 1.5, "lateral": 1.5}),
    ("clock_offset", {"offset": 0.06}, {"clock_offset": 0.06}, {"offset": 0.006}),
])
def test_the_loop_names_and_sizes_the_hidden_effect(tmp_path, name, values, artifacts,
                                                     tolerance):
    model_effects = {} if effects.get(name).comparison else {name: values}
    res = _loop(_measure(tmp_path, model_effects, **artifacts))
    assert res.decision == "selected" and res.found == [name], res.rounds[0].candidates[:2]
    for p, tol in tolerance.items():
        assert res.chosen[name][p] == pytest.approx(values[p], abs=tol)
    rnd = res.rounds[0]
    assert rnd.rss_after < 0.35 * rnd.rss_before
    # The rest is skin artifact and noise: within twice the noise floor.
    assert rnd.rss_after < 2.0 * res.space.n
    worst = max(res.before, key=lambda k: res.before[k][1].rms / res.space.sigma[k])
    assert res.after[worst][1].rms < 0.6 * res.before[worst][1].rms


def test_soft_tissue_ringing_is_unexplained_not_misattributed(tmp_path):
    # 1.5 mm skin motion at 3 Hz on every marker: nothing in the library makes it.
    res = _loop(_measure(tmp_path, {}, wobble=(1.5, 3.0)))
    assert res.decision == "unexplained" and res.found == []
    periods = [s["dominant_period"] for s in res.signature if s["share"] > 0.15]
    assert periods and all(p == pytest.approx(1 / 3.0, rel=0.15) for p in periods)
