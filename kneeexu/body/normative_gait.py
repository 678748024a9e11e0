"""A normative walk made by the project: joint angles over the gait cycle, and the pelvis path
that keeps the stance foot on the floor without sliding. The embedded default's "measured" gait
(filmed by the virtual lab), so that the main commands need no data.

Sagittal angles through the values Perry & Burnfield (2010, Gait Analysis, 2nd ed., ch. 4–6)
give at the gait events, joined by periodic cubic splines (percent of the cycle from right heel
strike, degrees; hip flexion +, knee flexion +, ankle dorsiflexion +):

- hip: 20 at initial contact, 0 in mid stance (30 %), −20 at the end of terminal stance (50 %),
  −10 in pre-swing (62 %), 15 in initial swing (75 %), 25 in mid swing (87 %);
- knee: 5 at initial contact, 18 in loading response (12 %), 5 in mid and terminal stance
  (40 %), 40 at the end of pre-swing (62 %), 60 in initial swing (73 %), 25 in mid swing
  (87 %), 2 in terminal swing (97 %);
- ankle: 0 at initial contact, −8 in loading response (7 %), 5 in mid stance (30 %), 10 in
  terminal stance (48 %), −15 at toe-off (62 %), −5 in initial swing (72 %), 3 in mid swing
  (82 %). With neutral reached only at 87 % (closer to Perry's curve) this model's swing toe
  dips 8 mm below the floor near 82 % of the cycle (its pelvis never drops on the swing side and
  its toes never extend); reaching slight dorsiflexion by 82 % gives it at least 4 mm clearance.
The left side is the right half a cycle later; the arms swing ±10° against the legs with the
elbows at 20°. Pelvis orientation is held level (no tilt, obliquity or rotation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .kinematics import point_positions, segment_poses
from .model import BodyModel

KEYPOINTS = {
    "hip": ((0, 20), (30, 0), (50, -20), (62, -10), (75, 15), (87, 25), (100, 20)),
    "knee": ((0, 5), (12, 18), (40, 5), (62, 40), (73, 60), (87, 25), (97, 2), (100, 5)),
    "ankle": ((0, 0), (7, -8), (30, 5), (48, 10), (62, -15), (72, -5), (82, 3), (100, 0)),
}


def curve(name: str, phase) -> np.ndarray:
    """The normative angle ``name`` [deg] at ``phase`` (fraction of the cycle, any real)."""
    pct, deg = np.array(KEYPOINTS[name], float).T
    return CubicSpline(pct, deg, bc_type="periodic")(np.mod(np.asarray(phase) * 100.0, 100.0))


@dataclass(frozen=True)
class Walk:
    """time (N,) [s]; angles: coordinate → (N,) [rad]; pelvis rotation (N, 3, 3) and position
    (N, 3) [mm]; stride [mm] and walking speed [mm/s]."""

    time: np.ndarray
    angles: dict
    pelvis_rotation: np.ndarray
    pelvis_position: np.ndarray
    stride: float
    speed: float


def joint_angles(model: BodyModel, phase) -> dict:
    """Coordinates of ``model`` (see :func:`.kinematics.coordinates`) for the normative walk."""
    phase = np.asarray(phase, float)
    joints = {j.name: j for j in model.joints}
    out = {}
    for side, shift in (("r", 0.0), ("l", 0.5)):
        p = phase - shift
        hip, knee, ankle = (np.radians(curve(k, p)) for k in ("hip", "knee", "ankle"))
        # Foot flat from loading response to heel rise: the ankle takes the angle that keeps
        # the foot level (dorsiflexion = knee flexion − hip flexion, 7–11° here, Perry's 5–10°).
        w = _foot_flat_window(p)
        ankle = (1.0 - w) * ankle + w * (knee - hip)
        out[f"hip_{side}_flexion"] = hip
        knee_joint = joints[f"knee_{side}"]
        # A positive turn about +z swings the distal end forward: knee flexion is negative.
        out[f"knee_{side}_flexion" if knee_joint.kind == "spherical" else f"knee_{side}"] = -knee
        # Dorsiflexion turns the toes up: positive about the lateral-pointing talocrural axis
        # for the right foot (+z), negative for the left (its axis points to −z).
        ankle_axis = joints[f"ankle_{side}"].axis_matrix[:, 0]
        out[f"ankle_{side}"] = ankle * np.sign(ankle_axis[2])
        # Each arm swings against its own leg: most extended at the same side's heel strike.
        out[f"shoulder_{side}_flexion"] = -np.radians(10.0) * np.cos(2 * np.pi * p)
        out[f"elbow_{side}_flexion"] = np.full_like(p, np.radians(20.0))
    return out


STANCE = 0.62   # fraction of the cycle a foot is on the floor (toe-off at 62 %)
FOOT_FLAT = (0.14, 0.38, 0.10)   # foot flat from/to (fractions of the cycle), blend width


def _foot_flat_window(phase) -> np.ndarray:
    """1 while the foot is flat, 0 outside, cosine blends of FOOT_FLAT's width at each end."""
    a, b, width = FOOT_FLAT
    p = np.mod(phase, 1.0)
    up = np.clip((p - (a - width)) / width, 0.0, 1.0)
    down = np.clip((b + width - p) / width, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * np.minimum(up, down))


def _floor_points(model: BodyModel):
    """Skin-part bottom points (segment, local point) that touch the floor."""
    pts = []
    for name, seg in model.segments.items():
        if name.startswith("skin_"):
            half = max(seg.ellipsoid.semi_axes[2] - seg.ellipsoid.semi_axes[0], 0.0)
            r = seg.ellipsoid.semi_axes[0]
            pts += [(name, (0.0, -r, dz)) for dz in sorted({-half, half})]
    return pts


def normative_walk(model: BodyModel, *, cycle_time: float = 1.1, cycles: float = 2.0,
                   rate: float = 1000.0, sink: float = 3.0) -> Walk:
    """``cycles`` gait cycles sampled at ``rate`` [Hz], starting at right heel strike.

    The pelvis height puts the lowest skin point of the foot (or feet) in stance on the floor in
    every frame; its forward progression cancels the horizontal motion of that point, so the
    supporting foot neither slides nor sinks (a rolling support)."""
    n = int(round(cycles * cycle_time * rate)) + 1
    time = np.arange(n) / rate
    angles = joint_angles(model, time / cycle_time)
    eye = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    poses = segment_poses(model, angles, eye, np.zeros((n, 3)))
    floor = _floor_points(model)
    pts = np.stack([point_positions(poses, s, p) for s, p in floor], axis=1)
    phase = time / cycle_time
    right = np.array([s.endswith("_r") for s, _ in floor])
    stance = np.where(right[None, :], (np.mod(phase, 1.0) < STANCE)[:, None],
                      (np.mod(phase - 0.5, 1.0) < STANCE)[:, None])
    low = np.argmin(np.where(stance, pts[:, :, 1], np.inf), axis=1)   # support point per frame
    support = pts[np.arange(n), low]
    # The support point's forward motion relative to the pelvis, frame to frame.
    nxt = pts[np.minimum(np.arange(n) + 1, n - 1), low]
    dx = np.concatenate([[0.0], -(nxt - support)[:-1, 0]])
    x = np.cumsum(dx)
    pelvis = np.column_stack([x, -support[:, 1] - sink, np.zeros(n)])
    per_cycle = int(round(cycle_time * rate))
    stride = float(x[min(per_cycle, n - 1)] - x[0]) if n > per_cycle else float("nan")
    return Walk(time, angles, eye, pelvis, stride, stride / cycle_time)
