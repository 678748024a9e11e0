"""Forward kinematics of a body description: joint angles and the pelvis pose in, every
segment's pose out. Pure numpy, vectorised over frames.

The same chain the builder makes: each revolute's axis is fixed in its parent's frame (given
global in the build pose, where every segment frame is parallel to the global frame), a
spherical joint's three revolutes are a Cardan chain, and a segment's frame turns about the
joint centre. A ``knee`` joint (the anatomical knee part) is taken here as a hinge about its
first axis through the knee centre (the anthropometric body's ``knee_<side>`` about +z) — the
truth model of a virtual gait; in a simulation the knee part itself sets the shank's pose.
Angles [rad], positions [mm]; poses are (R (N, 3, 3) segment → global, t (N, 3) its origin).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from .model import BodyModel, revolute_names


def _axis_angle(axis, angle) -> np.ndarray:
    return Rotation.from_rotvec(np.outer(np.asarray(angle, float), axis)).as_matrix()


def coordinates(model: BodyModel) -> list[tuple[str, np.ndarray]]:
    """Every joint coordinate (name, axis in the build pose), parent joints first."""
    out = []
    for j in model.joints:
        axes = j.axis_matrix
        if j.kind == "knee":   # the knee part's flexion, as a hinge about the joint's first axis
            out.append(((revolute_names(j) or (j.name,))[0], axes[:, 0]))
            continue
        out += [(n, axes[:, k]) for k, n in enumerate(revolute_names(j))]
    return out


def segment_poses(model: BodyModel, angles: dict, root_rotation, root_position) -> dict:
    """Poses of every segment (and of the spherical joints' dummy bodies,
    ``<joint>_dummy1/2``) for ``angles`` (coordinate name → (N,) [rad]; missing ones are 0) and
    the root's (pelvis frame) pose ``root_rotation`` (N, 3, 3), ``root_position`` (N, 3)."""
    r0 = np.asarray(root_rotation, float)
    t0 = np.asarray(root_position, float)
    n = len(t0)
    if r0.shape != (n, 3, 3) or t0.shape != (n, 3):
        raise InputError("root pose", expected=f"R ({n}, 3, 3) and t ({n}, 3)",
                         got=(r0.shape, t0.shape))
    known = {name for name, _ in coordinates(model)}
    unknown = sorted(set(angles) - known)
    if unknown:
        raise InputError(f"unknown joint coordinates: {', '.join(unknown)}",
                         expected="some of " + ", ".join(sorted(known)))
    poses = {model.root: (r0, t0)}
    origin = {k: np.asarray(s.origin, float) for k, s in model.segments.items()}
    for j in model.joints:
        if j.parent not in poses:
            raise InputError(f"joint '{j.name}': parent '{j.parent}' comes after its child",
                             expected="joints ordered parent first")
        rp, tp = poses[j.parent]
        axes = j.axis_matrix
        names = revolute_names(j) or (j.name,)
        local = np.broadcast_to(np.eye(3), (n, 3, 3))
        p = np.asarray(j.position, float)
        centre = tp + np.einsum("nij,j->ni", rp, p - origin[j.parent])
        for k, name in enumerate(names):
            axis = axes[:, k]
            q = np.broadcast_to(np.asarray(angles.get(name, 0.0), float), (n,))
            local = local @ _axis_angle(axis, q)
            if k < len(names) - 1:   # the spherical joint's dummy bodies sit at its centre
                poses[f"{j.name}_dummy{k + 1}"] = (rp @ local, centre)
        rc = rp @ local
        poses[j.child] = (rc, centre + np.einsum("nij,j->ni", rc, origin[j.child] - p))
    for b in model.bushings:   # skin parts ride rigidly on their foot segment here
        rp, tp = poses[b.parent]
        poses[b.child] = (rp, tp + np.einsum("nij,j->ni", rp, origin[b.child] - origin[b.parent]))
    return poses


def point_positions(poses: dict, segment: str, local) -> np.ndarray:
    """(N, 3) global positions of a point ``local`` [mm] in ``segment``'s frame."""
    r, t = poses[segment]
    return t + np.einsum("nij,j->ni", r, np.asarray(local, float))
