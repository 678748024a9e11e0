"""Wall time of a laxity simulation and of a full zero-load-length calibration, the source's rule
against ours, in one process on the same recording.

The recording is the scenario's virtual laxity test (default: scenarios/calibrate_laxity.yaml,
13 s: 1 s rest + 12 s examination, flexion to 120° with varus–valgus, rotation and drawer; lab
realism on), read back from its TRC file. Every method starts from the imaging lengths and runs
until all 12 tibiofemoral bundles stay under the threshold in a completed replay:

  source_rule   the source's midpoint rule (reference; the source: 10 iterations of a 2 min
                laxity simulation at about 40 s each in Adams, ≈ 7 min);
  force_law     invert the Blankevoort law at each over-limit bundle's peak length;
  illinois      safeguarded secant (Illinois) per bundle on peak force − target.

Printed per method: simulations, l0 updates, wall time of the calibration, median wall time per
simulation and per simulated second, and the ratio to the source rule; then the speed of one
replay in ms per step. Medians over ``--runs`` repeats of each calibration (interleaved).

Run: ``python benchmarks/calibration.py [scenario.yaml] [--runs N]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

from kneeexu import scenario  # noqa: E402
from kneeexu.experiments import laxity_calibration as lc  # noqa: E402
from kneeexu.experiments.laxity_motion import total_time  # noqa: E402
from kneeexu.knee import describe_knee  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("source_rule", "force_law", "illinois")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", type=Path,
                    default=ROOT / "scenarios" / "calibrate_laxity.yaml")
    ap.add_argument("--runs", type=int, default=1, help="repeats of each calibration")
    args = ap.parse_args()
    sc = scenario.load(args.scenario)
    cfg = sc.experiment
    started = time.perf_counter()
    knee = describe_knee(sc)
    with tempfile.TemporaryDirectory() as tmp:
        test = lc.virtual_laxity_test(knee, cfg, Path(tmp))
        prepared = lc.prepare_markers(knee, test.recording.paths["trc"], cfg)
    setup = time.perf_counter() - started
    span = total_time(cfg.examiner)
    n_steps = round(span / cfg.step)
    print(f"{sc.name}: {len(prepared.time)} frames ({span:g} s at {cfg.lab.rate:g} Hz), "
          f"replay step {1e3 * cfg.step:g} ms ({n_steps} steps), 12 bundles; setup {setup:.1f} s "
          "(knee description, virtual lab, reading the TRC); kernels compiled by a warm-up run")
    lc.run_methods(knee, prepared, cfg, methods=["illinois"], progress=None)  # warm-up
    walls = {m: [] for m in METHODS}
    results = {}
    for _ in range(args.runs):
        for method in METHODS:
            result, runs, wall = lc.run_methods(knee, prepared, cfg, methods=[method],
                                                progress=None)[method]
            walls[method].append(wall)
            results[method] = (result, runs)
    ref = statistics.median(walls["source_rule"])
    print(f"\n{'method':12s} {'sims':>5s} {'updates':>8s} {'wall [s]':>9s} {'per sim [s]':>12s} "
          f"{'s per sim. s':>13s} {'vs source':>10s}  converged")
    for method in METHODS:
        result, runs = results[method]
        wall = statistics.median(walls[method])
        per_sim = statistics.median(r.wall_time for r in runs)
        print(f"{method:12s} {result.simulations:5d} {result.updates:8d} {wall:9.1f} "
              f"{per_sim:12.2f} {per_sim / span:13.3f} {ref / wall:9.2f}x  "
              f"{'yes' if result.converged else 'NO: ' + result.message}")
    per_step = 1e3 * statistics.median(r.wall_time for _, runs in results.values()
                                       for r in runs) / n_steps
    print(f"\none replay: {per_step:.3f} ms per step (median over all simulations above)")
    print("source (thesis, Adams on an i7-4770): 10 iterations x ~40 s = ~400 s per calibration")


if __name__ == "__main__":
    main()
