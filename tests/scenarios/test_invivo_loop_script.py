"""scenarios/invivo_loop.py in a short form: JW's og1 for 0.3 s of his right stance, the loop
over two candidates, the result applied to the same 0.3 s as its "held-out" trial (the IK is
prepared once: the short form tests the path, og3 is the real run's)."""

import json

import numpy as np
import pytest

from kneeexu.experiments.gait_model import _IK, GaitModel
from kneeexu.paths import PROJECT_ROOT

from .scripts import load_script

SCENARIOS = PROJECT_ROOT / "scenarios"


def test_the_loop_fits_a_trial_and_scores_the_held_out_with_what_it_chose(tmp_path, gc4_jw):
    script = load_script("invivo_loop")
    fit = SCENARIOS / "undeclared_gait.yaml"   # og1, 1.65-1.95 s
    run = script.main(script.HERE / "invivo_loop.yaml", run="short", root=tmp_path,
                      progress=lambda s: None, overrides={"experiment": {
                          "fit": str(fit), "held_out": str(fit),
                          "loop": {"candidates": ["muscle_gains", "implant_ml_offset"],
                                   "refine_top": 1, "max_iterations": 1, "restarts": 1,
                                   "workers": 0}}})
    for name in ("summary.md", "summary.json", "scenario.resolved.yaml",
                 "fit/residual_loop.md", "fit/residual_loop.json",
                 "fit/residual_loop_channels_before.png", "fit/ik/ik.pickle",
                 "held_out/invivo_before_after.csv", "held_out/invivo_before_after.png"):
        assert (run / name).is_file(), name
    s = json.loads((run / "summary.json").read_text())
    fit_s, loop = s["fit"], json.loads((run / "fit/residual_loop.json").read_text())
    assert fit_s["decision"] in ("found", "partly explained", "unexplained", "within noise")
    assert {c["name"] for c in fit_s["candidates"]} == {"muscle_gains", "implant_ml_offset"}
    # The competition's scoring and the loop's own agree on the same samples: the record
    # RMS of the total before any effect.
    record = {r["part"]: r for r in fit_s["scores"]["before"] if r["span"] == "record"}
    assert record["total"]["rms_n"] == pytest.approx(loop["before"]["tray_total"]["rms"],
                                                     rel=1e-6)
    # What the fit chose is what the held-out trial was given; on the same trial its before
    # is the fit's before.
    assert s["held_out"]["applied"] == fit_s["chosen"]
    assert [r["rms_n"] for r in s["held_out"]["scores"]["before"]] == pytest.approx(
        [r["rms_n"] for r in fit_s["scores"]["before"]], rel=1e-9)
    for label in ("before", "after"):
        rows = s["held_out"]["scores"][label]
        assert rows and all(np.isfinite(r["rms_n"]) for r in rows)
        assert {r["span"] for r in rows} == {"stance", "record"}
    text = (run / "summary.md").read_text()
    assert "held-out trial" in text and "Thelen et al. 2014" in text
    # The IK's pickle serves a fresh process: read back, the same IK.
    model = GaitModel(fit, ik_path=run / "fit/ik/ik.pickle")
    ik = _IK.pop(model.ik_path)
    again = model.ik()
    assert again is not ik and np.array_equal(again.result.time, ik.result.time)
