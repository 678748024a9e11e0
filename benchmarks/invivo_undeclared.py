"""Undeclared effects at gait level under the loop's rules (docs/residual_loop_rules.md): JW's
og1 forward dynamics with his implant knee plays the subject with a hidden change, a virtual
instrumented tray records its tray-frame forces (the implant's 91.3 Hz, 47 N white noise per
channel, each case its own seed; the floor from nothing-hidden records of the baseline), and
the loop of scenarios/invivo_loop.yaml (its candidates and rules) must name and size it.

Cases: in-library draws (co-contraction, muscle gains, the implant's medial-lateral offset,
insert compliance) at seeded sizes; changes outside the candidates (the PCL's stiffness, tone
on the vasti); nothing hidden. Prints per case: outcome, fitted (truth), sums of
squares, runs, wall time, verdict ("ok", "WRONG", "indistinguishable from X", "below the
floor", as benchmarks/undeclared_effects.py); then the loop's wall time on one case with 2
worker processes against 1, side by side.

    python benchmarks/invivo_undeclared.py [--quick] [--in-library N] [--out-of-library N]
                                           [--window START END] [--no-timing]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

from kneeexu import scenario
from kneeexu.attribution import Settings
from kneeexu.experiments.gait_loop_cases import GaitLab, draw_in_library, draw_out_of_library
from kneeexu.experiments.loop_cases import Case, fitted_text, judge
from kneeexu.paths import PROJECT_ROOT

SUBJECT = PROJECT_ROOT / "scenarios" / "undeclared_gait.yaml"
LOOP = PROJECT_ROOT / "scenarios" / "invivo_loop.yaml"
SEED = 2027  # the draws: fixed before the first run


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 in-library, 1 outside, 1 nothing")
    ap.add_argument("--in-library", type=int, default=8)
    ap.add_argument("--out-of-library", type=int, default=2)
    ap.add_argument("--window", type=float, nargs=2, default=(1.65, 2.4),
                    help="the trial's window [s] (default: his right stance, 1.65-2.4 s)")
    ap.add_argument("--no-timing", action="store_true")
    args = ap.parse_args(argv)
    n_in, n_out = (2, 1) if args.quick else (args.in_library, args.out_of_library)
    work = Path(tempfile.mkdtemp(prefix="invivo_undeclared_"))
    t0 = time.perf_counter()
    lab = GaitLab(SUBJECT, work, base={"experiment": {"start_time": args.window[0],
                                                      "end_time": args.window[1]}})
    print(f"subject: {SUBJECT.name}, window {args.window[0]:g}-{args.window[1]:g} s; IK "
          f"{time.perf_counter() - t0:.0f} s")
    loop = scenario.load(LOOP).experiment.loop
    settings = Settings.from_scenario(loop, workers=2)
    rng = np.random.default_rng(SEED)
    cases = (draw_in_library(rng, n_in) + draw_out_of_library(rng, n_out, lab.model.scenario)
             + [Case("nothing hidden", "nothing", int(rng.integers(1, 1000)), noise=0.0)])
    print(f"candidates: {', '.join(settings.candidates)}; {len(cases)} cases")
    print(f"{'case':40s} {'outcome':48s} {'fitted (truth)':44s} {'ss before':>10s} "
          f"{'ss after':>9s} {'truth':>9s} {'runs':>5s} {'wall':>6s} verdict")
    verdicts, walls = Counter(), []
    for case in cases:
        t1 = time.perf_counter()
        res, ss_truth = lab.run(case, settings)
        wall = time.perf_counter() - t1
        walls.append(wall)
        j = judge(case, res, ss_truth)
        verdicts[j.verdict if j.verdict in ("ok", "WRONG") else j.verdict.split()[0]] += 1
        print(f"{case.label[:40]:40s} {res.outcome[:48]:48s} {fitted_text(res, case)[:44]:44s} "
              f"{res.rss_before:10.4g} {res.rss_after:9.4g} {ss_truth:9.4g} {res.runs:5d} "
              f"{wall:5.0f}s {j.verdict}", flush=True)
    print(f"verdicts: {dict(verdicts)}; median wall per case {statistics.median(walls):.0f} s")
    if not args.no_timing:
        case = cases[0]
        for workers in (1, 2):
            s = Settings.from_scenario(loop, workers=workers)
            t1 = time.perf_counter()
            res, _ = lab.run(case, s)
            print(f"one case ({case.label}), {workers} worker(s): "
                  f"{time.perf_counter() - t1:.0f} s, {res.runs} runs")
    print(f"total {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
