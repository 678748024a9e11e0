"""What describing a knee again costs, with and without what a loaded geometry keeps.

A loop, a sweep or a study describes the knee once per run. A loaded geometry keeps what its
meshes alone give (``KneeGeometry.derived``: articular sheets, meniscus wedges and their facing
points, distance fields, mass properties) and the reader keeps parsed scenario files.

- Baseline: the same description on a fresh copy of the geometry (``dataclasses.replace``:
  nothing derived yet) with the parsed files forgotten, so every derivation is redone; the
  distance fields still come from the disk cache, as they did before.
- Reused: the description on the loaded geometry.

Both run alternately in this one process; medians of ``--repeats`` and their ratio are printed
per knee. Then one whole run of the loop's model (``scenarios/undeclared_effects.yaml``, 0.2 s
settle and a 2 s flexion cycle of the tibiofemoral knee) both ways.

    python benchmarks/knee_describe.py [--repeats N] [--knees default lenhart implant]

The Lenhart and implant knees need ``../shared/data``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import time

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

from kneeexu import scenario  # noqa: E402
from kneeexu.experiments import passive_flexion  # noqa: E402
from kneeexu.experiments.flexion_model import FlexionModel  # noqa: E402
from kneeexu.knee import describe_knee  # noqa: E402
from kneeexu.knee.geometry import load_knee  # noqa: E402
from kneeexu.paths import PROJECT_ROOT  # noqa: E402
from kneeexu.scenario import reader  # noqa: E402

SCENARIOS = {"default": "knee_passive_flexion.yaml",
             "lenhart": "knee_passive_flexion_lenhart_literature.yaml",
             "implant": "knee_passive_flexion_gc4_jw.yaml"}
LOOP_SCENARIO = PROJECT_ROOT / "scenarios" / "undeclared_effects.yaml"


def _describe(path, reuse: bool) -> float:
    if not reuse:
        reader._PARSED.clear()
    t0 = time.perf_counter()
    sc = scenario.load(path)
    geometry = load_knee(sc.geometry)
    describe_knee(sc, geometry if reuse else dataclasses.replace(geometry))
    return time.perf_counter() - t0


def _loop_run(model: FlexionModel, reuse: bool) -> float:
    if not reuse:
        reader._PARSED.clear()
    t0 = time.perf_counter()
    sc = model.resolved({})
    geometry = load_knee(sc.geometry)
    knee = describe_knee(sc, geometry if reuse else dataclasses.replace(geometry))
    model.outputs(passive_flexion.run(knee, sc, progress=lambda _m: None))
    return time.perf_counter() - t0


def _row(label: str, fn, repeats: int) -> None:
    fn(True)  # loads the geometry and fills what it keeps; not timed
    times = {False: [], True: []}
    for _ in range(repeats):
        for reuse in (False, True):
            times[reuse].append(fn(reuse))
    base, new = (statistics.median(times[k]) for k in (False, True))
    print(f"{label:42s} {base:9.3f} s {new:9.3f} s {base / new:8.1f}x", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--knees", nargs="+", choices=sorted(SCENARIOS), default=sorted(SCENARIOS))
    args = ap.parse_args(argv)
    print(f"medians of {args.repeats}, alternating in one process")
    print(f"{'':42s} {'baseline':>11s} {'reused':>11s} {'ratio':>9s}")
    for knee in args.knees:
        path = PROJECT_ROOT / "scenarios" / SCENARIOS[knee]
        _row(f"describe_knee, {knee} ({SCENARIOS[knee]})", lambda r: _describe(path, r),
             args.repeats)
    model = FlexionModel(LOOP_SCENARIO)
    _row("one run of the loop's model (undeclared_effects)", lambda r: _loop_run(model, r),
         args.repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
