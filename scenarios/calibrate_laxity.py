"""Laxity calibration: a virtual lab records a laxity test on a truth knee; the zero-load lengths
of the tibiofemoral bundles are calibrated from the recorded files alone and checked against it.

    python scenarios/calibrate_laxity.py [scenario.yaml] [--run NAME]

Writes results/<scenario>/<run>/: scenario.resolved.yaml; lab/laxity.trc, lab/laxity.c3d and
lab/laxity_truth.json (what the virtual lab recorded and what it did to the markers); for each
method l0_<method>.csv/.md (imaging length vs final l0, also over the condyle width) and
convergence_<method>.png (max force per bundle per simulation); methods.md (iterations,
simulations, wall time side by side); recovery.csv/.md (truth vs recovered l0 per bundle, from
the force-law method with tightening; the CSV's rows follow recovery_bundles.txt); bundle_length_vs_flexion.png; summary.json; and
knee_passive_flexion_calibrated.yaml, the passive-flexion scenario with the calibrated l0 of the
method named by CALIBRATED (run it with scenarios/knee_passive_flexion.py).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from kneeexu import plots, scenario, study
from kneeexu.calibration import compare_methods_markdown, plot_convergence, write_l0_table
from kneeexu.experiments import laxity_calibration as lc
from kneeexu.knee import describe_knee
from kneeexu.results import Channel, write_table
from kneeexu.units import from_internal

HERE = Path(__file__).resolve().parent
RECOVERY = "force_law+tighten"
CALIBRATED = "illinois"  # the fastest here (benchmarks/calibration.py); source_rule if absent


def prepare(path: Path = HERE / "calibrate_laxity.yaml", overrides: dict | None = None):
    """The validated scenario (tests call this with short overrides)."""
    return scenario.load(path, overrides=overrides)


def condyle_width(knee) -> float:
    """Medio-lateral width [mm] of the femoral condyles: the z extent of the femoral
    tibiofemoral contact surface (the source normalises l0 by it: 74.2 mm for its subject)."""
    pair = next(c for c in knee.parts.contact_pairs if c.body_a == "femur" and c.body_b == "tibia")
    sdf = knee.contacts[pair.contact].sdf
    inside = sdf.values < 0
    z = sdf.origin[2] + sdf.spacing * np.nonzero(inside.any(axis=(0, 1)))[0]
    return float(z.max() - z.min())


def main(path: Path = HERE / "calibrate_laxity.yaml", run: str | None = None,
         overrides: dict | None = None, root: Path | None = None, progress=print) -> Path:
    t0 = time.perf_counter()
    sc, run_dir = study.start_run(path, overrides, run, root, progress)
    cfg = sc.experiment
    knee = describe_knee(sc)
    progress("  virtual lab: recording the laxity test")
    test = lc.virtual_laxity_test(knee, cfg, run_dir / "lab")
    progress("  truth knee (exact marker paths, hidden from the calibration)")
    truth = lc.truth_knee_l0(knee, test, cfg, progress=None)
    prepared = lc.prepare_markers(knee, test.recording.paths["trc"], cfg)
    progress(f"  read {test.recording.paths['trc'].name}: {len(prepared.time)} frames, "
             f"{sum(g['status'] == 'bridged' for g in prepared.gaps)} gaps bridged, "
             f"{sum(g['status'] != 'bridged' for g in prepared.gaps)} left open")
    results = lc.run_methods(knee, prepared, cfg, progress=lambda s: progress("    " + s))
    results[RECOVERY] = lc.run_methods(knee, prepared, cfg, methods=["force_law"], tighten=True,
                                       progress=None)["force_law"]
    imaging, _, _ = lc.bundle_constants(knee)
    width = condyle_width(knee)
    for method, (result, runs, wall) in results.items():
        stem = method.replace("+", "_")
        write_l0_table(run_dir / f"l0_{stem}", result, imaging, width)
        plot_convergence(run_dir / f"convergence_{stem}.png", result, cfg.threshold)
    (run_dir / "methods.md").write_text(
        f"# Calibration methods, {sc.name}\n\n"
        + compare_methods_markdown({m: r for m, (r, _, _) in results.items()}) + "\n")
    recovery = lc.recovery_table(truth.l0, results[RECOVERY][0].l0)
    _write_recovery(run_dir, recovery, truth)
    _plot_lengths(run_dir, sc.name, results[RECOVERY][1][-1])
    lc.write_json(run_dir / "summary.json", {
        "truth": {"converged": truth.converged, "simulations": truth.simulations,
                  "l0_mm": truth.l0},
        "condyle_width_mm": width, "equilibrium": prepared.equilibrium,
        "gaps": prepared.gaps,
        "methods": {m: {"converged": r.converged, "simulations": r.simulations,
                        "updates": r.updates, "wall_time_s": wall, "message": r.message,
                        "l0_mm": r.l0, "max_final_force_N": r.final.max_force}
                    for m, (r, _, wall) in results.items()},
        "recovery_error_mm": {row["bundle"]: row["error_mm"] for row in recovery}})
    _write_calibrated_scenario(run_dir, results, HERE / "knee_passive_flexion.yaml")
    for m, (r, _, wall) in results.items():
        progress(f"  {m}: {'converged' if r.converged else 'NOT converged'} after "
                 f"{r.simulations} simulations, {wall:.1f} s")
    err = np.array([row["error_mm"] for row in recovery])
    progress(f"  truth recovery: max |error| {np.abs(err).max():.2f} mm, "
             f"rms {np.sqrt(np.mean(err ** 2)):.2f} mm")
    progress(f"done in {time.perf_counter() - t0:.1f} s")
    return run_dir


def _write_calibrated_scenario(run_dir: Path, results: dict, base: Path) -> Path:
    method = CALIBRATED if CALIBRATED in results else next(iter(results))
    result = results[method][0]
    lines = [f"# Written by scenarios/calibrate_laxity.py: l0 of the tibiofemoral bundles from "
             f"the {method} calibration",
             f"# ({'converged' if result.converged else 'NOT converged'}, "
             f"{result.simulations} simulations).",
             f"extends: {base.resolve()}", "name: knee_passive_flexion_calibrated",
             "ligaments:", "  bundles:"]
    lines += [f"    {b}: {{l0: {l0:.4f} mm}}" for b, l0 in result.l0.items()]
    path = run_dir / "knee_passive_flexion_calibrated.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _write_recovery(run_dir: Path, rows: list, truth) -> None:
    write_table(run_dir / "recovery.csv", [
        Channel("truth_l0", "mm", np.array([r["truth_l0"] for r in rows])),
        Channel("recovered_l0", "mm", np.array([r["recovered_l0"] for r in rows])),
        Channel("error", "mm", np.array([r["error_mm"] for r in rows])),
        Channel("error_percent", "1", np.array([r["error_percent"] for r in rows]))])
    lines = ["# Truth recovery", "",
             f"Truth knee: every bundle at the target force at its longest in the examiner's "
             f"motion ({'converged' if truth.converged else 'NOT converged'}, "
             f"{truth.simulations} simulations on the exact marker paths).", "",
             "| bundle | truth l0 [mm] | recovered l0 [mm] | error [mm] | error [%] |",
             "|---|---|---|---|---|"]
    lines += [f"| {r['bundle']} | {r['truth_l0']:.2f} | {r['recovered_l0']:.2f} | "
              f"{r['error_mm']:+.2f} | {r['error_percent']:+.1f} |" for r in rows]
    (run_dir / "recovery.md").write_text("\n".join(lines) + "\n")
    (run_dir / "recovery_bundles.txt").write_text("\n".join(r["bundle"] for r in rows) + "\n")


def _plot_lengths(run_dir: Path, name: str, run) -> None:
    flexion = from_internal(run.kinematics["flexion"], "deg")
    groups = {}
    for bundle, length in run.length.items():
        groups.setdefault(bundle.split("_")[0], {})[bundle] = (flexion, length)
    plots.panels(run_dir / "bundle_length_vs_flexion.png", groups, xlabel="knee flexion [deg]",
                 ylabel="length [mm]",
                 title=f"{name}: bundle length vs flexion in the laxity test (calibrated l0)")


def cli(argv=None) -> int:
    return study.cli(main, HERE / "calibrate_laxity.yaml", __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(cli())
