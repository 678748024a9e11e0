"""Running a sweep: finished points skipped, a killed point resumed, a failed point kept and
listed, results of other code moved aside and listed. The experiment is a stand-in (in
process, workers 0) so these run in a second; tests/scenarios/test_sweep_script.py runs real
points on Dask workers."""

import json

import pytest

from kneeexu.experiments import scenario_runs
from kneeexu.experiments.scenario_runs import Figure
from kneeexu.paths import PROJECT_ROOT
from kneeexu.sweeps import load, run_sweep
from kneeexu.sweeps import points as P

BASE = PROJECT_ROOT / "scenarios" / "knee_passive_flexion.yaml"
CALLS = []


def _stand_in(sc, path, run_dir, progress):
    scale = sc.ligaments.extra_strands.stiffness_scale
    CALLS.append(scale)
    (run_dir / "partial.txt").write_text("written before the failure")
    if scale == 2.0:
        raise RuntimeError("the knee left the joint")
    return [Figure("completed", 1.0, "1"), Figure("scale_twice", 2.0 * scale, "1")]


@pytest.fixture
def sweep(tmp_path, monkeypatch):
    monkeypatch.setitem(scenario_runs.RUNS, "PassiveFlexion", _stand_in)
    CALLS.clear()
    f = tmp_path / "sweep_x.yaml"
    f.write_text(f"sweep: {{name: sweep_x, base: {BASE}, "
                 "grid: {ligaments.extra_strands.stiffness_scale: [0, 1, 2]}}\n")
    return load(f)


def _run(sweep, tmp_path, **kw):
    return run_sweep(sweep, workers=0, root=tmp_path / "results", progress=lambda *_: None, **kw)


def test_points_run_fail_alone_and_are_summarised(sweep, tmp_path):
    res = _run(sweep, tmp_path)
    assert sorted(CALLS) == [0.0, 1.0, 2.0]
    assert {n: o.status for n, o in res.outcomes.items()} == {
        "stiffness_scale=0": "ok", "stiffness_scale=1": "ok", "stiffness_scale=2": "failed"}
    assert res.outcomes["stiffness_scale=1"].figures["scale_twice"] == (2.0, "1")
    failed = res.folder / "stiffness_scale=2"
    assert "the knee left the joint" in (failed / "failure.txt").read_text()
    assert (failed / "partial.txt").is_file()  # the partial data stays
    assert json.loads((failed / "complete.json").read_text())["status"] == "failed"
    md = (res.folder / "summary.md").read_text()
    assert "## Failed points" in md and "RuntimeError: the knee left the joint" in md
    rows = (res.folder / "summary.csv").read_text().splitlines()
    assert rows[0].split(",")[:4] == ["point", "status", "wall [s]",
                                      "ligaments.extra_strands.stiffness_scale"]
    assert len(rows) == 4 and (res.folder / "summary.png").is_file()
    for p in ("stiffness_scale=0", "stiffness_scale=1"):
        assert (res.folder / p / "scenario.resolved.yaml").is_file()


def test_a_second_run_skips_finished_points_and_recomputes_nothing(sweep, tmp_path):
    _run(sweep, tmp_path)
    CALLS.clear()
    res = _run(sweep, tmp_path)
    assert CALLS == [] and res.ran == [] and len(res.skipped) == 3
    assert res.outcomes["stiffness_scale=1"].figures["scale_twice"] == (2.0, "1")
    res = _run(sweep, tmp_path, retry_failed=True)  # only the failed point, when asked
    assert CALLS == [2.0] and res.ran == ["stiffness_scale=2"]


def test_a_point_killed_mid_run_is_cleared_and_run_again(sweep, tmp_path):
    _run(sweep, tmp_path)
    folder = tmp_path / "results" / "sweep_x" / "stiffness_scale=1"
    (folder / P.MARKER).unlink()        # as if the sweep had been killed inside this point
    (folder / "stale_output.txt").write_text("half written")
    CALLS.clear()
    res = _run(sweep, tmp_path)
    assert CALLS == [1.0] and res.resumed == ["stiffness_scale=1"]
    assert not (folder / "stale_output.txt").exists() and (folder / P.MARKER).is_file()


def test_results_of_other_code_are_moved_aside_and_listed_not_reused(sweep, tmp_path,
                                                                     monkeypatch):
    _run(sweep, tmp_path)
    code = P.code_version()
    monkeypatch.setattr(P, "code_version", lambda: code | {"source": "0" * 16})
    CALLS.clear()
    res = _run(sweep, tmp_path)
    assert sorted(CALLS) == [0.0, 1.0, 2.0] and len(res.superseded) == 3
    name, other, dest = res.superseded[0]
    assert code["source"] in other and dest.parent.name == "superseded" and dest.is_dir()
    assert "Results from other code" in (res.folder / "summary.md").read_text()


def test_an_output_no_point_reports_is_named_not_dropped(tmp_path, monkeypatch):
    monkeypatch.setitem(scenario_runs.RUNS, "PassiveFlexion", _stand_in)
    f = tmp_path / "sweep_y.yaml"
    f.write_text(f"sweep: {{name: sweep_y, base: {BASE}, "
                 "grid: {ligaments.extra_strands.stiffness_scale: [0, 1]}, "
                 "outputs: [scale_twice, scale_thrice]}\n")
    res = _run(load(f), tmp_path)
    md = (res.folder / "summary.md").read_text()
    assert "| scale_twice [1] |" in md
    assert "Outputs no point reported: scale_thrice" in md
