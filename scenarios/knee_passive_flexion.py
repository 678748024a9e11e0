"""Passive knee flexion: settle at extension, flex 0 -> max -> 0, record the knee's response.

    python scenarios/knee_passive_flexion.py [scenario.yaml] [--run NAME]

Default: the generated default knee (knee_passive_flexion.yaml); the real MRI knee with
knee_passive_flexion_lenhart.yaml. Writes results/<scenario>/<run>/: scenario.resolved.yaml,
passive_flexion.csv (units in the header), passive_flexion_arrays.npz (per-element patellar
pressure, wedge positions; units stored), notes.txt, bundle_length_vs_flexion.png,
contact_forces_vs_flexion.png and patellar_pressure_<angle>deg.png. A failed run leaves
failure.txt, last_good_state.npz and the data recorded until the failure there.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from kneeexu import scenario
from kneeexu.errors import KneeexuError
from kneeexu.experiments import flexion_outputs, passive_flexion
from kneeexu.knee import describe_knee
from kneeexu.results import new_run_dir

HERE = Path(__file__).resolve().parent


def prepare(path: Path = HERE / "knee_passive_flexion.yaml", overrides: dict | None = None):
    """The validated scenario (tests call this with short overrides)."""
    return scenario.load(path, overrides=overrides)


def main(path: Path = HERE / "knee_passive_flexion.yaml", run: str | None = None,
         overrides: dict | None = None, root: Path | None = None, progress=print) -> Path:
    t0 = time.perf_counter()
    sc = prepare(path, overrides)
    run_dir = new_run_dir(sc.name, run, root)
    scenario.write_resolved(sc, run_dir, source=path)
    progress(f"{sc.name}: knee '{sc.geometry.knee}' -> {run_dir}")
    knee = describe_knee(sc)
    result = passive_flexion.run(knee, sc, progress=progress, run_dir=run_dir)
    flexion_outputs.write_outputs(run_dir, flexion_outputs.collect(result), sc.name)
    progress(f"done in {time.perf_counter() - t0:.1f} s")
    return run_dir


def cli(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", type=Path, default=HERE / "knee_passive_flexion.yaml")
    ap.add_argument("--run", default=None, help="run folder name (default: a timestamp)")
    args = ap.parse_args(argv)
    try:
        main(args.scenario, args.run)
    except KneeexuError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(cli())
