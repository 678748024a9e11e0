"""Undeclared effects at gait level, short form: JW's og1 loading response with a hidden change,
recorded by the virtual tray, through the loop (benchmarks/invivo_undeclared.py has more)."""

import numpy as np
import pytest

from kneeexu.attribution import Settings
from kneeexu.experiments.gait_loop_cases import RATE, VASTI, GaitLab
from kneeexu.experiments.gait_model import TRAY_CHANNELS
from kneeexu.experiments.loop_cases import Case, judge
from kneeexu.paths import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "undeclared_gait.yaml"
RULES = {"refine_top": 1, "max_iterations": 2, "restarts": 1, "workers": 0}


@pytest.fixture(scope="module")
def lab(gc4_jw, tmp_path_factory):
    return GaitLab(SCENARIO, tmp_path_factory.mktemp("gait_lab"), n_controls=4)


def test_the_virtual_tray_records_on_the_implants_clock_with_its_noise(lab):
    base = lab.model({})
    a, b = lab.record(base, 1), lab.record(base, 1)
    t = a["tray_total"].time
    assert set(a) == set(TRAY_CHANNELS) and np.allclose(np.diff(t), 1.0 / RATE)
    assert np.array_equal(a["tray_total"].values, b["tray_total"].values)   # seeded
    clean = np.interp(t, base["tray_total"].time, base["tray_total"].values)
    noise = a["tray_total"].values - clean
    assert 0.5 * lab.noise < noise.std() < 1.5 * lab.noise


def test_a_hidden_implant_offset_is_named_and_sized(lab):
    case = Case("implant_ml_offset medial 3", "in-library", 7, noise=0.0,
                effects={"implant_ml_offset": {"medial": 3.0}})
    # Comparison candidates need no model runs beyond the baseline: the short form stays
    # short (the benchmark's cases fit the model effects too).
    res, ss_truth = lab.run(case, Settings(candidates=("implant_ml_offset", "clock_offset"),
                                           **RULES))
    verdict = judge(case, res, ss_truth)
    assert verdict.verdict == "ok", verdict.text
    assert res.chosen["implant_ml_offset"]["medial"] == pytest.approx(3.0, abs=0.3)


def test_tone_outside_the_candidates_is_not_found(lab):
    case = Case("vasti tone 0.04", "out-of-library", 11, noise=0.0, overrides={
        "experiment": {"fd": {"muscles": {"tone": {m: 0.04 for m in VASTI}}}}})
    res, ss_truth = lab.run(case, Settings(candidates=("implant_ml_offset",), **RULES))
    verdict = judge(case, res, ss_truth)
    # The offset moves load between the dishes, the vasti press both: nothing found.
    assert verdict.verdict == "ok" and res.decision != "found", verdict.text
