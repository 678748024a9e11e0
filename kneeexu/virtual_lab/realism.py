"""Measurement realism: camera noise, dropouts and soft-tissue artifact on exact markers.

Positions mm, time s. Every random draw comes from ``seed``, and each effect has its own stream,
so switching one effect on does not change the draws of another.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kneeexu.errors import InputError
from kneeexu.io.markers import MarkerData

_STREAM_ARTIFACT, _STREAM_NOISE, _STREAM_DROPOUT = 0, 1, 2


@dataclass(frozen=True)
class Realism:
    """What to add to exact markers; the defaults add nothing.

    noise_sd [mm]: iid Gaussian per coordinate and frame.
    dropout_rate [gaps per marker per second] and dropout_duration [s, mean gap length,
    exponential]: random gaps set to NaN.
    skin_artifact [mm]: amplitude of a motion-driven artifact, ``skin_artifact * s(t) * u``
    with ``s`` the caller's driver in [-1, 1] and ``u`` a fixed random unit vector per marker.
    seed: random seed.
    """

    noise_sd: float = 0.0
    dropout_rate: float = 0.0
    dropout_duration: float = 0.0
    skin_artifact: float = 0.0
    seed: int = 0

    def __post_init__(self):
        for key in ("noise_sd", "dropout_rate", "dropout_duration", "skin_artifact"):
            v = getattr(self, key)
            if not (np.isfinite(v) and v >= 0):
                raise InputError("realism setting", key=key, expected="a number >= 0", got=v)
        if self.dropout_rate > 0 and not self.dropout_duration > 0:
            raise InputError("dropouts need a length", key="dropout_duration",
                             expected="> 0 s when dropout_rate > 0", got=self.dropout_duration)


def _driver(driver, n: int) -> np.ndarray:
    if driver is None:
        raise InputError("skin_artifact > 0 needs a driver signal", key="driver",
                         expected=f"an array of {n} values in [-1, 1]")
    s = np.asarray(driver, dtype=float)
    if s.shape != (n,) or not np.all(np.isfinite(s)) or np.any(np.abs(s) > 1 + 1e-12):
        raise InputError("driver signal", key="driver",
                         expected=f"{n} finite values in [-1, 1]", got=s.shape)
    return s


def apply_realism(data: MarkerData, realism: Realism = Realism(), driver=None):
    """Apply ``realism`` to ``data`` (exact positions, mm). ``driver``: (N,) in [-1, 1] on
    ``data.time``, needed only for skin artifact. Returns (new MarkerData, truth) where truth is
    a JSON-able dict of what was applied: settings, per-marker artifact directions and the gap
    intervals [s] (times of the first and last frame set to NaN; gaps may overlap)."""
    n, m = data.positions.shape[:2]
    pos = data.positions.copy()
    rngs = [np.random.default_rng([int(realism.seed), k]) for k in range(3)]
    truth = {"seed": int(realism.seed), "noise_sd": float(realism.noise_sd),
             "dropout_rate": float(realism.dropout_rate),
             "dropout_duration": float(realism.dropout_duration),
             "skin_artifact": float(realism.skin_artifact),
             "units": {"length": "mm", "time": "s"}, "artifact_directions": {}, "gaps": []}

    if realism.skin_artifact > 0:
        s = _driver(driver, n)
        u = rngs[_STREAM_ARTIFACT].normal(size=(m, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        pos += realism.skin_artifact * s[:, None, None] * u[None, :, :]
        truth["artifact_directions"] = {name: u[j].tolist() for j, name in enumerate(data.names)}

    if realism.noise_sd > 0:
        pos += rngs[_STREAM_NOISE].normal(scale=realism.noise_sd, size=pos.shape)

    if realism.dropout_rate > 0 and n > 0:
        rng = rngs[_STREAM_DROPOUT]
        t0, t1 = float(data.time[0]), float(data.time[-1])
        span = t1 - t0 + 1.0 / data.rate
        for j, name in enumerate(data.names):
            for _ in range(rng.poisson(realism.dropout_rate * span)):
                start = rng.uniform(t0, t0 + span)
                length = rng.exponential(realism.dropout_duration)
                hit = np.flatnonzero((data.time >= start) & (data.time <= start + length))
                if hit.size == 0:  # a gap shorter than a frame still loses the nearest frame
                    hit = np.array([int(np.argmin(np.abs(data.time - start)))])
                pos[hit, j, :] = np.nan
                truth["gaps"].append({"marker": name, "start": float(data.time[hit[0]]),
                                      "end": float(data.time[hit[-1]])})
    return MarkerData(data.time.copy(), pos, list(data.names), data.rate), truth
