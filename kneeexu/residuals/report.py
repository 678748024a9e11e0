"""Residual reports: a PNG of every channel, a markdown table and a CSV of the metrics.

``results`` is what :func:`kneeexu.residuals.compare` returns (``{name: (Aligned, Metrics)}``);
``display_units`` maps a channel to the unit shown (default: the channel's measurement unit).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from ..plots import plt  # Agg backend already selected there
from ..units import from_internal

_COLS = ("n", "rms", "bias", "peak", "t_peak_s", "r2")


def _unit(name: str, metrics, display_units: dict | None) -> str:
    return (display_units or {}).get(name) or metrics.unit


def _rows(results: dict, display_units: dict | None) -> list[dict]:
    return [m.as_dict(_unit(name, m, display_units)) for name, (_, m) in results.items()]


def plot_channels(path: Path, results: dict, display_units: dict | None = None) -> Path:
    """One panel per channel: measured and predicted vs time [s], the residual (predicted −
    measured) in a smaller panel underneath sharing the time axis."""
    n = max(len(results), 1)
    fig = plt.figure(figsize=(7.0, 3.6 * n), dpi=100)
    # Nested grids: tight spacing inside a channel's pair, room for titles between channels.
    outer = fig.add_gridspec(n, 1, hspace=0.45)
    for k, (name, (a, m)) in enumerate(results.items()):
        unit = _unit(name, m, display_units)
        pair = outer[k].subgridspec(2, 1, height_ratios=[3, 1], hspace=0.08)
        top = fig.add_subplot(pair[0])
        low = fig.add_subplot(pair[1], sharex=top)
        top.plot(a.time, from_internal(a.measured, unit), ".", ms=3, label="measured")
        top.plot(a.time, from_internal(a.predicted, unit), "-", label="predicted")
        d = m.as_dict(unit)
        top.set_title(f"{name}: RMS {d['rms']:.3g} {unit}, bias {d['bias']:.3g} {unit}, "
                      f"R² {d['r2']:.3f}", fontsize=9)
        top.set_ylabel(f"{name} [{unit}]")
        top.legend(fontsize=7)
        top.grid(alpha=0.3)
        top.tick_params(labelbottom=False)
        low.plot(a.time, from_internal(a.residual, unit), color="C3", lw=1)
        low.axhline(0.0, color="k", lw=0.6)
        low.set_ylabel(f"res. [{unit}]", fontsize=8)
        low.set_xlabel("time [s]")
        low.grid(alpha=0.3)
    fig.subplots_adjust(left=0.14, right=0.97, top=0.96, bottom=0.07)
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def _fmt(v) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def metrics_table(results: dict, display_units: dict | None = None) -> str:
    """Markdown table, one row per channel, values in display units; missing channels (as
    listed by :class:`~kneeexu.residuals.Comparison`) are named beneath."""
    lines = ["| channel | unit | n | RMS | bias | peak | t_peak [s] | R² |",
             "|---|---|---|---|---|---|---|---|"]
    for d in _rows(results, display_units):
        lines.append("| " + " | ".join([d["name"], d["unit"]] + [_fmt(d[c]) for c in _COLS])
                     + " |")
    for attr, what in (("missing_predicted", "no prediction"), ("missing_measured",
                                                                 "no measurement")):
        names = getattr(results, attr, [])
        if names:
            lines.append(f"\n{what}: " + ", ".join(names))
    return "\n".join(lines) + "\n"


def write_metrics_csv(path: Path, results: dict, display_units: dict | None = None) -> Path:
    """CSV with one row per channel; rms/bias/peak in the row's ``unit``, t_peak in s."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["name", "unit", *_COLS, "dropped_outside", "dropped_nan"])
        for d in _rows(results, display_units):
            w.writerow([d["name"], d["unit"], *(_fmt(d[c]) for c in _COLS),
                        d["dropped_outside"], d["dropped_nan"]])
    return Path(path)
