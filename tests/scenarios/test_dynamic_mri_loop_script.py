"""The dynamic-MRI loop scenario, end to end in a short form: the Lenhart knee's tibiofemoral
part driven by the passive experiment's .mot, compared with the measured kinematics, a loop
over two candidates, its report and summary."""

import json

import numpy as np
import pytest

from kneeexu.paths import PROJECT_ROOT
from kneeexu.results import read_table

from .scripts import load_script

SHORT = {"solver": {"step": "2 ms"},
         "experiment": {"conditions": ["passive"], "subsystem": "tibiofemoral",
                        "loop": {"candidates": ["clock_offset", "prestrain_collaterals"],
                                 "channels": ["tibia_internal_rotation", "tibia_anterior",
                                              "tibia_proximal"],
                                 "refine_top": 1, "max_iterations": 1, "workers": 0}}}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, jam_knee):
    script = load_script("dynamic_mri_loop")
    return script.main(PROJECT_ROOT / "scenarios" / "dynamic_mri_loop.yaml", run="short",
                       overrides=SHORT, root=tmp_path_factory.mktemp("results"),
                       progress=lambda _m: None)


def test_the_short_loop_writes_its_report_and_summary(run_dir):
    assert (run_dir / "scenario.resolved.yaml").is_file()
    out = run_dir / "passive"
    for name in ("residual_loop.md", "residual_loop.json", "residual_loop_channels_before.png",
                 "residual_loop_channels_after.png", "residual_loop_candidates.png",
                 "kinematics_vs_measured.csv"):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((run_dir / "summary.json").read_text())["passive"]
    assert summary["decision"].startswith(("found", "partly explained", "unexplained",
                                           "within noise"))
    assert summary["floor"]["controls"] == 0  # measured data: white-noise floor, said so
    rows = summary["channels"]
    assert set(rows) == {"tibia_internal_rotation", "tibia_anterior", "tibia_proximal"}
    assert rows["tibia_internal_rotation"]["unit"] == "deg"
    for r in rows.values():
        assert np.isfinite(r["rms_before"]) and r["rms_before"] > 0 and r["noise"] > 0
    report = json.loads((out / "residual_loop.json").read_text())
    rnd = report["rounds"][0]
    assert {c["name"] for c in rnd["candidates"]} == {"clock_offset", "prestrain_collaterals"}
    if rnd["decision"] == "selected":
        assert rnd["rss_after"] <= rnd["rss_before"]
    assert "RMS before" in (run_dir / "summary.md").read_text()


def test_the_kinematics_table_holds_both_sides_on_the_measured_frames(run_dir):
    table = {k: v for k, (_, v) in read_table(run_dir / "passive" /
                                             "kinematics_vs_measured.csv").items()}
    t = table["time"]
    assert len(t) > 50 and 1.0 <= t.min() and t.max() <= 3.6  # 60 frames, one 2 s cycle
    assert np.all(np.isfinite(table["tibia_internal_rotation_measured"]))
    assert np.all(np.isfinite(table["tibia_internal_rotation_before"]))


def test_the_validation_before_fitting_scores_each_channel_against_the_mri(tmp_path, jam_knee):
    """dynamic_mri_validation.yaml: one run, no loop; its RMS are those of the table it writes."""
    script = load_script("dynamic_mri_loop")
    short = {"solver": {"step": "2 ms"},
             "experiment": {"conditions": ["passive"], "subsystem": "tibiofemoral",
                            "end_time": "2.4 s",
                            "loop": {"channels": ["tibia_internal_rotation", "tibia_anterior",
                                                  "tibia_adduction"]}}}
    run = script.main(PROJECT_ROOT / "scenarios" / "dynamic_mri_validation.yaml", run="short",
                      overrides=short, root=tmp_path, progress=lambda _m: None)
    assert not (run / "passive" / "residual_loop.md").exists()  # nothing fitted
    rows = json.loads((run / "validation.json").read_text())["passive"]["channels"]
    assert set(rows) == {"tibia_internal_rotation", "tibia_anterior", "tibia_adduction"}
    table = {k: (u, v) for k, (u, v) in read_table(run / "passive" /
                                                   "kinematics_vs_measured.csv").items()}
    for name, r in rows.items():
        unit, model = table[f"{name}_model"]
        _, measured = table[f"{name}_measured"]
        assert unit == r["unit"] == ("deg" if "rotation" in name or "adduction" in name else "mm")
        ok = np.isfinite(model) & np.isfinite(measured)
        assert ok.sum() == r["n"] > 10  # the frames up to 2.4 s
        assert r["rms"] == pytest.approx(np.sqrt(np.mean((model - measured)[ok] ** 2)), rel=1e-6)
        assert r["bias"] == pytest.approx(np.mean((model - measured)[ok]), abs=1e-6)
    assert "| tibia_internal_rotation |" in (run / "validation.md").read_text()
    assert (run / "passive" / "kinematics_vs_measured.png").stat().st_size > 0


def test_the_relaxed_legs_tone_keeps_the_passive_rotation_error_down(tmp_path, jam_knee):
    """The shipped validation, the whole knee, the passive cycle's first half (frames 1.45 to
    2.4 s): tibial internal rotation 7.35° RMS measured with the relaxed leg's tone, 14.36°
    with the source's quadriceps tone alone (docs/knee_passive_envelope.md)."""
    script = load_script("dynamic_mri_loop")
    short = {"experiment": {"conditions": ["passive"], "end_time": "2.4 s",
                            "loop": {"channels": ["tibia_internal_rotation"]}}}
    run = script.main(PROJECT_ROOT / "scenarios" / "dynamic_mri_validation.yaml", run="tone",
                      overrides=short, root=tmp_path, progress=lambda _m: None)
    rows = json.loads((run / "validation.json").read_text())["passive"]["channels"]
    assert rows["tibia_internal_rotation"]["rms"] < 8.5
