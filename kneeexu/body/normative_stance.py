"""The normative walk's legs, solved so that its stance feet stay planted under a smooth pelvis.

Perry's joint angles alone, with the pelvis riding on the lowest stance point, give a walk no
body can walk: its centre of mass jumps at every change of support (implied vertical ground
force −1.5 to +32 BW). Here the pelvis follows a smooth path instead (constant forward speed,
height lowest in double support and highest in mid stance, as high as the legs reach: a linear
programme), the stance foot follows the rockers of Perry & Burnfield (2010, ch. 3) — about the
heel, flat, about the toe joint with the toes flat, about the toe tip — and the hip, knee and
ankle angles are solved (Gauss–Newton over all frames at once) so that the rear foot is where
the rocker puts it. The swing foot follows Perry's path, joined to the stance foot at toe-off
and at heel strike by quintics in place, rate and acceleration, and the leg is solved to follow
it too: no joint angle has a kink, no acceleration a jump.

Angles here are clinical: hip flexion, knee flexion, ankle dorsiflexion, toe extension [rad],
positive (hip adduction and rotation as the right leg's coordinates);
:func:`.normative_gait.side_coordinates` maps them onto each side's coordinates.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import linprog

from ..errors import InputError
from .kinematics import point_positions, segment_poses

HEEL_ROCKER_END = 0.10   # foot flat (Perry & Burnfield: end of loading response, ~10 %)
HEEL_RISE = 0.31         # heel rise (terminal stance begins, Perry & Burnfield: 31 %)
TOE_ROCKER = 0.50        # the toes start to lift (opposite heel strike, pre-swing)
FOREFOOT_PITCH = np.radians(25.0)   # rear-foot pitch (heel up) over the toe joint, toes flat
TOE_PITCH = np.radians(40.0)        # the toes' pitch about their tip at toe-off
BLEND = 0.20             # fraction of the cycle over which the swing leaves the stance foot
LANDING = 0.09           # … and over which it meets the next (the foot's retraction)
SWING_WINDOW = (0.72, 1.0 - LANDING)   # mid swing: the foot must clear the floor there
# The leg's unknowns: the rear foot's place, pitch and yaw. Its roll is left to the ankle's
# inclined axis (about a millimetre across the foot here); the subtalar joint stays at 0, as
# in Perry's sagittal description.
CHAIN = ("hip", "hip_adduction", "hip_rotation", "knee", "ankle")


def smoothstep(u):
    """0 → 1 with zero slope at both ends (u clipped to [0, 1])."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _turn(angle, v) -> np.ndarray:
    """The 2-D vector ``v`` turned by ``angle`` (N,) [rad] in the sagittal plane: (N, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.column_stack([c * v[0] - s * v[1], s * v[0] + c * v[1]])


class RightLeg:
    """The right leg's forward kinematics for clinical angles, the pelvis level at ``(0, y)``."""

    def __init__(self, model, to_coordinates):
        self.model = model
        self.to_coordinates = to_coordinates   # clinical angles dict → model coordinates (r)
        self.heel_local = ("skin_heel_r", np.mean(skin_bottom(model, "skin_heel_r"), axis=0))
        mtp = {j.name: j for j in model.joints}["mtp_r"]
        foot = model.segments[mtp.parent]
        self.mtp_local = (mtp.parent, np.asarray(mtp.position, float) - np.asarray(foot.origin))
        self.foot = mtp.parent
        self.tip_local = ("skin_tip_r", np.mean(skin_bottom(model, "skin_tip_r"), axis=0))
        self.floor_points = [(name, pt) for name in model.segments if name.startswith("skin_")
                             and name.endswith("_r") for pt in skin_bottom(model, name)]
        # Standing, the feet's lateral place: kept through the walk (no change of step width).
        h, m, _ = self.points({}, np.zeros(1))
        self.lateral = (float(h[0, 2]), float(m[0, 2]))

    def residual(self, angles: dict, height, heel, mtp) -> np.ndarray:
        """(N, 6): heel point and toe-joint centre (x, y, z) off their targets (``heel``,
        ``mtp``: (N, 2) x and y; z as standing): zero when the rear foot is where it should
        be."""
        h, m, _ = self.points(angles, height)
        # The lateral place weighs less: where the hip cannot put the foot exactly, the foot
        # rather stands a little wide than sinks or slides.
        return np.column_stack([h[:, :2] - heel, 0.3 * (h[:, 2] - self.lateral[0]),
                                m[:, :2] - mtp, 0.3 * (m[:, 2] - self.lateral[1])])

    def points(self, angles: dict, height) -> tuple[np.ndarray, np.ndarray, dict]:
        """(heel bottom midpoint (N, 3), toe-joint centre (N, 3), poses) in the frame moving
        with the pelvis, whose origin sits at ``height`` (N,) above the floor."""
        height = np.asarray(height, float)
        n = len(height)
        root = np.column_stack([np.zeros(n), height, np.zeros(n)])
        poses = segment_poses(self.model, self.to_coordinates(angles, n),
                              np.broadcast_to(np.eye(3), (n, 3, 3)), root)
        return (point_positions(poses, *self.heel_local),
                point_positions(poses, *self.mtp_local), poses)


def skin_bottom(model, name: str) -> list[np.ndarray]:
    """A skin part's bottom points (its segment frame [mm]): the lowest points of its ellipsoid's
    two end spheres, medial and lateral (one if the ellipsoid is a sphere)."""
    semi = model.segments[name].ellipsoid.semi_axes
    half = max(semi[2] - semi[0], 0.0)
    return [np.array([0.0, -semi[0], dz]) for dz in sorted({-half, half})]


def stance_targets(phase, heel_strike, pitch_ic, mtp_offset, tip_offset, toe_off: float):
    """Where the rockers put the heel point and the toe-joint centre, (N, 2) each, in the floor
    frame (x forward, y up), and the toe extension [rad], at stance ``phase`` (0 = heel strike
    … ``toe_off``). ``heel_strike``: the heel point's (x, y) then; ``pitch_ic`` [rad]: the rear
    foot's pitch then (toes up, positive); ``mtp_offset``: toe joint − heel point, and
    ``tip_offset``: toe tip − toe joint, with the foot flat (x, y). Four rockers: about the
    heel, the ankle (foot flat), the toe joint (toes flat, heel rising) and the toe tip; each
    ends at rest, so the pivot changes without a jump in the foot's velocity."""
    p = np.asarray(phase, float)
    h0 = np.asarray(heel_strike, float)
    d = np.asarray(mtp_offset, float)
    tip = np.asarray(tip_offset, float)
    heel_rock = pitch_ic * (1.0 - smoothstep(p / HEEL_ROCKER_END))
    fore = -FOREFOOT_PITCH * smoothstep((p - HEEL_RISE) / (TOE_ROCKER - HEEL_RISE))
    # The toe rocker speeds up into toe-off: the foot leaves the floor already turning.
    u = np.clip((p - TOE_ROCKER) / (toe_off - TOE_ROCKER), 0.0, 1.0)
    toes = -TOE_PITCH * (2.0 * u**2 - u**3)
    mtp_flat = h0 + d
    mtp = np.where((p < HEEL_ROCKER_END)[:, None], h0 + _turn(heel_rock, d),
                   mtp_flat - _turn(toes, tip) + tip)
    pitch = np.where(p < HEEL_ROCKER_END, heel_rock, fore + toes)
    heel = mtp - _turn(pitch, d)
    return heel, mtp, -fore


def solve_stance(leg: RightLeg, start: dict, height, heel, mtp, *, free=CHAIN, tol=1e-3,
                 max_iter=60, max_miss=1.0):
    """Angles [rad] (clinical) putting the rear foot where ``heel`` and ``mtp`` say (the heel
    point's and the toe-joint centre's x and y in the pelvis's moving frame, (N, 2) each;
    :meth:`RightLeg.residual`), from ``start`` (clinical angles, (N,) each); ``free``: the
    unknowns, :data:`CHAIN` or it with ``height`` (the pelvis height [mm], (N,), otherwise
    fixed at ``height``) in place of one. Gauss–Newton with a forward-difference Jacobian, all
    frames at once. Returns (angles, height); raises when the foot stays more than
    ``max_miss`` [mm] off (out of reach)."""
    n = len(np.atleast_1d(height))
    q = {k: np.array(v, float, copy=True) for k, v in start.items()}
    q |= {k: np.zeros(n) for k in CHAIN if k not in q}
    q["height"] = np.array(height, float, copy=True)

    def residual(q):
        return leg.residual(q, q["height"], heel, mtp)

    scale = {"height": 1e3}   # mm per unknown step, so the damping treats all alike
    r = residual(q)
    for _ in range(max_iter):
        if np.max(np.abs(r)) < tol:
            break
        jac = np.empty(r.shape + (len(free),))
        for k, name in enumerate(free):
            dq = dict(q)
            dq[name] = q[name] + 1e-6 * scale.get(name, 1.0)
            jac[:, :, k] = (residual(dq) - r) / 1e-6
        jt = np.transpose(jac, (0, 2, 1))
        # Damped and clipped: a frame near the edge of reach must not throw the others off.
        delta = np.linalg.solve(jt @ jac + 10.0 * np.eye(len(free)),
                                -(jt @ r[:, :, None]))[:, :, 0]
        delta = np.clip(delta, -0.1, 0.1)
        for k, name in enumerate(free):
            q[name] = q[name] + delta[:, k] * scale.get(name, 1.0)
        r = residual(q)
        if np.max(np.abs(delta)) < 1e-8:   # converged (the skew ankle axis leaves a
            break                          # least-squares rest of a few hundredths of a mm)
    worst = float(np.max(np.abs(r)))
    if worst > max_miss:
        raise InputError("the normative walk's foot is out of the leg's reach",
                         key="experiment.walk",
                         expected="feet the body's legs reach (its proportions, walk.sink)",
                         got=f"{worst:.1f} mm off")
    height = q.pop("height")
    return q, height


def highest_pelvis(leg: RightLeg, start: dict, guess, heel, mtp, knee: float, max_miss=1.0):
    """The pelvis height [mm] at which the leg reaches its foot's targets with the knee flexed
    ``knee`` [rad] (nearly straight): the highest the pelvis can ride."""
    q = dict(start) | {"knee": np.full(len(guess), knee)}
    free = tuple("height" if k == "knee" else k for k in CHAIN)
    _, height = solve_stance(leg, q, guess, heel, mtp, free=free, max_miss=max_miss)
    return height


def smooth_below(phase, ceiling, margin: float, harmonics: int = 1) -> np.ndarray:
    """The highest smooth height of period half a cycle (its mean maximised; the step
    frequency's first ``harmonics`` harmonics) that stays ``margin`` below ``ceiling`` (N,) at
    every ``phase``: a linear programme, so it touches the ceiling where the reach binds."""
    w = 4.0 * np.pi * np.asarray(phase, float)
    basis = np.column_stack([np.ones_like(w)] + [f(k * w) for k in range(1, harmonics + 1)
                                                 for f in (np.cos, np.sin)])
    ok = np.isfinite(ceiling)
    cost = np.zeros(basis.shape[1])
    cost[0] = -1.0
    res = linprog(cost, A_ub=basis[ok], b_ub=np.asarray(ceiling)[ok] - margin,
                  bounds=[(None, None)] * basis.shape[1], method="highs")
    if not res.success:
        raise InputError("no smooth pelvis height fits under the legs' reach",
                         key="experiment.walk", got=res.message)
    return basis @ res.x


def swing_targets(phase, path, stance_phase, planted, toe_off: float) -> np.ndarray:
    """The swing foot's targets (N, 4: heel x, y, toe joint x, y, moving frame) at swing
    ``phase``: ``path`` (Perry's foot path there), joined to ``planted`` (the stance targets on
    ``stance_phase``) at toe-off and, a cycle on, at heel strike: the difference of place,
    rate and acceleration at each seam fades out by a quintic over :data:`BLEND` after
    toe-off and :data:`LANDING` before heel strike, so the leg's accelerations have no jump."""
    p = np.asarray(phase, float)
    ref = CubicSpline(p, path)
    st = CubicSpline(stance_phase, planted)
    out = np.array(path, float, copy=True)
    lift, land = toe_off + BLEND, 1.0 - LANDING
    a = p < lift
    seam = [st(toe_off, k) - ref(toe_off, k) for k in range(3)]
    out[a] += quintic(p[a, None], toe_off, seam, lift, (0.0, 0.0, 0.0))
    b = p > land
    seam = [st(0.0, k) - ref(1.0, k) for k in range(3)]
    out[b] += quintic(p[b, None], land, (0.0, 0.0, 0.0), 1.0, seam)
    return out


def swing_lift(phase, toe_off: float) -> np.ndarray:
    """A bump over the swing, 0 with zero slope at toe-off and heel strike, 1 in the middle."""
    return np.sin(np.pi * (np.asarray(phase, float) - toe_off) / (1.0 - toe_off)) ** 2


def swing_toe(phase, stance_phase, toe, toe_off: float) -> np.ndarray:
    """Toe extension [rad] in swing: from the stance's at toe-off back to 0 over :data:`BLEND`."""
    s = CubicSpline(stance_phase, toe)
    p = np.asarray(phase, float)
    end = toe_off + BLEND
    return np.where(p < end, quintic(np.minimum(p, end), toe_off,
                                     [s(toe_off, k) for k in range(3)], end, (0, 0, 0)), 0.0)


def clearance(leg: RightLeg, angles: dict, height, phase):
    """(least height [mm] of the swing foot's floor points over the floor, the phase where)
    in mid swing (:data:`SWING_WINDOW`: the foot has left the floor, and not begun to meet it)."""
    _, _, poses = leg.points(angles, height)
    low = np.min([point_positions(poses, s, pt)[:, 1] for s, pt in leg.floor_points], axis=0)
    p = np.asarray(phase, float)
    mid = (p > SWING_WINDOW[0]) & (p < SWING_WINDOW[1])
    i = np.argmin(np.where(mid, low, np.inf))
    return float(low[i]), float(p[i])


def quintic(p, p0, start, p1, end):
    """The quintic from (value, slope, curvature) ``start`` at p0 to ``end`` at p1, at ``p``
    (in [p0, p1])."""
    h = p1 - p0
    u = (np.asarray(p, float) - p0) / h
    (q0, v0, a0), (q1, v1, a1) = start, end
    u3, u4, u5 = u**3, u**4, u**5
    return ((1 - 10 * u3 + 15 * u4 - 6 * u5) * q0 + (u - 6 * u3 + 8 * u4 - 3 * u5) * h * v0
            + (0.5 * u**2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5) * h * h * a0
            + (0.5 * u3 - u4 + 0.5 * u5) * h * h * a1 + (-4 * u3 + 7 * u4 - 3 * u5) * h * v1
            + (10 * u3 - 15 * u4 + 6 * u5) * q1)
