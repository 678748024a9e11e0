"""A normative walk made by the project: joint angles over the gait cycle and a pelvis path
that a body can walk — stance feet planted, the centre of mass moving smoothly (its implied
vertical ground force stays within 0.6–1.7 body weights). The embedded default's "measured"
gait (filmed by the virtual lab), so that the main commands need no data.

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
These angles are the starting point, not the walk: with the pelvis riding on their lowest stance
point they imply a centre of mass that jumps at each change of support (vertical ground force
−1.5 to +10 BW). The walk keeps their speed and swing paths and solves the legs under a smooth
pelvis instead (:mod:`.normative_stance`). The left side is the right half a cycle later; the
arms swing ±10° against the legs with the elbows at 20°. Pelvis orientation is held level (no
tilt, obliquity or rotation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from . import normative_stance as stance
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


def perry_angles(phase) -> dict:
    """Perry's clinical angles of one leg [rad] at ``phase`` (from its heel strike): hip, knee,
    ankle (with the foot held flat from loading response to heel rise) and toe (0)."""
    p = np.asarray(phase, float)
    hip, knee, ankle = (np.radians(curve(k, p)) for k in ("hip", "knee", "ankle"))
    # Foot flat from loading response to heel rise: the ankle takes the angle that keeps
    # the foot level (dorsiflexion = knee flexion − hip flexion, 7–11° here, Perry's 5–10°).
    w = _foot_flat_window(p)
    return {"hip": hip, "knee": knee, "ankle": (1.0 - w) * ankle + w * (knee - hip),
            "toe": np.zeros_like(p)}


def side_coordinates(model: BodyModel, side: str, clinical: dict, n: int | None = None) -> dict:
    """One leg's clinical angles (hip flexion, knee flexion, ankle dorsiflexion, toe extension
    [rad]; optionally hip adduction and rotation, as the right leg's coordinates) as
    ``model``'s coordinates of that side; missing angles are 0 (``n`` frames)."""
    joints = {j.name: j for j in model.joints}
    if n is not None:
        clinical = {k: np.zeros(n) for k in ("hip", "knee", "ankle", "toe")} | clinical
    knee_joint = joints[f"knee_{side}"]
    out = {f"hip_{side}_flexion": clinical["hip"]}
    # A positive turn about +z swings the distal end forward: knee flexion is negative.
    out[f"knee_{side}_flexion" if knee_joint.kind == "spherical" else f"knee_{side}"] = \
        -clinical["knee"]
    # Dorsiflexion turns the toes up: positive about the lateral-pointing talocrural axis
    # for the right foot (+z), negative for the left (its axis points to −z); likewise the toes.
    for name, key in ((f"ankle_{side}", "ankle"), (f"mtp_{side}", "toe")):
        out[name] = clinical[key] * np.sign(joints[name].axis_matrix[2, 0])
    # The rest as the right leg's coordinates; the left's axes are the right's mirrored
    # (a pseudo-vector maps to −S·w with S the reflection in the sagittal plane).
    mirror = np.array([-1.0, -1.0, 1.0])
    for k, what in ((1, "adduction"), (2, "rotation")):
        if f"hip_{what}" in clinical:
            axis = joints[f"hip_{side}"].axis_matrix[:, k]
            right = joints["hip_r"].axis_matrix[:, k]
            sign = 1.0 if side == "r" else float(np.sign(axis @ (mirror * right)))
            out[f"hip_{side}_{what}"] = clinical[f"hip_{what}"] * sign
    return out


def joint_angles(model: BodyModel, phase, legs=None) -> dict:
    """Coordinates of ``model`` (see :func:`.kinematics.coordinates`) for the normative walk;
    ``legs(p)``: one leg's clinical angles at its own phase (default Perry's)."""
    phase = np.asarray(phase, float)
    legs = legs or perry_angles
    out = {}
    for side, shift in (("r", 0.0), ("l", 0.5)):
        p = phase - shift
        out |= side_coordinates(model, side, legs(p))
        # Each arm swings against its own leg: most extended at the same side's heel strike.
        out[f"shoulder_{side}_flexion"] = -np.radians(10.0) * np.cos(2 * np.pi * p)
        out[f"elbow_{side}_flexion"] = np.full_like(p, np.radians(20.0))
    return out


PELVIS_HARMONICS = 1   # the pelvis height: the step frequency's first harmonic (inverted pendulum)
REACH_MARGIN = 2.0   # the pelvis's least distance below the stance legs' reach [mm]
SWING_CLEARANCE = 15.0   # least floor clearance of the swing foot [mm] (minimum toe clearance ~1-2 cm)
MIN_STANCE_KNEE = np.radians(2.0)   # the stance knee's least flexion (the pelvis's ceiling)
# The swing targets' least-squares rest [mm] allowed: Perry's swing foot turns about the
# inclined ankle axis while its targets keep it upright, which no leg meets exactly.
SWING_MISS = 5.0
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
    return [(name, tuple(pt)) for name in model.segments if name.startswith("skin_")
            for pt in stance.skin_bottom(model, name)]


def _rolling_walk(model: BodyModel, phase, sink: float):
    """Perry's angles with the pelvis riding on the lowest stance point (no slide, no sink
    beyond ``sink``): pelvis x and height (N,) [mm]. The legs' reach and the walking speed of
    Perry's angles; not a walk a body can walk (its support changes are jumps)."""
    n = len(phase)
    angles = joint_angles(model, phase)
    eye = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    poses = segment_poses(model, angles, eye, np.zeros((n, 3)))
    floor = _floor_points(model)
    pts = np.stack([point_positions(poses, s, p) for s, p in floor], axis=1)
    right = np.array([s.endswith("_r") for s, _ in floor])
    stance = np.where(right[None, :], (np.mod(phase, 1.0) < STANCE)[:, None],
                      (np.mod(phase - 0.5, 1.0) < STANCE)[:, None])
    low = np.argmin(np.where(stance, pts[:, :, 1], np.inf), axis=1)   # support point per frame
    support = pts[np.arange(n), low]
    # The support point's forward motion relative to the pelvis, frame to frame.
    nxt = pts[np.minimum(np.arange(n) + 1, n - 1), low]
    dx = np.concatenate([[0.0], -(nxt - support)[:-1, 0]])
    return np.cumsum(dx), -support[:, 1] - sink


def _leg_cycle(model: BodyModel, sink: float, samples: int = 400):
    """One leg's clinical angles over a cycle (a function of its phase), the pelvis height
    (a function of the phase) and the stride [mm]; see :mod:`.normative_stance`."""
    grid = np.arange(samples) / samples
    x, _ = _rolling_walk(model, np.append(grid, 1.0), sink)
    stride = float(x[-1] - x[0])
    leg = stance.RightLeg(model, lambda a, n: side_coordinates(model, "r", a, n))
    perry = perry_angles(grid)
    # Perry's pose at heel strike: where the heel lands, the rear foot's pitch then, and the
    # pelvis height at which it touches the floor.
    heel0, _, poses = leg.points({k: v[:1] for k, v in perry.items()}, [0.0])
    rot = poses[leg.foot][0][0]
    pitch = float(np.arctan2(rot[1, 0], rot[0, 0]))
    perry_height = -float(heel0[0, 1]) - sink
    heel_f, mtp_f, flat = leg.points({}, [0.0])
    tip_f = point_positions(flat, *leg.tip_local)
    st, sw = grid <= STANCE, grid > STANCE
    p, ps = grid[st], grid[sw]
    travel = np.column_stack([stride * p, np.zeros_like(p)])   # the pelvis moves on
    start = {k: v[st] for k, v in perry.items()}
    guess = np.full(len(p), perry_height)

    def both_legs(reach):
        # The left leg's reach is the right's half a cycle on.
        return np.minimum(reach, np.roll(reach, samples // 2))

    def planted(ahead):
        """Stance targets and the right leg's reach with the heel landing ``ahead`` mm on."""
        heel, mtp, toe = stance.stance_targets(
            p, (heel0[0, 0] + ahead, -sink), pitch, (mtp_f - heel_f)[0, :2],
            (tip_f - mtp_f)[0, :2], STANCE)
        heel, mtp = heel - travel, mtp - travel
        reach = np.full(samples, np.inf)
        reach[st] = stance.highest_pelvis(leg, start | {"toe": toe}, guess, heel, mtp,
                                          MIN_STANCE_KNEE)
        return heel, mtp, toe, reach

    # Land the heel where the leading and the trailing leg reach alike in double support
    # (one secant step from Perry's heel strike: the reach is smooth in the placement).
    def imbalance(reach):
        return reach[0] - np.min(reach[(grid >= 0.5) & st])

    r0, r1 = planted(0.0)[3], planted(20.0)[3]
    heel, mtp, toe, reach = planted(-20.0 * imbalance(r0) / (imbalance(r1) - imbalance(r0)))
    # Swing: Perry's foot path relative to the pelvis, at the height where it meets the floor
    # as Perry's heel strike does, joined to the stance foot at toe-off and heel strike.
    rel_heel, rel_mtp, _ = leg.points({k: v[sw] for k, v in perry.items()}, np.zeros(sw.sum()))
    rel = np.concatenate([rel_heel[:, :2], rel_mtp[:, :2]], axis=1)
    rel[:, [1, 3]] += perry_height
    swing_path = stance.swing_targets(ps, rel, p, np.concatenate([heel, mtp], axis=1), STANCE)
    q_sw = {k: v[sw] for k, v in perry.items()} | {"toe": stance.swing_toe(ps, p, toe, STANCE)}
    # Reaching for the next heel strike, the swing leg bounds the pelvis too.
    land = ps > 1.0 - 1.5 * stance.LANDING
    reach_sw = np.full(samples, np.inf)
    reach_sw[np.flatnonzero(sw)[land]] = stance.highest_pelvis(
        leg, {k: v[land] for k, v in q_sw.items()}, np.full(land.sum(), perry_height),
        swing_path[land, :2], swing_path[land, 2:], MIN_STANCE_KNEE, max_miss=SWING_MISS)
    height = stance.smooth_below(grid, np.minimum(both_legs(reach), both_legs(reach_sw)),
                                 REACH_MARGIN, harmonics=PELVIS_HARMONICS)
    solved, _ = stance.solve_stance(leg, start | {"toe": toe}, height[st], heel, mtp)

    def swing(lift):
        target = swing_path + np.outer(stance.swing_lift(ps, STANCE) * lift, [0, 1, 0, 1])
        q, _ = stance.solve_stance(leg, q_sw, height[sw], target[:, :2], target[:, 2:],
                                   max_miss=SWING_MISS)
        return q, stance.clearance(leg, q, height[sw], ps)

    lift = 0.0
    for _ in range(3):   # raise the bump until the lowest point in mid swing clears
        q, (low, at) = swing(lift)
        if low >= SWING_CLEARANCE - 0.1:
            break
        lift += (SWING_CLEARANCE - low) / stance.swing_lift(np.array([at]), STANCE)[0]
    curves = {k: np.empty(samples) for k in solved}
    for k in curves:
        curves[k][st], curves[k][sw] = solved[k], q[k]
    ends = np.append(grid, 1.0)
    splines = {k: CubicSpline(ends, np.append(v, v[0]), bc_type="periodic")
               for k, v in curves.items()}
    pelvis = CubicSpline(ends, np.append(height, height[0]), bc_type="periodic")
    return ((lambda q: {k: f(np.mod(q, 1.0)) for k, f in splines.items()}),
            (lambda q: pelvis(np.mod(q, 1.0))), stride)


def normative_walk(model: BodyModel, *, cycle_time: float = 1.1, cycles: float = 2.0,
                   rate: float = 1000.0, sink: float = 3.0) -> Walk:
    """``cycles`` gait cycles sampled at ``rate`` [Hz], starting at right heel strike.

    The pelvis moves forward at a constant speed and rises and falls smoothly twice a cycle,
    as high as the legs reach; each stance foot rolls over its heel, lies flat, rolls over its
    toe joint and its toe tip, planted ``sink`` mm deep; each swing foot follows Perry's path
    at least :data:`SWING_CLEARANCE` above the floor; the legs are solved to follow the feet
    (:mod:`.normative_stance`). Stride and speed are those of Perry's angles rolling on the
    stance foot."""
    n = int(round(cycles * cycle_time * rate)) + 1
    time = np.arange(n) / rate
    phase = time / cycle_time
    legs, height, stride = _leg_cycle(model, sink)
    angles = joint_angles(model, phase, legs)
    eye = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    pelvis = np.column_stack([stride * phase, height(phase), np.zeros(n)])
    return Walk(time, angles, eye, pelvis, stride, stride / cycle_time)
