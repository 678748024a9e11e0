"""Undeclared effects on the real (tibiofemoral) knee: a truth run carries a change the fitted
model is not told about, a virtual lab films it (0.3 mm marker noise, dropouts, 0.5 mm skin
artifact, TRC written and read back, localizers fitted per frame), and the loop, its floor set
by nothing-hidden controls (docs/residual_loop_rules.md), must name the effect and size it —
or, for a change outside its library, say "unexplained" or "partly explained", never "found"
(unless the fitted candidate reproduces the film as well as the truth does: indistinguishable).

Tolerances: the tests allow 10 % of each truth (benchmarks/undeclared_effects.py measures the
loop on 40 drawn in-library cases, the collateral pre-strain among them)."""

import numpy as np
import pytest

from kneeexu import scenario
from kneeexu.attribution import Settings
from kneeexu.experiments.loop_cases import (Case, Lab, draw_out_of_library, judge,
                                            nothing_hidden)
from kneeexu.paths import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "undeclared_effects.yaml"
# Out-of-library kinds and sizes: drawn once from this seed, fixed before the first run.
OUT_OF_LIBRARY_SEED = 20261223


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    return Lab(SCENARIO, tmp_path_factory.mktemp("lab"))


@pytest.fixture(scope="module")
def settings(lab):
    return Settings.from_scenario(lab.model.scenario.experiment.loop)


@pytest.mark.parametrize("name,values,tolerance", [
    ("prestrain_cruciates", {"strain": 0.03}, {"strain": 0.003}),
    # A load with a lateral part: a purely anterior 15 N load is named as cruciate pre-strain
    # on this knee, whose cruciate sites lie within 2-8 mm of the flexion axis, so both move
    # the tibia anteriorly alone and the one-parameter effect wins by the penalty.
    ("tibial_load", {"anterior": 15.0, "lateral": 10.0}, {"anterior": 1.5, "lateral": 1.5}),
    ("clock_offset", {"offset": 0.06}, {"offset": 0.006}),
])
def test_the_loop_names_and_sizes_the_hidden_effect(lab, settings, name, values, tolerance):
    case = Case(name, "in-library", 11, effects={name: values})
    res, ss_truth = lab.run(case, settings)
    assert res.decision == "found" and res.found == [name], res.outcome
    for p, tol in tolerance.items():
        assert res.chosen[name][p] == pytest.approx(values[p], abs=tol)
    rnd = res.rounds[0]
    assert rnd.rss_after < 0.35 * rnd.rss_before
    # The rest is skin artifact and noise: at the floor the controls set, and no worse than
    # the truth itself leaves.
    assert rnd.z_after <= settings.significance and rnd.selected.agrees
    assert rnd.rss_after <= ss_truth + settings.significance * res.floor.scatter
    sel = rnd.selected
    for p in tolerance:  # the truth inside the stated uncertainty (3 sigma: one case)
        assert abs(res.chosen[name][p] - values[p]) <= 3.0 * sel.uncertainty[p]
    worst = max(res.before, key=lambda k: res.before[k][1].rms / res.space.sigma[k])
    assert res.after[worst][1].rms < 0.6 * res.before[worst][1].rms
    assert judge(case, res, ss_truth).verdict == "ok"


@pytest.mark.parametrize("case", draw_out_of_library(
    np.random.default_rng(OUT_OF_LIBRARY_SEED), 4, scenario.load(SCENARIO)),
    ids=lambda c: c.label)
def test_a_change_outside_the_library_is_not_found(lab, settings, case):
    res, ss_truth = lab.run(case, settings)
    verdict = judge(case, res, ss_truth)
    assert verdict.verdict != "WRONG", verdict.text
    if res.decision != "found":
        assert res.found == [] and not res.outcome.startswith("found")
        if res.chosen:
            assert res.outcome.startswith("partly explained: ")


@pytest.mark.parametrize("case", nothing_hidden([11], [0.3, 0.6]), ids=lambda c: c.label)
def test_nothing_hidden_selects_nothing_at_two_noise_levels(lab, settings, case):
    res, _ = lab.run(case, settings)
    assert res.decision == "within noise" and res.chosen == {}, res.outcome
    assert res.floor.controlled


def test_soft_tissue_ringing_is_unexplained_not_misattributed(lab, settings):
    # 3 mm skin motion at 3 Hz on every marker: nothing in the library makes it. (At 1.5 mm
    # its sum of squares is within the lab's own seed-to-seed scatter: z = 1.5, "within
    # noise"; docs/residual_loop_rules.md.)
    res, _ = lab.run(Case("ringing 3 mm, 3 Hz", "out-of-library", 11, wobble=(3.0, 3.0)),
                     settings)
    assert res.decision == "unexplained" and res.found == []
    # The ringing at 3 Hz, or its sidebands: the localizer fit modulates it with the 0.5 Hz
    # flexion cycle (measured: 0.30-0.41 s on the channels that carry it).
    periods = [s["dominant_period"] for s in res.signature if s["share"] > 0.15]
    assert periods and all(1 / 3.6 <= p <= 1 / 2.4 for p in periods)
