"""Marker trajectories shared by the TRC and C3D readers/writers.

Internal units: positions in mm, time in s, rate in Hz. Gaps (marker not seen) are NaN, never 0,
so that a gap can never be mistaken for a marker at the lab origin.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.signal import butter, filtfilt

def mm_per_unit(units: str, *, file=None, key: str = "Units") -> float:
    """Scale from a file's length ``units`` (case-insensitive, any length unit of
    :mod:`kneeexu.units`) to mm; anything else raises InputError naming the file and key."""
    from kneeexu.errors import InputError
    from kneeexu.units import parse_unit

    u = str(units).strip().lower()
    try:
        unit = parse_unit(u)
    except InputError:
        unit = None
    if unit is None or tuple(unit.dim) != (1, 0, 0):
        raise InputError(f"unknown units '{units}'", file=file, key=key,
                         expected="a length unit: mm, cm, m, um or in")
    return unit.factor


@dataclass
class MarkerData:
    """Marker trajectories.

    time: (N,) [s], strictly increasing. positions: (N, M, 3) [mm], NaN where a marker is missing.
    names: M unique marker names. rate: sampling rate [Hz].
    """

    time: np.ndarray
    positions: np.ndarray
    names: list[str]
    rate: float
    _index: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        self.time = np.asarray(self.time, dtype=float)
        self.positions = np.asarray(self.positions, dtype=float)
        self.names = [str(n) for n in self.names]
        self.rate = float(self.rate)
        n = self.time.shape[0] if self.time.ndim == 1 else -1
        if self.time.ndim != 1:
            raise ValueError(f"time must be 1-D (N,), got shape {self.time.shape}")
        if self.positions.shape != (n, len(self.names), 3):
            raise ValueError(f"positions must have shape (N, M, 3) = ({n}, {len(self.names)}, 3), "
                             f"got {self.positions.shape}")
        if not np.all(np.isfinite(self.time)) or np.any(np.diff(self.time) <= 0):
            raise ValueError("time must be finite and strictly increasing")
        dup = sorted({x for x in self.names if self.names.count(x) > 1})
        if dup:
            raise ValueError(f"marker names must be unique; repeated: {dup}")
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"rate must be a positive number of Hz, got {self.rate}")
        self._index = {name: i for i, name in enumerate(self.names)}

    def gaps(self) -> np.ndarray:
        """(N, M) boolean mask, True where a marker has any NaN coordinate in that frame."""
        return np.isnan(self.positions).any(axis=2)

    def marker(self, name: str) -> np.ndarray:
        """(N, 3) positions [mm] of marker ``name``; KeyError lists the available markers."""
        try:
            return self.positions[:, self._index[name], :]
        except KeyError:
            raise KeyError(f"no marker named '{name}'; available: {', '.join(self.names)}") from None


def low_pass(positions, rate: float, cutoff: float, order: int = 4) -> np.ndarray:
    """Zero-lag Butterworth low-pass [Hz] of marker positions (N, M, 3) along time, run by run
    over the finite stretches of each marker (gaps stay NaN; a stretch too short to pad is left
    as it is)."""
    b, a = butter(order // 2, cutoff / (0.5 * rate))  # filtfilt doubles the order
    out = np.array(positions, dtype=float)
    pad = 3 * max(len(a), len(b))
    for j in range(out.shape[1]):
        finite = np.all(np.isfinite(out[:, j]), axis=1)
        edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2]):
            if stop - start > pad:
                out[start:stop, j] = filtfilt(b, a, out[start:stop, j], axis=0)
    return out
