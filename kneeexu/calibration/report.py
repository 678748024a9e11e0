"""Writers for a zero-load-length calibration: l₀ table (CSV + markdown), convergence plot,
method comparison. Lengths mm, forces N, times s; ratios to the condyle width are unitless."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..errors import InputError  # noqa: E402
from .zero_load_length import CalibrationResult  # noqa: E402

# Header "name [unit]" as kneeexu.results.write_table; "1" is the unit parser's dimensionless.
L0_TABLE_HEADER = ["bundle", "imaging_length [mm]", "l0 [mm]", "l0/condyle_width [1]",
                   "peak_force_final [N]", "peak_length_final [mm]"]
_LOG_RANGE = 100.0  # max/min positive force ratio above which the plot uses a log axis


def _rows(result: CalibrationResult, imaging_length: Mapping[str, float],
          condyle_width: float) -> list[tuple]:
    if not (condyle_width > 0.0):
        raise InputError("condyle width must be positive", key="condyle_width",
                         expected="> 0 mm", got=condyle_width)
    final = result.final
    rows = []
    for b, l0 in result.l0.items():
        if b not in imaging_length:
            raise InputError(f"bundle '{b}' has no imaging length", key=f"imaging_length.{b}",
                             expected="an imaging length [mm] for every calibrated bundle")
        rows.append((b, float(imaging_length[b]), l0, l0 / condyle_width,
                     final.peak_force[b], final.peak_length[b]))
    return rows


def _summary(result: CalibrationResult) -> str:
    state = "yes" if result.converged else "NO"
    return (f"Method: {result.method}; converged: {state} ({result.message}); "
            f"iterations (l0 updates): {result.updates}; simulations: {result.simulations}; "
            f"wall time: {result.wall_time:.3g} s; threshold {result.threshold:g} N, "
            f"target {result.target:g} N.")


def write_l0_table(path_stem, result: CalibrationResult, imaging_length: Mapping[str, float],
                   condyle_width: float) -> tuple[Path, Path]:
    """Write ``<stem>.csv`` and ``<stem>.md``: imaging length vs final l₀ [mm] per bundle, both
    also divided by ``condyle_width`` [mm] (the source's Table 2.2), with the final peaks.
    Returns the two paths."""
    stem = Path(path_stem)
    rows = _rows(result, imaging_length, condyle_width)
    csv_path, md_path = stem.with_name(stem.name + ".csv"), stem.with_name(stem.name + ".md")
    with open(csv_path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(L0_TABLE_HEADER)
        for b, *values in rows:
            w.writerow([b] + [f"{v:.9g}" for v in values])
    lines = [f"# Zero-load lengths ({result.method})", "", _summary(result), "",
             f"Condyle width: {condyle_width:.2f} mm.", "",
             "| Bundle | Imaging distance [mm] | l0 [mm] | Imaging / condyle width [-] "
             "| l0 / condyle width [-] | Final peak force [N] |",
             "|---|---:|---:|---:|---:|---:|"]
    for b, img, l0, ratio, force, _ in rows:
        lines.append(f"| {b} | {img:.2f} | {l0:.2f} | {img / condyle_width:.3f} "
                     f"| {ratio:.3f} | {force:.1f} |")
    md_path.write_text("\n".join(lines) + "\n")
    return csv_path, md_path


def plot_convergence(path, result: CalibrationResult, threshold: float | None = None) -> Path:
    """PNG of each bundle's peak force [N] per simulation, with the threshold line. Log y when
    the forces span more than a factor 100 (zero forces, slack bundles, are then not drawn);
    failed (not completed) runs are marked with a red x on the threshold line."""
    threshold = result.threshold if threshold is None else float(threshold)
    n = np.arange(1, result.simulations + 1)
    forces = {b: np.array([r.peak_force[b] for r in result.iterations]) for b in result.l0}
    positive = np.concatenate([f[f > 0.0] for f in forces.values()] + [np.array([threshold])])
    log = positive.max() / positive.min() > _LOG_RANGE
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    for b, f in forces.items():
        ax.plot(n, np.where(f > 0.0, f, np.nan) if log else f, marker=".", label=b)
    ax.axhline(threshold, color="k", linestyle="--", linewidth=1.0,
               label=f"threshold {threshold:g} N")
    failed = [i + 1 for i, r in enumerate(result.iterations) if not r.completed]
    if failed:
        ax.plot(failed, [threshold] * len(failed), "rx", markersize=9, label="run failed")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("simulation")
    ax.set_ylabel("peak force [N]")
    ax.set_xticks(n)
    ax.set_title(f"l0 calibration ({result.method}): "
                 f"{'converged' if result.converged else 'NOT converged'}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2 if len(forces) > 8 else 1)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def compare_methods_markdown(results: Mapping[str, CalibrationResult]) -> str:
    """Markdown table, one row per ``{label: result}``: l₀ updates, simulations, wall time [s],
    converged, max final peak force [N]."""
    lines = ["| Method | Iterations (l0 updates) | Simulations | Wall time [s] | Converged "
             "| Max final force [N] |", "|---|---:|---:|---:|---|---:|"]
    for label, r in results.items():
        lines.append(f"| {label} | {r.updates} | {r.simulations} | {r.wall_time:.3g} "
                     f"| {'yes' if r.converged else 'no'} | {r.final.max_force:.2f} |")
    return "\n".join(lines) + "\n"
