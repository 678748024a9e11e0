"""The loop's proving cases: drawn kinds and sizes, and the judge's verdicts on hand-made
results (the real loop runs on them in test_undeclared_effects.py)."""

from types import SimpleNamespace

import numpy as np
import pytest

from kneeexu import scenario
from kneeexu.experiments.loop_cases import (IN_LIBRARY, OUT_OF_LIBRARY, Case,
                                            draw_in_library, draw_out_of_library, judge,
                                            nothing_hidden)
from kneeexu.paths import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "undeclared_effects.yaml"


def test_in_library_draws_are_seeded_cover_every_kind_and_stay_in_range():
    a = draw_in_library(np.random.default_rng(5), 10)
    b = draw_in_library(np.random.default_rng(5), 10)
    assert [c.label for c in a] == [c.label for c in b]
    assert {c.expected for c in a} == set(IN_LIBRARY)  # 10 cases: each kind twice
    for c in a:
        (name, values), = c.effects.items()
        for p, v in values.items():
            if name == "contact_stiffness":
                assert 0.4 <= v <= 0.7 or 1 / 0.7 <= v <= 1 / 0.4
            else:
                lo, hi = IN_LIBRARY[name][p]
                assert lo <= abs(v) <= hi
        assert 1 <= c.lab_seed < 1000  # never a control's seed (1001-1012)


def test_out_of_library_draws_change_the_scenario_not_an_effect():
    sc = scenario.load(SCENARIO)
    cases = draw_out_of_library(np.random.default_rng(7), len(OUT_OF_LIBRARY), sc)
    for case in cases:
        scenario.load(SCENARIO, overrides=case.overrides)  # valid overrides
        assert case.kind == "out-of-library" and case.expected is None
    stiff = cases[0].overrides["ligaments"]["bundles"]
    ratio = stiff["ACL_AM"]["stiffness"] / sc.ligaments.bundles["ACL_AM"].stiffness
    assert 0.4 <= ratio <= 0.7 or 1 / 0.7 <= ratio <= 1 / 0.4
    assert set(cases[3].effects) == {"prestrain_collaterals"}  # two at once: one in-library


def _result(decision, chosen=None, rss_after=1000.0, uncertainty=None, rss_before=5000.0):
    chosen = chosen or {}
    sel = SimpleNamespace(uncertainty=uncertainty or {})
    return SimpleNamespace(decision=decision, chosen=chosen, found=list(chosen)
                           if decision == "found" else [], outcome=decision,
                           rss_after=rss_after, rss_before=rss_before,
                           rounds=[SimpleNamespace(selected=sel)],
                           floor=SimpleNamespace(scatter=100.0),
                           settings=SimpleNamespace(significance=5.0))


def test_an_in_library_case_is_ok_when_named_and_sized_within_ten_percent():
    case = Case("c", "in-library", 3, effects={"prestrain_cruciates": {"strain": 0.04}})
    ok = judge(case, _result("found", {"prestrain_cruciates": {"strain": 0.0415}},
                             uncertainty={"strain": 0.001}), 1000.0)
    assert ok.verdict == "ok" and ok.sized and ok.covered
    off = judge(case, _result("found", {"prestrain_cruciates": {"strain": 0.0450}},
                              uncertainty={"strain": 0.001}), 1000.0)
    assert off.verdict == "WRONG" and off.named and not off.sized and not off.covered
    partly = judge(case, _result("partly explained", {"prestrain_cruciates": {"strain": 0.04}}),
                   1000.0)
    assert partly.verdict == "WRONG" and not partly.named
    # Not found, and the truth lowers the sum of squares by less than 5 floor scatters:
    # too small for the lab, not scored.
    small = judge(case, _result("within noise", rss_before=1300.0), 1000.0)
    assert small.verdict == "below the floor"


def test_an_out_of_library_case_found_is_wrong_unless_as_good_as_the_truth():
    case = Case("o", "out-of-library", 3, overrides={"x": 1})
    assert judge(case, _result("partly explained", {"tibial_load": {}}), 900.0).verdict == "ok"
    assert judge(case, _result("unexplained"), 900.0).verdict == "ok"
    same = judge(case, _result("found", {"tibial_load": {}}, rss_after=1400.0), 900.0)
    assert same.verdict == "indistinguishable from tibial_load"  # 1400 <= 900 + 5 x 100
    worse = judge(case, _result("found", {"tibial_load": {}}, rss_after=1600.0), 900.0)
    assert worse.verdict == "WRONG" and "misattributed" in worse.text


@pytest.mark.parametrize("decision,verdict", [("within noise", "ok"), ("unexplained", "ok"),
                                              ("found", "WRONG")])
def test_nothing_hidden_is_ok_only_without_a_selection(decision, verdict):
    case, = nothing_hidden([4], [0.6])
    assert case.noise == 0.6 and case.kind == "nothing"
    assert judge(case, _result(decision, {"x": {}} if decision == "found" else {}),
                 0.0).verdict == verdict
