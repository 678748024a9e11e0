"""OpenSim joint maths: Euler angles of frames, a CustomJoint's motion, a child body's pose in
its parent (the model reader is :mod:`.osim`). Lengths mm, angles rad.

Axis functions: constants and linear functions always; with ``splines=True`` also spline
functions through their knots, as natural cubic splines (OpenSim's SimmSpline, whose end
conditions differ by about a micrometre at gait2354's knee). Without it a spline is an error,
so a caller that cannot use a spline-driven joint says so.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import InputError


def rotation_xyz(angles) -> np.ndarray:
    """Rotation matrix of OpenSim's body-fixed X-Y-Z Euler angles [rad]: R = Rx(a)·Ry(b)·Rz(c)."""
    a, b, c = angles
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    cc, sc = math.cos(c), math.sin(c)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return rx @ ry @ rz


def angles_xyz(r) -> np.ndarray:
    """Body-fixed X-Y-Z Euler angles [rad] of a rotation matrix (inverts :func:`rotation_xyz`)."""
    b = math.asin(max(-1.0, min(1.0, r[0, 2])))
    if abs(r[0, 2]) > 1.0 - 1e-12:  # gimbal lock: only a ± c is defined, put it all in a
        return np.array([math.atan2(r[2, 1], r[1, 1]), b, 0.0])
    return np.array([math.atan2(-r[1, 2], r[2, 2]), b, math.atan2(-r[0, 1], r[0, 0])])


def axis_rotation(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about ``axis`` (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def axis_value(ax, q: float, *, splines: bool = False) -> float:
    """A TransformAxis's rotation [rad] or translation [mm] at coordinate value ``q``."""
    f = ax.function
    if f.supported or not splines:
        return f.value(q)
    if f.x is not None and f.y is not None and len(f.x) >= 2:
        return float(CubicSpline(f.x, f.y, bc_type="natural")(q))
    raise InputError(f"transform axis '{ax.name}' has a function kneeexu cannot evaluate",
                     expected="Constant, LinearFunction or a spline with knots", got=f.type)


def joint_transform(joint, values: dict[str, float] | None = None, *, splines: bool = False):
    """Pose of a joint's child frame in its parent frame, ``(R, t)`` [-, mm].

    Coordinates take ``values`` (internal units) or their defaults. A CustomJoint's rotations
    apply in order about axes of the successively rotated frame (OpenSim's body-fixed sequence);
    its translations act along parent-frame axes. A WeldJoint is the identity.
    """
    values = values or {}
    q = {c.name: values.get(c.name, c.default_value) for c in joint.coordinates}
    rot, trans = np.eye(3), np.zeros(3)
    for ax in joint.spatial_transform:
        v = axis_value(ax, q[ax.coordinates[0]] if ax.coordinates else 0.0, splines=splines)
        if ax.is_rotation:
            rot = rot @ axis_rotation(ax.axis, v)
        else:
            trans = trans + v * np.asarray(ax.axis, float) / np.linalg.norm(ax.axis)
    return rot, trans


def joint_placement(joint, values: dict[str, float] | None = None, *, splines: bool = False):
    """In the parent *body* frame: the joint's parent frame moved to the joint's centre
    ``(R, centre)`` and the child *body* frame ``(R, t)``. A CustomJoint turns its child about
    the translated origin, so the centre is the parent frame's origin plus the joint's
    translation (gait2354's knee: a spline of the angle, 0.4 m below the femur's origin)."""
    rj, tj = joint_transform(joint, values, splines=splines)
    rp, tp = rotation_xyz(joint.parent.orientation), np.asarray(joint.parent.translation, float)
    rc, tc = rotation_xyz(joint.child.orientation), np.asarray(joint.child.translation, float)
    # parent body <- parent offset <- joint motion <- child offset^-1 <- child body
    return (rp, tp + rp @ tj), (rp @ rj @ rc.T, tp + rp @ (tj - rj @ rc.T @ tc))


def child_pose_in_parent_body(joint, values: dict[str, float] | None = None):
    """Pose ``(R, t)`` of the child *body* frame expressed in the parent *body* frame."""
    return joint_placement(joint, values)[1]
