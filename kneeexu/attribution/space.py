"""The residual as one vector over fixed measurement samples, in units of each channel's noise.

Every evaluation of a candidate must give a vector of the same samples, so the samples are fixed
once from the measurement: finite values inside the optional window. Predictions are resampled
linearly onto them, holding the prediction's end values where a clock shift moves a sample past
its span (the knee motions start and end at rest, so the held value is the true one).
Residual = (predicted − measured) / σ, σ the channel's noise level (internal units): a model
that is right up to noise gives a sum of squares near the number of samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..residuals import Series
from ..residuals.compare import _check_dims, _interp

BLOCK = 0.2  # [s] interleaved fold blocks: longer than the noise's, shorter than the motion's scale


def estimate_noise(series: Series, floor: float = 0.0) -> float:
    """Noise level [internal units] of a smoothly varying channel from its second differences:
    for white noise of level σ, x[i+1] − 2x[i] + x[i−1] has variance 6σ²; the median absolute
    deviation keeps steps and gaps from inflating it. At least ``floor``."""
    v = series.to_internal().values
    d2 = v[2:] - 2.0 * v[1:-1] + v[:-2]
    d2 = d2[np.isfinite(d2)]
    if len(d2) < 5:
        raise InputError(f"channel '{series.name}': too few finite samples to estimate its noise",
                         key=series.name, expected="at least 7 consecutive finite samples")
    mad = np.median(np.abs(d2 - np.median(d2)))
    return max(float(1.4826 * mad / np.sqrt(6.0)), float(floor))


@dataclass(frozen=True)
class _Channel:
    name: str
    unit: str          # internal unit of the channel
    time: np.ndarray   # measurement clock [s]
    measured: np.ndarray
    sigma: float


class ResidualSpace:
    """Measured channels on fixed samples with noise levels and folds.

    measured: {name: Series}; noise: {name: σ} in internal units (missing channels are
    estimated with :func:`estimate_noise`); window (t0, t1) [s]: samples kept; split:
    "halves" (each channel's samples before / after the middle of its span: for a flexion
    cycle, flexing vs extending) or a callable time -> fold index (0 or 1), e.g. by cycle.
    noise_floor: {internal unit: σ_min} (e.g. {"mm": 0.5, "rad": 0.0175}): estimated noise
    levels are raised to it (frame-to-frame jitter understates the error of smoothed or
    binned measurements).
    """

    def __init__(self, measured: dict, noise: dict | None = None, *, channels=None,
                 window: tuple[float, float] | None = None, split="halves",
                 noise_floor: dict | None = None):
        names = list(channels) if channels is not None else sorted(measured)
        missing = [n for n in names if n not in measured]
        if missing:
            raise InputError(f"channels without measurements: {', '.join(missing)}",
                             key="channels", expected="names of measured channels")
        noise = dict(noise or {})
        self.channels: list[_Channel] = []
        folds = []
        for name in names:
            m = measured[name].to_internal()
            keep = np.isfinite(m.values)
            if window is not None:
                keep &= (m.time >= window[0]) & (m.time <= window[1])
            if np.count_nonzero(keep) < 3:
                raise InputError(f"channel '{name}': fewer than 3 usable samples", key=name,
                                 expected="finite measured samples inside the window")
            floor = float((noise_floor or {}).get(m.unit, 0.0))
            sigma = (float(noise[name]) if name in noise
                     else estimate_noise(measured[name], floor=floor))
            if not sigma > 0:
                raise InputError(f"channel '{name}': noise level must be > 0", key=name,
                                 expected="σ > 0 (internal units)", got=sigma)
            ch = _Channel(name, m.unit, m.time[keep], m.values[keep], sigma)
            self.channels.append(ch)
            folds.append(self._fold(ch.time, split, name))
        self.fold = np.concatenate(folds)
        self.sizes = [len(c.time) for c in self.channels]
        self.measured_series = {c.name: measured[c.name] for c in self.channels}

    @staticmethod
    def _fold(t: np.ndarray, split, name: str) -> np.ndarray:
        if split == "halves":
            return (t > 0.5 * (t[0] + t[-1])).astype(int)
        if callable(split):
            f = np.asarray(split(t), dtype=int)
            if f.shape != t.shape or not set(np.unique(f)) <= {0, 1}:
                raise InputError(f"channel '{name}': split must give fold 0 or 1 per sample",
                                 key="split", expected="a callable time -> {0, 1}")
            return f
        raise InputError("unknown split", key="split", expected="'halves' or a callable",
                         got=split)

    @property
    def n(self) -> int:
        return int(sum(self.sizes))

    @property
    def times(self) -> np.ndarray:
        """Each sample's time [s], in the residual vector's order."""
        return np.concatenate([c.time for c in self.channels])

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.channels]

    @property
    def sigma(self) -> dict[str, float]:
        return {c.name: c.sigma for c in self.channels}

    def vector(self, predicted: dict) -> np.ndarray:
        """(predicted − measured) / σ over every sample; raises if a channel is missing or the
        prediction is not finite there."""
        parts = []
        for c in self.channels:
            p = predicted.get(c.name)
            if p is None:
                raise InputError(f"the model did not predict channel '{c.name}'", key=c.name,
                                 expected="a predicted Series for every measured channel")
            _check_dims(p, self.measured_series[c.name], c.name)
            p = p.to_internal()
            v = _interp(p.time, p.values, np.clip(c.time, p.time[0], p.time[-1]))
            if not np.all(np.isfinite(v)):
                raise InputError(f"prediction of '{c.name}' is not finite at the measured "
                                 "samples", key=c.name, expected="finite predicted values")
            parts.append((v - c.measured) / c.sigma)
        return np.concatenate(parts)

    def artefact(self, control: dict, baseline: dict) -> np.ndarray:
        """(baseline prediction − control measurement) / σ on this space's samples: what a
        right model leaves against a nothing-hidden control (the lab's film of the baseline's
        own motion). The control's finite samples are interpolated onto these samples."""
        parts = []
        for c in self.channels:
            m, p = control.get(c.name), baseline.get(c.name)
            if m is None or p is None:
                raise InputError(f"a control or the baseline lacks channel '{c.name}'",
                                 key=c.name, expected="every measured channel in each control")
            m, p = m.to_internal(), p.to_internal()
            ok = np.isfinite(m.values)
            if np.count_nonzero(ok) < 3:
                raise InputError(f"control channel '{c.name}': fewer than 3 finite samples",
                                 key=c.name, expected="a filmed control of the whole motion")
            tm = m.time[ok]
            diff = _interp(p.time, p.values, np.clip(tm, p.time[0], p.time[-1])) - m.values[ok]
            parts.append(np.interp(c.time, tm, diff) / c.sigma)
        return np.concatenate(parts)

    def fold_schemes(self, block: float = BLOCK) -> dict[str, np.ndarray]:
        """Splits of the samples into two folds that can tell effects apart: "halves" (the
        loop's split: flexing vs extending), "blocks" (``block`` seconds alternating: two
        samples of the same motion) and "channels" (translations vs rotations, or channels
        alternating where all share a unit)."""
        times = self.times
        t0 = min(float(c.time[0]) for c in self.channels)
        units = [c.unit for c in self.channels]
        if len(set(units)) > 1:
            group = [int(u != units[0]) for u in units]
        else:
            group = [i % 2 for i in range(len(units))]
        channels = np.concatenate([np.full(n, g) for g, n in zip(group, self.sizes)])
        return {"halves": self.fold,
                "blocks": (np.floor((times - t0) / block).astype(int) % 2),
                "channels": channels}

    def per_channel(self, r: np.ndarray) -> dict[str, np.ndarray]:
        """Split a residual vector back into channels (still in σ units)."""
        out, i = {}, 0
        for c, size in zip(self.channels, self.sizes):
            out[c.name] = r[i:i + size]
            i += size
        return out
