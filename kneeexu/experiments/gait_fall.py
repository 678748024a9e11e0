"""A forward dynamics that has stopped walking: the pelvis turned or sunk past
``experiment.fd.fall`` from the path the IK recorded. The solver can carry a fallen body on for
as long as the contacts hold, and a run that "completes" on a somersault reports ground forces
and knee loads that are not a walk's; so the watch stops the run where the body fell, and
:func:`fall_onset` says where it began to go and what had left the IK most by then.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from ..virtual_lab.gaps import true_runs
from .gait_outputs import ik_floor_forces

_ANGLES = {"flexion", "adduction", "internal_rotation"}


class FallWatch:
    """Called in the pre-step at solver time ``t``, after :func:`~kneeexu.mbs.stabiliser.
    follow_stabiliser` has set the record for it (its reference is read, not evaluated again):
    the reason (text) once the pelvis is past a limit of ``fall`` (the scenario's
    ``experiment.fd.fall``), else None; ``fell`` keeps the first (t, reason) until
    :meth:`reset`."""

    def __init__(self, pelvis, stabiliser, fall):
        self.pelvis, self.stab, self.fall = pelvis, stabiliser, fall
        self.fell: tuple[float, str] | None = None

    @property
    def on(self) -> bool:
        return self.fall.pelvis_angle > 0.0 or self.fall.pelvis_drop > 0.0

    def reset(self) -> None:
        self.fell = None

    def __call__(self, mbs, t: float) -> str | None:
        s = self.stab
        t = float(np.clip(t, s.position.x[0], s.position.x[-1]))
        body = self.pelvis.body
        r = np.asarray(mbs.GetObjectOutputBody(body, exu.OutputVariableType.RotationMatrix,
                                               [0.0, 0.0, 0.0])).reshape(3, 3)
        y = float(mbs.GetObjectOutputBody(body, exu.OutputVariableType.Position,
                                          [0.0, 0.0, 0.0])[s.free_axis])
        p_ref, r_ref = s.reference
        angle = turned(r_ref, r)
        drop = float(p_ref[s.free_axis]) - y
        f = self.fall
        why = None
        if f.pelvis_angle > 0.0 and angle > f.pelvis_angle:
            why = (f"the pelvis turned {np.degrees(angle):.1f}° from its IK orientation "
                   f"(limit {np.degrees(f.pelvis_angle):g}°)")
        elif f.pelvis_drop > 0.0 and drop > f.pelvis_drop:
            why = (f"the pelvis sank {drop:.0f} mm below its IK height "
                   f"(limit {f.pelvis_drop:g} mm)")
        if why is not None and self.fell is None:
            self.fell = (t, why)
        return why


def turned(r_ref, r) -> np.ndarray:
    """The angle [rad] of the rotation from ``r_ref`` to ``r`` ((3, 3) or (K, 3, 3) each)."""
    r_ref, r = np.asarray(r_ref, float), np.asarray(r, float)
    c = (np.einsum("...ji,...ji->...", r_ref, r) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def fall_onset(time, pelvis_rotation, ik, coordinates: dict, knee: dict, feet: dict,
               fall_time: float, limit: float | None = None, share: float = 1.0 / 6.0,
               touch: float = 20.0) -> str:
    """Where a fallen run began to go and what left the IK on the way down.

    The onset is the last recorded time before ``fall_time`` at which the pelvis was within
    ``share`` of the angle ``limit`` [rad] (5° for 30°) of its IK orientation. Between it and
    the fall: the three joint coordinates and each knee's three channels furthest from the
    IK's, with when, and every span a foot stood on the floor (over ``touch`` N) where the IK
    had it in the air. ``time`` (K,) [s], ``pelvis_rotation`` (K, 3, 3), ``coordinates``
    [rad], ``knee`` (body → channel → (K,), rad and mm) and ``feet`` (side → (K, 3) [N]): the
    forward dynamics' record; ``ik``: the IK result it tracked."""
    time = np.asarray(time, float)
    inside = (time >= ik.time[0]) & (time <= min(ik.time[-1], fall_time))
    if not inside.any():
        return "no recorded frame before the fall"
    slerp = Slerp(ik.time, Rotation.from_matrix(ik.pelvis_rotation))
    err = np.full(len(time), np.nan)
    err[inside] = turned(slerp(time[inside]).as_matrix(),
                         np.asarray(pelvis_rotation, float)[inside])
    limit = limit if limit else float(np.nanmax(err))
    calm = np.flatnonzero(inside & (err <= share * limit))
    k0 = int(calm[-1]) if len(calm) else int(np.flatnonzero(inside)[0])
    window = np.flatnonzero(inside)
    window = window[window >= k0]
    tw = time[window]

    def furthest(rows):
        rows.sort(key=lambda r: -r[0])
        return ", ".join(f"{text} at {t:.2f} s" for _, text, t in rows[:3])

    rows = []
    for name, q in coordinates.items():
        if name in ik.coordinates:
            d = np.degrees(q[window] - np.interp(tw, ik.time, ik.coordinates[name]))
            j = int(np.argmax(np.abs(d)))
            rows.append((abs(d[j]), f"{name} {d[j]:+.1f}°", tw[j]))
    text = (f"the pelvis left its IK orientation by more than {np.degrees(share * limit):.1f}° "
            f"from t = {time[k0]:.3f} s; from there to the fall, furthest from the IK: "
            + furthest(rows))
    for body, fd in knee.items():
        ref = ik.knee.get(body) or {}
        rows = []
        for ch, v in fd.items():
            if ch in ref and ch != "flexion" and len(ref[ch]) == len(ik.time):
                d = v[window] - np.interp(tw, ik.time, ref[ch])
                angle = ch in _ANGLES
                d = np.degrees(d) if angle else d
                j = int(np.argmax(np.abs(d)))
                unit = "°" if angle else " mm"
                rows.append((abs(d[j]), f"{ch.replace('_', ' ')} {d[j]:+.1f}{unit}", tw[j]))
        if rows:
            text += f"; {body} against the femur: " + furthest(rows)
    on_ik = ik_floor_forces(ik)
    for side, force in sorted(feet.items()):
        if side not in on_ik:
            continue
        t_ik, f_ik = on_ik[side]
        down = (np.asarray(force, float)[window, 1] > touch) & (np.interp(tw, t_ik, f_ik)
                                                                 <= touch)
        for a, b in _spans(tw, down):
            text += (f"; foot {side} on the floor at {a:.2f}–{b:.2f} s, where the IK had it "
                     f"in the air")
    return text


def _spans(t, mask) -> list[tuple[float, float]]:
    """(first, last) time of each run of True in ``mask``."""
    return [(float(t[a]), float(t[b])) for a, b in true_runs(np.asarray(mask, bool))]
