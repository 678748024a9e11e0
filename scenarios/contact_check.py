"""Contact check: force versus approach for each contact pair of a knee, at several flexions.

    python scenarios/contact_check.py [scenario.yaml] [--run NAME]

Writes results/<scenario>/<run>/: scenario.resolved.yaml, contact_check.csv (units in the
header), force_vs_approach.png and one pressure map per pair at the deepest approach.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from kneeexu import plots, scenario, study
from kneeexu.experiments import contact_check
from kneeexu.knee.geometry import load_knee
from kneeexu.results import write_table
from kneeexu.units import from_internal

HERE = Path(__file__).resolve().parent


def prepare(path: Path = HERE / "contact_check.yaml", overrides: dict | None = None):
    """The validated scenario (tests call this with short overrides)."""
    return scenario.load(path, overrides=overrides)


def main(path: Path = HERE / "contact_check.yaml", run: str | None = None,
         overrides: dict | None = None, root: Path | None = None, progress=print) -> Path:
    t0 = time.perf_counter()
    sc, run_dir = study.start_run(path, overrides, run, root, progress)
    knee = load_knee(sc.geometry)
    result = contact_check.run(knee, sc, progress)
    write_table(run_dir / "contact_check.csv", result.channels)
    (run_dir / "notes.txt").write_text("\n".join(result.notes) + "\n")
    _plots(run_dir, sc, result)
    progress(f"done in {time.perf_counter() - t0:.1f} s")
    return run_dir


def _plots(run_dir: Path, sc, result):
    ch = {c.name: c for c in result.channels}
    idx = ch["pair_index"].values.astype(int)
    names = list(sc.contacts)
    flex = from_internal(ch["flexion"].values, "deg")
    series, xs = {}, {}
    for j, name in enumerate([n for n in names if sc.contacts[n].enabled]):
        for angle in sorted(set(flex[idx == j])):
            sel = (idx == j) & (flex == angle)
            key = f"{name} {angle:.0f} deg"
            xs[key], series[key] = ch["approach"].values[sel], ch["force"].values[sel]
    plots.lines(run_dir / "force_vs_approach.png", xs, series, xlabel="approach beyond first touch [mm]",
                ylabel="contact force [N]", title=f"{sc.name}: contact force vs approach")
    for (pair, i), (pts, p) in result.pressures.items():
        angle = from_internal(sc.experiment.flexion_angles[i], "deg")
        plots.pressure_map(run_dir / f"pressure_{pair}_{angle:.0f}deg.png", pts, p,
                           title=f"{pair} at {angle:.0f} deg flexion, "
                                 f"{sc.experiment.approach[-1]:.2f} mm approach")


def cli(argv=None) -> int:
    return study.cli(main, HERE / "contact_check.yaml", __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(cli())
