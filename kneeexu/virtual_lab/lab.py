"""Record a virtual gait-lab session: body poses -> markers on the lab clock -> TRC/C3D files.

Poses are of each body in the lab (= femur) frame: x_lab = R @ x_body + t, t in mm, time in s.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kneeexu.errors import InputError
from kneeexu.io.c3d import write_c3d
from kneeexu.io.markers import MarkerData, mm_per_unit
from kneeexu.io.trc import write_trc
from kneeexu.virtual_lab.localizer import Localizer
from kneeexu.virtual_lab.realism import Realism, apply_realism

FORMATS = ("trc", "c3d")


@dataclass
class LabRecording:
    """What ``record`` wrote: the MarkerData (mm, s), file paths by format, and the truth."""

    data: MarkerData
    paths: dict
    truth_path: Path
    truth: dict


def _pose_rate(time: np.ndarray) -> float:
    return float(1.0 / np.median(np.diff(time))) if len(time) > 1 else 1.0


def marker_trajectories(time, poses: dict, localizers: list[Localizer]) -> MarkerData:
    """Exact marker positions [mm] in the lab frame at ``time`` (N,) [s].

    poses: body -> (R (N, 3, 3), t (N, 3) [mm]). Marker order follows ``localizers``. The
    MarkerData rate is the median rate of ``time`` (it need not be uniform).
    """
    time = np.asarray(time, dtype=float)
    n = len(time)
    names, tracks = [], []
    for loc in localizers:
        if loc.body not in poses:
            raise InputError(f"localizer '{loc.name}' is on body '{loc.body}', which has no pose",
                             key="poses", expected="one of " + ", ".join(poses))
        r, t = (np.asarray(a, dtype=float) for a in poses[loc.body])
        if r.shape != (n, 3, 3) or t.shape != (n, 3):
            raise InputError(f"pose of body '{loc.body}'", key=loc.body,
                             expected=f"R ({n}, 3, 3) and t ({n}, 3)", got=(r.shape, t.shape))
        tracks.append(np.einsum("nij,mj->nmi", r, loc.local()) + t[:, None, :])
        names += loc.names
    dup = sorted({x for x in names if names.count(x) > 1})
    if dup:
        raise InputError(f"marker names repeated across localizers: {', '.join(dup)}",
                         expected="unique marker names")
    pos = np.concatenate(tracks, axis=1) if tracks else np.zeros((n, 0, 3))
    return MarkerData(time, pos, names, _pose_rate(time))


def lab_clock(time, rate: float) -> np.ndarray:
    """Lab sample times [s]: time[0] + k / rate for every k within [time[0], time[-1]]."""
    time = np.asarray(time, dtype=float)
    k = int(np.floor((time[-1] - time[0]) * rate + 1e-9)) + 1
    return time[0] + np.arange(k) / rate


def _resample(data: MarkerData, t_lab: np.ndarray, rate: float) -> MarkerData:
    # Linear interpolation is enough: the truth model is sampled much faster than a lab camera.
    n, m = data.positions.shape[:2]
    flat = data.positions.reshape(n, 3 * m)
    out = np.stack([np.interp(t_lab, data.time, flat[:, c]) for c in range(3 * m)], axis=-1)
    return MarkerData(t_lab, out.reshape(len(t_lab), m, 3), data.names, rate)


def record(time, poses: dict, localizers: list[Localizer], *, rate: float,
           realism: Realism = Realism(), driver=None, out_dir, stem: str,
           formats=FORMATS, units: str = "mm") -> LabRecording:
    """Simulate a lab recording at ``rate`` [Hz] and write ``stem.trc`` / ``stem.c3d`` and
    ``stem_truth.json`` into ``out_dir``.

    time (N,) [s] and poses (body -> R (N,3,3), t (N,3) [mm]) are the truth model's; markers are
    resampled linearly onto the lab clock starting at time[0]. ``driver`` (N,) in [-1, 1] on the
    truth clock drives the skin artifact. ``units``: TRC length units (C3D is always mm). C3D
    needs time[0] * rate to be a whole frame.
    """
    formats = tuple(formats)
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise InputError(f"unknown output format(s): {', '.join(bad) or '(none given)'}",
                         key="formats", expected="some of " + ", ".join(FORMATS), got=list(formats))
    if not (np.isfinite(rate) and rate > 0):
        raise InputError("lab rate", key="rate", expected="a rate > 0 Hz", got=rate)
    mm_per_unit(units, key="units")  # fail before any file is written
    time = np.asarray(time, dtype=float)
    exact = marker_trajectories(time, poses, localizers)
    t_lab = lab_clock(time, rate)
    sampled = _resample(exact, t_lab, rate)
    if driver is not None and np.shape(driver) != time.shape:
        raise InputError("driver signal", key="driver", expected=f"{len(time)} values on the "
                         "truth clock", got=np.shape(driver))
    s_lab = None if driver is None else np.interp(t_lab, time, np.asarray(driver, dtype=float))
    data, realism_truth = apply_realism(sampled, realism, s_lab)

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {}
    if "trc" in formats:
        paths["trc"] = write_trc(out_dir / f"{stem}.trc", data, units=units)
    if "c3d" in formats:
        paths["c3d"] = write_c3d(out_dir / f"{stem}.c3d", data)
    truth = {"rate": float(rate), "start_time": float(t_lab[0]), "n_frames": len(t_lab),
             "marker_names": list(data.names), "trc_units": units,
             "localizers": [loc.to_json() for loc in localizers],
             "realism": realism_truth, "files": {k: p.name for k, p in paths.items()}}
    truth_path = out_dir / f"{stem}_truth.json"
    truth_path.write_text(json.dumps(truth, indent=2), encoding="utf-8")
    return LabRecording(data, paths, truth_path, truth)
