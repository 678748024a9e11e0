"""Inverse dynamics of a body from its recorded motion and the measured ground reaction force:
the generalised force each joint coordinate needs (Newton–Euler over the joint's distal
subtree). Pure numpy.

The moment the parent exerts on the subtree below joint j, about the joint centre p, is what
the subtree's bodies' accelerations need about p less the moments of gravity and of the
external loads::

    M = Σ_b [(c_b − p) × m_b (a_b − g) + I_b α_b + ω_b × I_b ω_b] − Σ_ext [(r − p) × F + T]

which holds for a moving p, since each body's own Newton–Euler equations are summed and the
internal forces cancel. A revolute's generalised force is that moment about its axis (its axis
as it lies now: a Cardan chain's later axes turn with the earlier angles). Muscles, ligaments
and joint springs are internal to the body: their net moment is in M, which is why the muscle
share (:mod:`.muscle_share`) takes this M apart again.

Accelerations are the recorded velocities differentiated after a zero-lag Butterworth low-pass;
the ground force goes through the same filter, because filtering only one of the two makes
spurious joint moments at impacts (Kristianslund et al. 2012, J Biomech 45:666–671). The filter
takes the force and its moment about the lab origin, r × F, not the point: a centre of
pressure is undefined while the foot is unloaded, and a filtered force spreading into those
frames would otherwise act at a made-up point.
Units: mm, t, s, N; moments N·mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, filtfilt
from scipy.spatial.transform import Rotation

from ..errors import InputError
from .model import BodyModel, revolute_names


@dataclass(frozen=True)
class BodyMotion:
    """One rigid body's recorded motion: mass [t], CoM [mm] (body frame), inertia about the
    CoM [t·mm²] (body frame); rotation (K, 3, 3) body → global, reference-point position
    (K, 3) [mm], its velocity (K, 3) [mm/s] and the angular velocity (K, 3) [rad/s, global]."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray
    rotation: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


@dataclass(frozen=True)
class PointLoad:
    """An external force (K, 3) [N] on ``segment`` at ``point`` (K, 3) [mm, global], with a
    free moment ``torque`` (K, 3) [N·mm] if given; a row whose force or point is NaN counts as
    no load."""

    segment: str
    force: np.ndarray
    point: np.ndarray
    torque: np.ndarray | None = None


def lowpass(x, rate: float, cutoff: float, order: int = 4) -> np.ndarray:
    """Zero-lag Butterworth low-pass of ``x`` along its first axis (``rate``, ``cutoff`` [Hz])."""
    x = np.asarray(x, float)
    if not 0.0 < cutoff < 0.5 * rate:
        raise InputError("a low-pass cut-off must lie between 0 and half the record rate",
                         key="lowpass", expected=f"0 < cutoff < {0.5 * rate:g} Hz", got=cutoff)
    b, a = butter(order, cutoff / (0.5 * rate))
    pad = min(3 * max(len(a), len(b)), len(x) - 1)
    return filtfilt(b, a, x, axis=0, padlen=pad)


def _wrenches(motion: BodyMotion, dt: float, rate: float, cutoff: float, gravity):
    """CoM (K, 3); m (a − g) (K, 3) [N]; I α + ω × I ω (K, 3) [N·mm], global."""
    r = motion.rotation
    com = np.einsum("kij,j->ki", r, np.asarray(motion.com, float))
    w = lowpass(motion.angular_velocity, rate, cutoff)
    v_com = lowpass(motion.velocity + np.cross(motion.angular_velocity, com), rate, cutoff)
    a = np.gradient(v_com, dt, axis=0)
    alpha = np.gradient(w, dt, axis=0)
    inertia = np.einsum("kij,jl,kml->kim", r, np.asarray(motion.inertia, float), r)
    spin = np.einsum("kij,kj->ki", inertia, alpha) + np.cross(w, np.einsum("kij,kj->ki",
                                                                           inertia, w))
    return motion.position + com, motion.mass * (a - np.asarray(gravity, float)), spin


def _filtered_loads(loads, rate: float, cutoff: float) -> list:
    """Per load (segment, F (K, 3), r × F + T (K, 3)) filtered: the force and its moment about
    the lab origin, zero where the load or its point is undefined."""
    out = []
    for ld in loads:
        at = np.asarray(ld.point, float)
        f = np.asarray(ld.force, float)
        none = ~(np.all(np.isfinite(f), axis=1) & np.all(np.isfinite(at), axis=1))
        f = np.where(none[:, None], 0.0, f)
        m = np.cross(np.where(none[:, None], 0.0, at), f)
        if ld.torque is not None:
            m = m + np.nan_to_num(np.asarray(ld.torque, float))
        out.append((ld.segment, lowpass(f, rate, cutoff), lowpass(m, rate, cutoff)))
    return out


def root_residual(model: BodyModel, motions: dict, loads: list[PointLoad], *,
                  rate: float, cutoff: float, gravity) -> tuple[np.ndarray, np.ndarray]:
    """The force (K, 3) [N] and moment (K, 3) [N·mm, about the root's origin] that the
    recorded motion needs on the root beyond gravity and ``loads``: zero if the loads and the
    motion agree with the model's masses (OpenSim's residual actuators carry it)."""
    dt = 1.0 / rate
    p = motions[model.root].position
    force, moment = np.zeros_like(p), np.zeros_like(p)
    for name, m in motions.items():
        c, f, spin = _wrenches(m, dt, rate, cutoff, gravity)
        force += f
        moment += np.cross(c - p, f) + spin
    for _, f, m in _filtered_loads(loads, rate, cutoff):
        force -= f
        moment -= m - np.cross(p, f)
    return force, moment


def joint_coordinates(joint) -> list[tuple[str, np.ndarray]]:
    """(name, axis in the build pose) of each revolute of ``joint`` in chain order; the
    anatomical knee as its hinge about the first axis (as :mod:`.kinematics` takes it)."""
    axes = joint.axis_matrix
    if joint.kind == "knee":
        return [((revolute_names(joint) or (joint.name,))[0], axes[:, 0])]
    return [(n, axes[:, k]) for k, n in enumerate(revolute_names(joint))]


def generalised_forces(model: BodyModel, motions: dict, owner: dict, angles: dict,
                       loads: list[PointLoad], *, rate: float, cutoff: float,
                       gravity) -> tuple[dict, dict]:
    """Per joint coordinate, the generalised force (K,) [N·mm] the joint must carry, and per
    joint, (its centre (K, 3) [mm], the unit axes (K, 3) of its coordinates), global.

    ``motions``: body name → :class:`BodyMotion` at ``rate`` [Hz] (the segments by their own
    names, with anything else riding on them: knee bones, skin parts); ``owner``: body name →
    the segment whose subtree it belongs to (a segment owns itself); ``angles``: coordinate →
    (K,) [rad], for the Cardan chains' axes; ``loads``: the external forces besides gravity
    ``gravity`` [mm/s²]."""
    dt = 1.0 / rate
    terms = {name: _wrenches(m, dt, rate, cutoff, gravity) for name, m in motions.items()}
    filtered = _filtered_loads(loads, rate, cutoff)
    out, frames = {}, {}
    for j in model.joints:
        coords = joint_coordinates(j)
        if not coords:
            continue
        if j.parent not in motions:
            raise InputError(f"joint '{j.name}': no recorded motion of its parent '{j.parent}'",
                             key="inverse dynamics", expected="every segment's motion")
        below = model.subtree(j.child)
        rp = motions[j.parent].rotation
        origin = np.asarray(model.segments[j.parent].origin, float)
        p = motions[j.parent].position + np.einsum(
            "kij,j->ki", rp, np.asarray(j.position, float) - origin)
        moment = np.zeros_like(p)
        for name, (c, f, spin) in terms.items():
            if owner.get(name, name) in below:
                moment += np.cross(c - p, f) + spin
        for seg, force, about_origin in filtered:
            if seg in below:   # (r − p) × F = r × F − p × F
                moment -= about_origin - np.cross(p, force)
        local = np.broadcast_to(np.eye(3), rp.shape)
        axes = []
        for name, axis in coords:
            u = np.einsum("kij,j->ki", rp @ local, axis)
            axes.append(u)
            out[name] = np.einsum("ki,ki->k", u, moment)
            q = np.asarray(angles.get(name, np.zeros(len(p))), float)
            local = local @ Rotation.from_rotvec(np.outer(q, axis)).as_matrix()
        frames[j.name] = (p, axes)
    return out, frames
