"""Grood–Suntay (1983) joint coordinates of a distal body (tibia, patella) relative to the femur.

Pure numpy. Right knee, project frame convention: x anterior, y superior, z lateral.

The anatomical frames are fixed in each body and aligned with the femur (= global) axes at the
imaging pose (:meth:`JointFrames.aligned_at`), so every angle and translation is zero there.
Axes of the joint coordinate system (JCS):

- e1, the femoral medio-lateral axis: femoral anatomical +z (lateral);
- e3, the distal body's long axis: its anatomical +y (superior / proximal);
- e2 = e3 × e1 / |e3 × e1|, the floating axis (anterior at the imaging pose).

Rotation of the distal anatomical frame in the femoral one, as three rotations applied in this
order (first about the femoral axis, last about the distal body's own axis)::

    R = Rz(−flexion) · Rx(adduction) · Ry(internal_rotation)

Signs, right knee (documented because every lab picks its own):

- ``flexion`` > 0: the distal tibia moves posteriorly (rotation about −z, the KneeModel's
  flexion axis direction);
- ``adduction`` > 0 (varus): the distal tibia moves medially (towards −z);
- ``internal_rotation`` > 0: the tibia's anterior face turns medially.

The patella uses the same construction with its own long axis; its angles read as flexion,
``adduction`` = medial spin (inferior pole moves medially), ``internal_rotation`` = medial tilt
(anterior face turns medially).

Translations are Grood–Suntay's: the vector H from the femoral origin to the distal origin
written in the (non-orthogonal) JCS basis, H = lateral·e1 + anterior·e2 + proximal·e3, in mm:
``lateral`` > 0 the distal body moved laterally, ``anterior`` > 0 anteriorly, ``proximal`` > 0
proximally (compression; distraction is negative). Both origins coincide at the imaging pose.

Angles are unique for |adduction| < 90° (gimbal lock at ±90°, far outside a knee's range).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

ANGLES = ("flexion", "adduction", "internal_rotation")
TRANSLATIONS = ("lateral", "anterior", "proximal")


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def jcs_rotation(flexion: float, adduction: float, internal_rotation: float) -> np.ndarray:
    """The distal anatomical frame in the femoral one for the given angles [rad]."""
    return rot_z(-flexion) @ rot_x(adduction) @ rot_y(internal_rotation)


@dataclass(frozen=True)
class JointCoordinates:
    """Angles [rad] and translations [mm], each an array over the poses given."""

    flexion: np.ndarray
    adduction: np.ndarray
    internal_rotation: np.ndarray
    lateral: np.ndarray
    anterior: np.ndarray
    proximal: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in ANGLES + TRANSLATIONS}


def _stack(a, shape_tail, what):
    a = np.asarray(a, dtype=float)
    single = a.shape == shape_tail
    a = a.reshape((-1,) + shape_tail) if single else a
    if a.shape[1:] != shape_tail:
        raise InputError(f"{what} has the wrong shape", expected=f"(N, {shape_tail}) or "
                         f"{shape_tail}", got=a.shape)
    return a


def angles_of(r_rel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(flexion, adduction, internal_rotation) [rad] of relative rotations (N, 3, 3) that map
    distal anatomical axes to femoral anatomical axes."""
    r = _stack(r_rel, (3, 3), "relative rotation")
    # Column 1 is the distal long axis e3 = (cosβ sinα, cosβ cosα, sinβ); row 2 holds
    # (−cosβ sinγ, sinβ, cosβ cosγ): see jcs_rotation.
    adduction = np.arcsin(np.clip(r[:, 2, 1], -1.0, 1.0))
    flexion = np.arctan2(r[:, 0, 1], r[:, 1, 1])
    internal = np.arctan2(-r[:, 2, 0], r[:, 2, 2])
    return flexion, adduction, internal


@dataclass(frozen=True)
class JointFrames:
    """Anatomical frames fixed in the femur (proximal) and the distal body.

    ``rotation_*``: anatomical axes → body axes (3×3); ``origin_*`` [mm]: the JCS origin in
    that body's frame. Poses passed to :meth:`coordinates` are body frame → global.
    """

    rotation_proximal: np.ndarray
    origin_proximal: np.ndarray
    rotation_distal: np.ndarray
    origin_distal: np.ndarray

    @staticmethod
    def aligned_at(proximal_pose, distal_pose, origin, axes=None) -> "JointFrames":
        """Frames whose axes are ``axes`` (3×3, columns x anterior, y superior, z lateral in
        global; default the global axes) and whose origins are both at ``origin`` [mm, global]
        when the bodies are at the given (imaging) poses, each pose being (position [mm],
        rotation body→global)."""
        (pp, rp), (pd, rd) = ((np.asarray(p, float), np.asarray(r, float))
                              for p, r in (proximal_pose, distal_pose))
        a = np.eye(3) if axes is None else np.asarray(axes, float)
        if not np.allclose(a.T @ a, np.eye(3), atol=1e-9) or np.linalg.det(a) < 0:
            raise InputError("anatomical axes must form a proper rotation matrix",
                             expected="orthonormal columns x, y, z with det +1")
        o = np.asarray(origin, float)
        return JointFrames(rp.T @ a, rp.T @ (o - pp), rd.T @ a, rd.T @ (o - pd))

    @staticmethod
    def about_flexion_axis(proximal_pose, distal_pose, origin, flexion_direction,
                           superior=(0.0, 1.0, 0.0)) -> "JointFrames":
        """Frames aligned at the imaging pose whose e1 is the knee's flexion axis: z = −
        ``flexion_direction`` (the direction the tibia turns about when flexing, −z for a right
        knee), y = ``superior`` made perpendicular to it. Then the Grood–Suntay flexion is
        exactly the angle a driver about ``flexion_direction`` prescribes."""
        z = -np.asarray(flexion_direction, float)
        z = z / np.linalg.norm(z)
        y = np.asarray(superior, float)
        y = y - (y @ z) * z
        y = y / np.linalg.norm(y)
        return JointFrames.aligned_at(proximal_pose, distal_pose, origin,
                                      np.column_stack([np.cross(y, z), y, z]))

    def coordinates(self, proximal_position, proximal_rotation, distal_position,
                    distal_rotation) -> JointCoordinates:
        """Grood–Suntay coordinates for N poses: positions (N, 3) [mm], rotations (N, 3, 3)
        body→global (or a single pose: (3,) and (3, 3))."""
        pp = _stack(proximal_position, (3,), "proximal position")
        rp = _stack(proximal_rotation, (3, 3), "proximal rotation")
        pd = _stack(distal_position, (3,), "distal position")
        rd = _stack(distal_rotation, (3, 3), "distal rotation")
        n = max(len(pp), len(rp), len(pd), len(rd))
        pp, rp, pd, rd = (np.broadcast_to(a, (n,) + a.shape[1:]) for a in (pp, rp, pd, rd))
        fa = rp @ self.rotation_proximal          # femoral anatomical axes in global
        da = rd @ self.rotation_distal            # distal anatomical axes in global
        r_rel = np.swapaxes(fa, 1, 2) @ da
        flexion, adduction, internal = angles_of(r_rel)
        h = (pd + rd @ self.origin_distal) - (pp + rp @ self.origin_proximal)
        e1 = fa[:, :, 2]
        e3 = da[:, :, 1]
        e2 = np.cross(e3, e1)
        e2 /= np.linalg.norm(e2, axis=1)[:, None]
        # H in the JCS basis (e2 is orthogonal to e1 and e3, the other two are not).
        basis = np.stack([e1, e2, e3], axis=2)
        q = np.linalg.solve(basis, h[:, :, None])[:, :, 0]
        return JointCoordinates(flexion, adduction, internal, q[:, 0], q[:, 1], q[:, 2])
