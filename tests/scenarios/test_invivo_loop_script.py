"""scenarios/invivo_loop.py in a short form: JW's og1 for 0.3 s of his loading response (0.2 s
scored after the settle), the loop over two candidates, the result applied to the same window
as its "held-out" trial (the IK is prepared once: the short form tests the path, og3 is the
real run's)."""

import json

import numpy as np
import pytest

from kneeexu.errors import InputError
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
                                   "refine_top": 0, "max_iterations": 1, "restarts": 1,
                                   "workers": 0}}})
    for name in ("summary.md", "summary.json", "scenario.resolved.yaml",
                 "fit/residual_loop.md", "fit/residual_loop.json",
                 "fit/residual_loop_channels_before.png", "fit/ik/ik.pickle",
                 "held_out/invivo_before_after.csv", "held_out/invivo_before_after.png"):
        assert (run / name).is_file(), name
    s = json.loads((run / "summary.json").read_text())
    fit_s, loop = s["fit"], json.loads((run / "fit/residual_loop.json").read_text())
    assert fit_s["decision"] == loop["decision"] and fit_s["outcome"] in (
        run / "summary.md").read_text()
    # The loop compared only samples the model predicted: after the settle, to the end.
    # Measured at 1.68 + k·0.01095 s: k = 7 … 24 fall in 1.75–1.95 s, on three channels.
    assert loop["samples"] == 3 * 18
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
    _, ik = _IK.pop(model.ik_path)
    again = model.ik()
    assert again is not ik and np.array_equal(again.result.time, ik.result.time)
    # Another scenario's model refuses it.
    with pytest.raises(InputError, match="another scenario's IK"):
        GaitModel(SCENARIOS / "gait_normal_jw.yaml", ik_path=model.ik_path).ik()


def test_bad_channels_and_a_trial_without_loads_are_refused_before_any_run(tmp_path, gc4_jw):
    script = load_script("invivo_loop")
    with pytest.raises(InputError, match="no channel tibia_adduction") as err:
        script.main(script.HERE / "invivo_loop.yaml", run="bad", root=tmp_path,
                    progress=lambda s: None,
                    overrides={"experiment": {"loop": {"channels": ["tibia_adduction"]}}})
    assert "experiment.loop.channels" in str(err.value)
    bare = tmp_path / "no_loads.yaml"
    bare.write_text(f"extends: {SCENARIOS / 'gait_normal_jw_og3.yaml'}\nname: no_loads\n"
                    "experiment: {implant_loads: null}\n")
    with pytest.raises(InputError, match="no measured implant loads") as err:
        script.main(script.HERE / "invivo_loop.yaml", run="bad2", root=tmp_path,
                    progress=lambda s: None, overrides={"experiment": {"held_out": str(bare)}})
    assert "no_loads.yaml" in str(err.value) and "experiment.implant_loads" in str(err.value)
