"""Wall time of marker-driven gait IK on the embedded default, side by side in one process.

Rows (the same normative walk filmed once, --cycles gait cycles, h = 1 ms; medians of
--repeats runs, kernels compiled by a warm-up run first, excluded):
  hinge knee           gait_ik_hinge.yaml: the body with a hinge right knee, floor contact;
  hinge, no floor      the same without floor contact (the body and markers alone);
  anatomical knee      gait_ik.yaml: the default knee part inside the body (its settle at the
                       start flexion timed separately);
  floor in numpy       the hinge row with the floor contact evaluated by the tissue-law numpy
                       reference instead of the compiled kernel (the baseline of that kernel).
Figures: wall time per simulated second, ms per step, Newton iterations per step, and the
ratio to the hinge row. The issue's targets: <= 2 s per simulated second with the hinge knee,
<= 10 s with the full anatomical knee (on the Lenhart trial, not yet built).

OpenSim peer: not run yet; its comparison needs the subject01 / Lenhart bodies from their .osim
files, which the IK does not read yet.

Run: ``python benchmarks/gait_ik.py [--cycles 0.5] [--repeats 3] [--quick]``.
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
from kneeexu.body import describe_body  # noqa: E402
from kneeexu.body.markers import marker_set  # noqa: E402
from kneeexu.contact.floor import FloorContact  # noqa: E402
from kneeexu.experiments import gait_ik, gait_markers  # noqa: E402
from kneeexu.knee import describe_knee  # noqa: E402
from kneeexu.paths import PROJECT_ROOT  # noqa: E402


class _NumpyFloor(FloorContact):
    """The floor through the numpy reference (no Jacobian: the coupling differentiates)."""

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        return self.evaluate_reference(pose_a, pose_b, vel_a, vel_b)


def _setup(yaml: str, cycles: float, tmp: Path):
    sc = scenario.load(PROJECT_ROOT / "scenarios" / yaml,
                       overrides={"experiment": {"walk": {"cycles": cycles}}})
    model = describe_body(sc.body)
    locs = marker_set(model)
    filmed = gait_markers.film_normative_walk(model, locs, sc.experiment, tmp)
    data = filmed.recording.data
    pairing = gait_markers.pair_markers(gait_markers.model_markers(locs), data,
                                        sc.experiment.marker_map, file="virtual")
    targets = gait_markers.prepare_targets(data, pairing.columns, sc.experiment)
    return sc, model, pairing, targets


def _one(sc, model, pairing, targets, *, floor=True, knee=None, numpy_floor=False):
    cfg = sc.experiment
    if not floor:
        cfg = type(cfg)(**{**cfg.__dict__, "floor": False})
    original = gait_ik.body_parts
    if numpy_floor:
        def patched(m, **kw):
            bp = original(m, **kw)
            for name, c in bp.contacts.items():
                c.__class__ = _NumpyFloor
            return bp
        gait_ik.body_parts = patched
    try:
        t0 = time.perf_counter()
        res = gait_ik.run(model, pairing, targets, cfg, knee=knee, solver=sc.solver,
                          scenario=sc if knee is not None else None, progress=lambda s: None)
        total = time.perf_counter() - t0
    finally:
        gait_ik.body_parts = original
    span = float(res.time[-1] - res.time[0]) + cfg.lead_in
    return {"wall": res.wall, "total": total, "span": span, "steps": res.steps,
            "newton": res.newton_iterations, "ok": res.completed}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=float, default=0.5)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="0.15 cycles, 1 repeat")
    args = ap.parse_args(argv)
    cycles, repeats = (0.15, 1) if args.quick else (args.cycles, args.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        hinge = _setup("gait_ik_hinge.yaml", cycles, Path(tmp) / "h")
        full = _setup("gait_ik.yaml", cycles, Path(tmp) / "a")
        knee = describe_knee(full[0])
        rows = {"hinge knee": lambda: _one(*hinge),
                "hinge, no floor": lambda: _one(*hinge, floor=False),
                "anatomical knee": lambda: _one(*full, knee=knee),
                "floor in numpy": lambda: _one(*hinge, numpy_floor=True)}
        _one(*hinge)  # warm-up: numba kernels compiled and cached
        results = {}
        for label, fn in rows.items():
            runs = [fn() for _ in range(repeats)]
            results[label] = {k: statistics.median(r[k] for r in runs)
                              for k in ("wall", "total", "span", "steps", "newton")}
            results[label]["ok"] = all(r["ok"] for r in runs)
    base = results["hinge knee"]["wall"] / results["hinge knee"]["span"]
    print(f"gait IK, normative walk, {cycles:g} cycles + lead-in, h = 1 ms, median of {repeats}")
    print(f"{'row':18s} {'s/sim-s':>8s} {'ms/step':>8s} {'Newton/step':>11s} {'steps':>6s} "
          f"{'vs hinge':>8s} {'wall+setup s':>12s}")
    for label, r in results.items():
        per = r["wall"] / r["span"]
        print(f"{label:18s} {per:8.2f} {1e3 * r['wall'] / max(r['steps'], 1):8.2f} "
              f"{r['newton'] / max(r['steps'], 1):11.2f} {r['steps']:6.0f} {per / base:8.2f} "
              f"{r['total']:12.1f}" + ("" if r["ok"] else "  (FAILED)"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
