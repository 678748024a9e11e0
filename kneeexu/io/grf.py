"""Measured ground reaction forces per foot: a force-plate .mot (OpenSim's layout) and the
ExternalLoads .xml that assigns each plate to a foot body, or a C3D's plates, which no file
assigns, given to the foot over them (:func:`plate_foot_loads`).

Internal units: N, mm (plate centres of pressure come in metres), s. A foot's force is the sum
of its plates'; its centre of pressure is the force-weighted mean of theirs, NaN while it
carries less than ``threshold`` (no contact). :func:`resampled` puts them on another clock (a
2000 Hz plate on a 100 Hz IK record), interpolating linearly: it never refuses a rate.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .mot import read_mot

FOOT_BODIES = {"calcn_r": "r", "calcn_l": "l"}


@dataclass(frozen=True)
class PlateAssignment:
    name: str
    body: str
    force: str      # column prefix, e.g. ground_force_1_v (…x, …y, …z)
    point: str      # e.g. ground_force_1_p


def read_external_loads(path) -> tuple[list[PlateAssignment], str | None]:
    """The plates of an OpenSim ExternalLoads file and the data file it names."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise InputError(f"cannot read external loads: {exc}", file=path) from None
    out = []
    for ef in root.iter("ExternalForce"):
        def text(tag):
            el = ef.find(tag)
            return None if el is None or el.text is None else el.text.strip()
        for tag in ("applied_to_body", "force_identifier", "point_identifier"):
            if not text(tag):
                raise InputError(f"ExternalForce '{ef.get('name')}' lacks {tag}", file=path,
                                 key=tag)
        for tag in ("force_expressed_in_body", "point_expressed_in_body"):
            if text(tag) not in (None, "ground"):
                raise InputError(f"ExternalForce '{ef.get('name')}': {tag} is {text(tag)}",
                                 file=path, key=tag, expected="ground")
        out.append(PlateAssignment(ef.get("name"), text("applied_to_body"),
                                   text("force_identifier"), text("point_identifier")))
    if not out:
        raise InputError("no ExternalForce in the file", file=path)
    datafile = root.find(".//datafile")
    return out, (None if datafile is None or not (datafile.text or "").strip()
                 else datafile.text.strip())


@dataclass
class FootLoads:
    """time (N,) [s]; force and cop per foot ("r"/"l"): (N, 3) [N], [mm]; plates per foot."""

    time: np.ndarray
    force: dict
    cop: dict
    plates: dict


def foot_loads(grf_path, loads_path, threshold: float = 20.0) -> FootLoads:
    """Per-foot loads from a plate .mot and its ExternalLoads .xml (plates on calcn_r/_l)."""
    plates, _ = read_external_loads(loads_path)
    table = read_mot(grf_path, strict=False)
    n = len(table.time)
    force = {s: np.zeros((n, 3)) for s in FOOT_BODIES.values()}
    moment = {s: np.zeros((n, 3)) for s in FOOT_BODIES.values()}
    names: dict[str, list[str]] = {s: [] for s in FOOT_BODIES.values()}
    for p in plates:
        side = FOOT_BODIES.get(p.body)
        if side is None:
            raise InputError(f"plate {p.name} is applied to {p.body}", file=loads_path,
                             key="applied_to_body", expected=" or ".join(FOOT_BODIES))
        cols = [f"{p.force}{a}" for a in "xyz"] + [f"{p.point}{a}" for a in "xyz"]
        missing = [c for c in cols if c not in table.columns]
        if missing:
            raise InputError(f"plate {p.name}: columns missing: {', '.join(missing)}",
                             file=grf_path, expected="force and point columns per plate")
        f = np.column_stack([table.column(c) for c in cols[:3]])
        at = 1000.0 * np.column_stack([table.column(c) for c in cols[3:]])
        force[side] += f
        moment[side] += f[:, 1:2] * at       # vertical-force-weighted centre of pressure
        names[side].append(p.name)
    return FootLoads(table.time, force, _centres(force, moment, threshold), names)


def _centres(force: dict, moment: dict, threshold: float) -> dict:
    """Each foot's centre of pressure [mm] from its vertical-force-weighted sum of its plates'
    points; NaN while it carries no more than ``threshold`` [N]."""
    cop = {}
    for side, f in force.items():
        loaded = f[:, 1] > threshold
        c = np.full(f.shape, np.nan)
        c[loaded] = moment[side][loaded] / f[loaded, 1:2]
        cop[side] = c
    return cop


def resampled(loads: FootLoads, time) -> FootLoads:
    """``loads`` on the clock ``time`` [s] (linear; NaN outside the record)."""
    time = np.asarray(time, float)

    def on(a):
        return np.column_stack([np.interp(time, loads.time, a[:, k], left=np.nan, right=np.nan)
                                for k in range(a.shape[1])])
    return FootLoads(time, {s: on(f) for s, f in loads.force.items()},
                     {s: on(c) for s, c in loads.cop.items()}, loads.plates)


def plate_foot_loads(plates, rotation, feet: dict, threshold: float = 20.0) -> FootLoads:
    """Per-foot loads from a C3D's plates (:func:`kneeexu.io.c3d.read_c3d_plates`), which no
    file assigns to the feet: each span a plate is loaded (|force| > ``threshold`` [N]) goes to
    the foot whose markers lie nearest its centre of pressure then, horizontally. ``rotation``:
    lab → model axes (forces and points turned with the markers); ``feet``: {"r"/"l": (time
    (K,) [s], positions (K, M, 3) [mm], model axes)}, NaN where a marker is unseen."""
    rotation = np.asarray(rotation, float)
    time = plates[0].time
    n = len(time)
    force = {s: np.zeros((n, 3)) for s in feet}
    moment = {s: np.zeros((n, 3)) for s in feet}
    names: dict[str, list[str]] = {s: [] for s in feet}
    centre = {}
    for s, (t, pos) in feet.items():
        mean = _quiet_nanmean(pos, axis=1)                   # (K, 3); NaN: no marker seen
        centre[s] = np.column_stack([np.interp(time, t, mean[:, k], left=np.nan,
                                               right=np.nan) for k in range(3)])
    for p in plates:
        f = p.force @ rotation.T
        at = p.cop @ rotation.T
        loaded = np.linalg.norm(f, axis=1) > threshold
        edges = np.flatnonzero(np.diff(np.concatenate([[0], loaded.astype(int), [0]])))
        for a, b in zip(edges[::2], edges[1::2]):
            gap = {s: _quiet_nanmean(np.hypot(*(at[a:b] - c[a:b])[:, [0, 2]].T))
                   for s, c in centre.items()}
            gap = {s: g for s, g in gap.items() if np.isfinite(g)}
            if not gap:
                raise InputError(f"plate {p.name} is loaded at {time[a]:.3f}–{time[b - 1]:.3f} s "
                                 "while no foot marker is seen", key="experiment.grf",
                                 expected="foot markers seen while a plate is loaded")
            side = min(gap, key=gap.get)
            force[side][a:b] += f[a:b]
            moment[side][a:b] += f[a:b, 1:2] * at[a:b]
            if p.name not in names[side]:
                names[side].append(p.name)
    return FootLoads(time, force, _centres(force, moment, threshold), names)


def _quiet_nanmean(a, axis=None):
    """np.nanmean, NaN without a warning where nothing is seen (an unseen foot is expected)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(a, axis=axis)
