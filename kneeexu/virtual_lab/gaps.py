"""Bridge short marker gaps by interpolation; report every gap, bridged or not.

Times in s, positions in mm. A gap is a run of frames where a marker has any NaN coordinate;
its duration is the time the marker was unseen: (last - first missing frame) + 1 / rate [s].
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline

from kneeexu.errors import InputError
from kneeexu.io.markers import MarkerData

BRIDGED = "bridged"
TOO_LONG = "left open: longer than max_gap"
AT_EDGE = "left open: at the start/end"


class GapRecord(NamedTuple):
    marker: str
    start: float  # time of the first missing frame [s]
    end: float  # time of the last missing frame [s]
    duration: float  # [s]
    status: str


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True in ``mask``."""
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1))


def _linear(tv: np.ndarray, xv: np.ndarray):
    return lambda q: np.stack([np.interp(q, tv, xv[:, k]) for k in range(3)], axis=-1)


def bridge_gaps(data: MarkerData, max_gap: float = 0.1) -> tuple[MarkerData, list[GapRecord]]:
    """Fill interior gaps no longer than ``max_gap`` [s] by a cubic spline through the marker's
    visible samples (linear when fewer than 4 are visible). Longer gaps and gaps touching the
    first/last frame stay NaN -- extrapolating a marker is guessing. Returns the new MarkerData
    (the input is not modified) and one GapRecord per gap, in marker then time order."""
    if not (np.isfinite(max_gap) and max_gap >= 0):
        raise InputError("max_gap", key="max_gap", expected="a duration >= 0 s", got=max_gap)
    pos = data.positions.copy()
    t = data.time
    n = len(t)
    gaps = data.gaps()
    report: list[GapRecord] = []
    for j, name in enumerate(data.names):
        runs = _runs(gaps[:, j])
        if not runs:
            continue
        vis = ~gaps[:, j]
        interp = None
        for a, b in runs:
            duration = float(t[b] - t[a] + 1.0 / data.rate)
            if a == 0 or b == n - 1:
                status = AT_EDGE
            elif duration > max_gap + 1e-9:  # tolerance: 5 frames at 100 Hz must equal 0.05 s
                status = TOO_LONG
            else:
                status = BRIDGED
                if interp is None:
                    tv, xv = t[vis], data.positions[vis, j, :]
                    interp = CubicSpline(tv, xv, axis=0) if len(tv) >= 4 else _linear(tv, xv)
                pos[a:b + 1, j, :] = interp(t[a:b + 1])
            report.append(GapRecord(name, float(t[a]), float(t[b]), duration, status))
    return MarkerData(t.copy(), pos, list(data.names), data.rate), report
