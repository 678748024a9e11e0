"""Wall time of forward-dynamics gait on the embedded default, side by side in one process.

Rows (the same normative walk filmed once per body, its IK run once, not timed; then the
forward dynamics, h = 1 ms, medians of --repeats runs):
  hinge, torques        gait_normal.yaml with every joint PID-driven (the baseline);
  hinge, muscles        gait_normal.yaml: the right leg driven by its 44 muscles (the source's);
  anatomical, muscles   gait_normal_anatomical.yaml: the default knee inside the body;
  anatomical, Python muscle laws (--python-laws): the same with the muscles' piece law left in
                        Python instead of compiled (exudyn.symbolic), to show what that buys;
  anatomical, modified Newton (--modified-newton): the same with modified Newton instead of
                        the scenario's full Newton (solver.newton), to show what that buys;
  Lenhart knee (--lenhart, needs ../shared/data): gait_normal_lenhart.yaml, her MRI knee in her
                        own body on the first cycles x 1.04 s (her stride) of her trial; another
                        body and walk than the baseline's, so its ratio is the knee and body
                        together.
The ratios against the baseline split the cost by ablation: muscles = row 2 / row 1, the knee
= row 3 / row 2. Each row's steps are also split by phase (``gait_fd.solver_split``): the
contact callbacks (knee and floor, batched), the rest of the model's right-hand side and
Jacobians (bodies, ligaments, bushings, muscle laws), the linear solver, the Python hooks (the
controllers' pre-step updates) and the rest of the wall time. The issue's target: one gait
cycle (about 1.1 s) with the anatomical knee in <= 10 s wall (the source's Adams run:
16-73 min).

Run: ``python benchmarks/gait_fd.py [--cycles 0.3] [--repeats 1] [--python-laws]
[--modified-newton] [--lenhart]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import tempfile
from pathlib import Path

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

from kneeexu import scenario  # noqa: E402
from kneeexu.experiments import gait_fd  # noqa: E402
from kneeexu.experiments.gait_ik_study import run_ik_study  # noqa: E402
from kneeexu.paths import PROJECT_ROOT  # noqa: E402


def _ik(yaml: str, tmp: Path, **experiment):
    """The scenario with ``experiment`` overrides, and its IK (not timed)."""
    path = PROJECT_ROOT / "scenarios" / yaml
    sc = scenario.load(path, overrides={"experiment": experiment})
    return sc, run_ik_study(sc, path, tmp, progress=lambda s: None)


# Her stride, heel strike to heel strike of her left foot on her plates (FP1 0.741 s, FP3 1.789 s).
LENHART_STRIDE = 1.04  # s


PHASES = ("contacts", "other model", "linear solver", "python hooks", "rest")


def _fd(sc, ik, compiled=True, newton=None):
    solver = dataclasses.replace(sc.solver, newton=newton) if newton else sc.solver
    res = gait_fd.run(ik.model, ik.result, sc.experiment.fd, knee=ik.knee, solver=solver,
                      progress=lambda s: None, timers=True, compiled_muscles=compiled,
                      measured=ik.measured)
    span = float(res.time[-1] - res.time[0])
    split = dict(res.timers)
    split["rest"] = max(res.wall - sum(v for k, v in split.items() if k != "total"), 0.0)
    return {"wall": res.wall, "span": span, "steps": res.steps, "newton": res.newton_iterations,
            "ok": res.completed, **{k: split.get(k, float("nan")) for k in PHASES}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=float, default=0.3)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--python-laws", action="store_true",
                    help="add the anatomical row with the muscles' Python piece law")
    ap.add_argument("--modified-newton", action="store_true",
                    help="add the anatomical row with modified instead of full Newton")
    ap.add_argument("--lenhart", action="store_true",
                    help="add the Lenhart subject's walk on her MRI knee (needs the shared data)")
    args = ap.parse_args(argv)
    rows = {}
    walk = {"cycles": args.cycles}
    with tempfile.TemporaryDirectory() as tmp:
        setups = {
            "hinge, torques": _ik("gait_normal.yaml", Path(tmp) / "t", walk=walk,
                                  fd={"right_leg": "torques"}),
            "hinge, muscles": _ik("gait_normal.yaml", Path(tmp) / "h", walk=walk),
            "anatomical, muscles": _ik("gait_normal_anatomical.yaml", Path(tmp) / "a",
                                       walk=walk)}
        jobs = [(label, sc, ik, True, None) for label, (sc, ik) in setups.items()]
        if args.python_laws:
            jobs.append(("anatomical, Python laws", *setups["anatomical, muscles"], False, None))
        if args.modified_newton:
            jobs.append(("anatomical, modified", *setups["anatomical, muscles"], True,
                         "modified"))
        if args.lenhart:
            jobs.append(("Lenhart knee, her walk",
                         *_ik("gait_normal_lenhart.yaml", Path(tmp) / "l",
                              end_time=args.cycles * LENHART_STRIDE), True, None))
        for label, sc, ik, compiled, newton in jobs:
            runs = [_fd(sc, ik, compiled, newton) for _ in range(args.repeats)]
            rows[label] = {k: statistics.median(r[k] for r in runs)
                           for k in ("wall", "span", "steps", "newton", *PHASES)}
            rows[label]["ok"] = all(r["ok"] for r in runs)
    base = rows["hinge, torques"]["wall"] / rows["hinge, torques"]["span"]
    print(f"gait forward dynamics, normative walk, {args.cycles:g} cycles, h = 1 ms, median of "
          f"{args.repeats}")
    print(f"{'row':23s} {'s/sim-s':>8s} {'s/cycle':>8s} {'ms/step':>8s} {'Newton/step':>11s} "
          f"{'steps':>6s} {'vs baseline':>11s}")
    for label, r in rows.items():
        per = r["wall"] / r["span"]
        print(f"{label:23s} {per:8.2f} {1.1 * per:8.1f} {1e3 * r['wall'] / max(r['steps'], 1):8.2f}"
              f" {r['newton'] / max(r['steps'], 1):11.2f} {r['steps']:6.0f} {per / base:11.2f}"
              + ("" if r["ok"] else "  (FAILED)"))
    print("\nms per step by phase (Exudyn's solver timers; the contact callbacks timed by the "
          "batch itself: knee and floor):")
    print(f"{'row':23s} " + " ".join(f"{k:>13s}" for k in PHASES))
    for label, r in rows.items():
        steps = max(r["steps"], 1)
        print(f"{label:23s} " + " ".join(f"{1e3 * r[k] / steps:13.2f}" for k in PHASES))
    a, h = rows["anatomical, muscles"], rows["hinge, muscles"]
    print(f"knee's cost (anatomical / hinge, both muscle-driven): "
          f"{(a['wall'] / a['span']) / (h['wall'] / h['span']):.2f}x; target: one cycle with the "
          f"anatomical knee in <= 10 s wall")
    if "anatomical, Python laws" in rows:
        p = rows["anatomical, Python laws"]
        print(f"compiled muscle laws: {(p['wall'] / p['span']) / (a['wall'] / a['span']):.2f}x "
              f"faster than the Python laws on the anatomical row")
    if "anatomical, modified" in rows:
        m = rows["anatomical, modified"]
        print(f"full Newton: {(m['wall'] / m['span']) / (a['wall'] / a['span']):.2f}x "
              f"faster than modified Newton on the anatomical row")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
