"""The two clinical study scripts end to end, in a short form: the walk to 35 % of a cycle
(30 % of gait lies inside, 90 % does not) on two Dask workers, two points each."""

import json

import numpy as np
import pytest

from kneeexu import scenario
from kneeexu.paths import PROJECT_ROOT
from kneeexu.results import read_table
from kneeexu.sweeps import studies
from kneeexu.sweeps.run import run_sweep
from kneeexu.sweeps.spec import load

from .scripts import load_script

SCENARIOS = PROJECT_ROOT / "scenarios"


def _short_walk(tmp_path):
    base = tmp_path / "walk.yaml"
    base.write_text(f"extends: {SCENARIOS / 'gait_normal_anatomical.yaml'}\nname: short_walk\n"
                    "experiment: {walk: {cycles: 0.35}}\n")
    return base


def test_the_patella_study_runs_the_knees_own_tt_tg_change_at_gait_level(tmp_path):
    base = _short_walk(tmp_path)
    (tmp_path / "indices.yaml").write_text(
        f"extends: {SCENARIOS / 'patellar_indices.yaml'}\nname: short_indices\n"
        "experiment: {settle_time: 0.2 s, rest_speed: 2 mm/s, rest_angular_speed: 2 deg/s,\n"
        "             caton_deschamps_targets: [], tt_tg_targets: [20 mm]}\n")
    sweep = tmp_path / "sweep_patella_short.yaml"
    sweep.write_text(f"sweep:\n  name: patella_short\n  base: {base}\n"
                     "  points: [{name: normal, set: {}}]\n")
    result, paths = load_script("sweep_patella").main(
        sweep, tmp_path / "indices.yaml", workers=2, root=tmp_path / "results",
        progress=lambda *_: None)
    out = tmp_path / "results" / "patella_short"
    assert set(result.outcomes) == {"normal", "tt_tg_20mm"}
    assert all(o.status == "ok" for o in result.outcomes.values())
    for name, o in result.outcomes.items():
        assert o.figures["pf_area_30"][0] > 0.0 and o.figures["pf_force_30"][1] == "N"
        grid = read_table(out / name / "patellar_pressure_30pct.csv")
        loaded = grid["area"][1][grid["pressure"][1] > 0]
        assert np.sum(loaded) == pytest.approx(o.figures["pf_area_30"][0], rel=1e-6)
    moved = (out / "tt_tg_20mm" / "scenario.resolved.yaml").read_text()
    assert "insertion_shift" in moved
    indices = json.loads((out / "indices" / "knee" / "indices.json").read_text())
    assert [v["name"] for v in indices["variants"]] == ["tt_tg_20mm"]
    # Run again: the indices and both walks are reused, nothing is recomputed.
    said = []
    again, _ = load_script("sweep_patella").main(
        sweep, tmp_path / "indices.yaml", workers=2, root=tmp_path / "results",
        progress=said.append)
    assert sorted(again.skipped) == ["normal", "tt_tg_20mm"] and not again.ran
    assert any(m.startswith("indices: 1 points, 1 finished before, 0 to run") for m in said)
    md = paths["markdown"].read_text()
    assert "| tt_tg_20mm | tt_tg | ok |" in md and "/ 189 |" in md and paths["maps"].is_file()


def test_the_horn_study_sets_the_horns_and_reads_the_menisci(tmp_path):
    base = _short_walk(tmp_path)
    pts = studies.horn_points([80, 120])
    lines = "".join(f"    - name: {p['name']}\n      set: {dict(p['set'])}\n" for p in pts)
    sweep = tmp_path / "sweep_horns_short.yaml"
    sweep.write_text(f"sweep:\n  name: horns_short\n  base: {base}\n  points:\n{lines}")
    env_root = tmp_path / "results"
    result = run_sweep(load(sweep), workers=2, root=env_root, progress=lambda *_: None)
    load_script("sweep_horns").report(result)
    out = env_root / "horns_short"
    assert all(o.status == "ok" for o in result.outcomes.values())
    # Shorter horns pull harder on the menisci over the same walk. The walk, as its figures,
    # starts after the settle: while the body settles onto its feet a horn can catch a
    # transient (a 120 % horn peaked at 15.6 N at 0.09 s, 4.5 N after).
    settle = scenario.load(base).experiment.fd.settle
    peak = {}
    for n in ("horns_80", "horns_120"):
        loads = read_table(out / n / "knee_loads.csv")
        walk = loads["time"][1] > loads["time"][1][0] + settle
        peak[n] = max(loads[f"{h}_force"][1][walk].max() for h in studies.HORNS)
    assert peak["horns_80"] > 2.0 * peak["horns_120"]
    for o in result.outcomes.values():
        assert o.figures["excursion_medial"][0] > 0.0
        assert "extrusion_medial_90" not in o.figures     # 90 % of gait is not reached
    md = (out / "study.md").read_text()
    assert "| 80 | ok |" in md and "/ 0.5 |" in md and "| 120 | ok |" in md
    assert (out / "study.png").is_file()
