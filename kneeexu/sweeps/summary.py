"""A sweep's summary: one row per point (CSV and markdown) and its figures plotted over the
swept values (over the point's index when the points are a list or the grid has several
keys)."""

from __future__ import annotations

import csv
import math
import numpy as np

from .. import plots
from .points import code_version


def _figure_names(result) -> list[str]:
    names: dict = {}
    for o in result.outcomes.values():
        for n, (_, unit) in o.figures.items():
            names.setdefault(n, unit)
    chosen = [n for n in result.sweep.outputs if n in names] if result.sweep.outputs else []
    return chosen or list(names)


def _units(result) -> dict:
    out: dict = {}
    for o in result.outcomes.values():
        for n, (_, unit) in o.figures.items():
            out.setdefault(n, unit)
    return out


def _number(v) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def write(result) -> dict:
    folder, sweep = result.folder, result.sweep
    units = _units(result)
    every = list(units)
    points = list(sweep.points)
    keys = list(dict.fromkeys(k for p in points for k in p.values))
    csv_path = folder / "summary.csv"
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["point", "status", "wall [s]"] + keys + [f"{n} [{units[n]}]" for n in every])
        for p in points:
            o = result.outcomes[p.name]
            w.writerow([p.name, o.status, f"{o.wall:.2f}"] + [p.values.get(k, "") for k in keys]
                       + [o.figures[n][0] if n in o.figures else "" for n in every])
    shown = _figure_names(result)
    code = code_version()
    lines = [f"# Sweep {sweep.name}", "", sweep.description, "",
             f"- base scenario: `{sweep.base}`; sweep file: `{sweep.file}`",
             f"- code: version {code['version']}, commit {code['commit'][:10]}, source "
             f"{code['source']}",
             f"- {len(points)} points: {len(result.ran)} run now, {len(result.skipped)} "
             f"finished before (skipped), "
             f"{sum(o.status != 'ok' for o in result.outcomes.values())} failed; "
             f"{result.wall:.1f} s wall", "",
             "| point | status | wall [s] | " + " | ".join(f"{n} [{units[n]}]" for n in shown)
             + " |", "|---|---|---|" + "---|" * len(shown)]
    for p in points:
        o = result.outcomes[p.name]
        cells = [f"{o.figures[n][0]:.4g}" if n in o.figures and _number(o.figures[n][0])
                 is not None else "–" for n in shown]
        lines.append(f"| {p.name} | {o.status} | {o.wall:.1f} | " + " | ".join(cells) + " |")
    missing = [n for n in sweep.outputs if n not in units]
    if missing:
        # Named in the sweep file, reported by no point (a typo, or a figure these runs lack).
        lines += ["", "Outputs no point reported: " + ", ".join(missing)
                  + " (every figure the points reported is in summary.csv)"]
    failed = [(n, o) for n, o in result.outcomes.items() if o.status != "ok"]
    if failed:
        lines += ["", "## Failed points (their failure.txt and partial data are kept)", ""]
        lines += [f"- {n}: {o.message}" for n, o in failed]
    if result.superseded:
        lines += ["", "## Results from other code or another scenario (not reused)", ""]
        lines += [f"- {n}: {other}; moved to `{dest}`" for n, other, dest in result.superseded]
    if result.resumed:
        lines += ["", "Stopped mid-run before and run again: " + ", ".join(result.resumed)]
    md_path = folder / "summary.md"
    md_path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    paths = {"csv": csv_path, "markdown": md_path}
    groups = {}
    one = len(keys) == 1 and all(_number(p.values.get(keys[0])) is not None for p in points)
    x = np.array([_number(p.values[keys[0]]) if one else i for i, p in enumerate(points)],
                 dtype=float)
    for n in shown:
        y = np.array([_number(result.outcomes[p.name].figures.get(n, (None,))[0])
                      if n in result.outcomes[p.name].figures else None for p in points],
                     dtype=float)
        if np.isfinite(y).any():
            groups[f"{n} [{units[n]}]"] = {sweep.name: (x, y)}
    if groups:
        paths["png"] = plots.panels(folder / "summary.png", groups,
                                    xlabel=keys[0] if one else "point (index in summary.md)",
                                    ylabel="", title=f"sweep {sweep.name}")
    return paths
