"""What the plates weigh the subject at, beside the model's mass.

Over whole strides of steady level walking the vertical ground force averages body weight (the
centre of mass starts and ends a stride at nearly the same vertical speed), so the plates'
mean over a stride in which they measured every step is their own measure of the subject's
weight. A model lighter or heavier than that predicts every vertical force off by the ratio,
whatever its muscles do; the ratio cannot say whether the model's mass or the plates' gain is
wrong, only that they disagree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..units import GRAVITY
from ..virtual_lab.gaps import true_runs
from .grf_phases import MIN_STANCE


@dataclass(frozen=True)
class PlateWeight:
    weight: float                 # median over the windows [N]
    low: float                    # least and most over the windows [N]
    high: float
    stride: float                 # the window's length: one stride [s]
    windows: tuple                # (first start, last start) of the windows [s]
    stride_from: str              # whose heel strikes timed the stride

    def line(self, model_mass: float) -> str:
        """The report's line against the model's mass [t] (masses printed in kg)."""
        mass = self.weight / -GRAVITY          # t: N / (mm/s²)
        return (f"- the plates weigh the subject at {self.weight:.0f} N ({1e3 * mass:.1f} kg; "
                f"{self.low:.0f}–{self.high:.0f} N over windows of one stride, {self.stride:.3f} s "
                f"by {self.stride_from}, starting {self.windows[0]:.3f}–{self.windows[1]:.3f} s): "
                f"{100.0 * (mass / model_mass - 1.0):+.1f} % against the model's "
                f"{1e3 * model_mass:.1f} kg")


def stride_time(time, vertical: dict, threshold: float = 20.0) -> float | None:
    """The shortest time [s] between two heel strikes of one foot in ``vertical`` ({foot: (N,)
    force [N]}), or None if no foot strikes twice. A heel strike starts a stance of at least
    :data:`~.grf_phases.MIN_STANCE` (a plate's noise crosses the threshold for a sample)."""
    t = np.asarray(time, float)
    best = None
    for f in vertical.values():
        ons = [t[a] for a, b in true_runs(np.nan_to_num(np.asarray(f, float)) > threshold)
               if a > 0 and t[b] - t[a] >= MIN_STANCE]
        for a, b in zip(ons, ons[1:]):
            best = b - a if best is None else min(best, b - a)
    return best


def plate_weight(time, plates: dict, beside: dict, stride: float | None = None,
                 stride_from: str = "the plates' heel strikes",
                 threshold: float = 20.0) -> PlateWeight | None:
    """The plates' mean total vertical force [N] over windows of one ``stride`` [s] (default:
    :func:`stride_time` of the plates) that hold no step beside the plates (``beside``: {foot:
    [(first, last) [s]]}, :func:`~.gait_outputs.off_plate_spans`) and lie inside the plates'
    record; ``plates``: {foot: (N,) vertical force [N], NaN outside the record} on ``time``
    [s]. None when no such window fits."""
    t = np.asarray(time, float)
    if stride is None:
        stride = stride_time(t, plates, threshold)
    if stride is None or len(t) < 3:
        return None
    total = sum(np.asarray(f, float) for f in plates.values())
    n = int(round(stride / float(np.median(np.diff(t)))))
    if len(t) <= n:
        return None
    # Window i holds samples i .. i+n-1 and spans t[i] .. t[i+n]; its sums by running totals.
    i = np.arange(len(t) - n)
    ok = np.ones(len(i), bool)
    for x, y in (s for v in beside.values() for s in v):
        ok &= ~((x <= t[i + n]) & (y >= t[i]))
    seen = np.isfinite(total)
    unseen = np.concatenate([[0], np.cumsum(~seen)])
    ok &= unseen[i + n] == unseen[i]
    if not ok.any():
        return None
    running = np.concatenate([[0.0], np.cumsum(np.where(seen, total, 0.0))])
    means = (running[i + n] - running[i])[ok] / n
    starts = t[i[ok]]
    return PlateWeight(float(np.median(means)), float(means.min()), float(means.max()),
                       float(n * np.median(np.diff(t))), (float(starts[0]), float(starts[-1])),
                       stride_from)
