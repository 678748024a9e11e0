"""Pure descriptions of the parts a knee model is assembled from (no Exudyn here).

Internal units throughout: mm, tonne (t), s, N; so stiffness in N/mm, inertia in t·mm², torques
in N·mm, rotational stiffness in N·mm/rad. Points and frames of a body are in that body's frame,
whose origin is the body's *reference point* (where the builder applies contact forces) and whose
pose in the global frame (x anterior, y superior, z lateral) is ``position`` / ``rotation``.

The builder in :mod:`kneeexu.mbs` turns a :class:`Parts` into Exudyn items.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .tissues.blankevoort1991 import (DEFAULT_DAMPING_LENGTHENING, DEFAULT_DAMPING_SHORTENING,
                                      DEFAULT_TRANSITION_STRAIN, Blankevoort1991Params)

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]
Mat6 = tuple[tuple[float, ...], ...]


def _vec(value, n: int, what: str) -> tuple[float, ...]:
    a = np.asarray(value, dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise InputError(f"{what} must be {n} finite numbers", expected=f"shape ({n},)",
                         got=np.shape(value))
    return tuple(float(x) for x in a)


def _mat(value, n: int, what: str) -> tuple[tuple[float, ...], ...]:
    a = np.asarray(value, dtype=float)
    if a.shape != (n, n) or not np.all(np.isfinite(a)):
        raise InputError(f"{what} must be a finite {n}x{n} matrix", expected=f"shape ({n}, {n})",
                         got=np.shape(value))
    return tuple(tuple(float(x) for x in row) for row in a)


def _rotation(value, what: str) -> Mat3:
    r = _mat(value, 3, what)
    a = np.asarray(r)
    if not np.allclose(a @ a.T, np.eye(3), atol=1e-9) or np.linalg.det(a) < 0:
        raise InputError(f"{what} is not a proper rotation matrix", expected="R Rᵀ = I, det R = +1")
    return r


def _name(value, what: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise InputError(f"{what} must be a non-empty string", got=value)
    return value


def _set(obj, attr, value):
    object.__setattr__(obj, attr, value)


_IDENTITY: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def _check_frames(obj, what: str) -> None:
    """Validate a two-body part's joint frame (position_a/b, rotation_a/b) in place."""
    for key in ("a", "b"):
        _set(obj, f"position_{key}", _vec(getattr(obj, f"position_{key}"), 3,
                                          f"{what} '{obj.name}' position_{key}"))
        _set(obj, f"rotation_{key}", _rotation(getattr(obj, f"rotation_{key}"),
                                               f"{what} '{obj.name}' rotation_{key}"))


def frames_at_global(name: str, body_a: "RigidBodySpec", body_b: "RigidBodySpec", position,
                     rotation=None) -> dict:
    """A joint frame given in the global frame at the bodies' start poses, as the four fields
    (position_a, rotation_a, position_b, rotation_b) of a two-body part."""
    p = np.asarray(_vec(position, 3, f"'{name}' position"))
    r = np.asarray(_rotation(_IDENTITY if rotation is None else rotation, f"'{name}' rotation"))
    frames = {}
    for key, body in (("a", body_a), ("b", body_b)):
        rb, pb = np.asarray(body.rotation), np.asarray(body.position)
        frames[f"position_{key}"] = rb.T @ (p - pb)
        frames[f"rotation_{key}"] = rb.T @ r
    return frames
_ZERO3: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RigidBodySpec:
    """A rigid segment.

    mass [t]; com [mm] in the body frame; inertia [t·mm²] about the COM in body axes;
    position [mm] / rotation (3×3, body→global) the body frame at the start; velocity [mm/s] of
    the reference point and angular_velocity [rad/s], both global; ``fixed`` bodies never move.
    """

    name: str
    mass: float
    com: Vec3 = _ZERO3
    inertia: Mat3 = ((0.0, 0.0, 0.0),) * 3
    position: Vec3 = _ZERO3
    rotation: Mat3 = _IDENTITY
    fixed: bool = False
    velocity: Vec3 = _ZERO3
    angular_velocity: Vec3 = _ZERO3

    def __post_init__(self):
        _name(self.name, "body name")
        _set(self, "com", _vec(self.com, 3, f"body '{self.name}' com"))
        _set(self, "inertia", _mat(self.inertia, 3, f"body '{self.name}' inertia"))
        _set(self, "position", _vec(self.position, 3, f"body '{self.name}' position"))
        _set(self, "rotation", _rotation(self.rotation, f"body '{self.name}' rotation"))
        _set(self, "velocity", _vec(self.velocity, 3, f"body '{self.name}' velocity"))
        _set(self, "angular_velocity",
             _vec(self.angular_velocity, 3, f"body '{self.name}' angular_velocity"))
        if self.fixed:
            return
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise InputError(f"body '{self.name}': a moving body needs a positive mass",
                             expected="mass > 0 t", got=self.mass)
        j = np.asarray(self.inertia)
        if not np.allclose(j, j.T, rtol=1e-12, atol=0) or np.any(np.linalg.eigvalsh(j) <= 0):
            raise InputError(f"body '{self.name}': inertia must be symmetric positive definite",
                             expected="t·mm² tensor about the COM")


@dataclass(frozen=True)
class LigamentSpec:
    """One Blankevoort 1991 bundle between two body points.

    point_a/point_b [mm] in the frames of body_a/body_b; stiffness k [N] (force per unit
    strain); l0 [mm] zero-load length; eps1 [-] transition strain (toe region up to 2·eps1);
    damping_lengthening / damping_shortening [N·s/mm], acting only while taut. Defaults are the
    source model's (ε₁ = 0.03, 0.5 / 0.01 N·s/mm).
    """

    name: str
    body_a: str
    point_a: Vec3
    body_b: str
    point_b: Vec3
    stiffness: float
    l0: float
    eps1: float = DEFAULT_TRANSITION_STRAIN
    damping_lengthening: float = DEFAULT_DAMPING_LENGTHENING
    damping_shortening: float = DEFAULT_DAMPING_SHORTENING

    def __post_init__(self):
        _name(self.name, "ligament name")
        _set(self, "point_a", _vec(self.point_a, 3, f"ligament '{self.name}' point_a"))
        _set(self, "point_b", _vec(self.point_b, 3, f"ligament '{self.name}' point_b"))
        try:
            self.params
        except InputError as exc:
            raise InputError(f"ligament '{self.name}': {exc}") from None
        if not (isinstance(self.l0, (int, float)) and np.isfinite(self.l0) and self.l0 > 0):
            raise InputError(f"ligament '{self.name}': l0 must be positive", key="l0",
                             expected="l0 > 0 mm", got=self.l0)

    @property
    def params(self) -> Blankevoort1991Params:
        """The law parameters in the tissue module's form (l₀ excluded)."""
        return Blankevoort1991Params(stiffness=self.stiffness, transition_strain=self.eps1,
                                     damping_lengthening=self.damping_lengthening,
                                     damping_shortening=self.damping_shortening)


@dataclass(frozen=True)
class BushingSpec:
    """A 6-axis linear spring-damper between two bodies at one joint frame.

    The joint frame is given in both bodies: position_a [mm] / rotation_a (joint→body a) and
    position_b / rotation_b; at the start they should coincide in space. ``stiffness`` is 6×6
    acting on (translation [mm], rotation [rad]) of frame b relative to frame a, in joint axes:
    blocks N/mm, N/rad, N·mm/mm, N·mm/rad; ``damping`` likewise per mm/s and rad/s. ``offset``
    (6) is the relative pose at which the spring is unloaded. ``intrinsic`` selects Exudyn's
    order-independent SE(3)-logarithm formulation (mid-frame) instead of Tait–Bryan angles in
    frame a.
    """

    name: str
    body_a: str
    body_b: str
    stiffness: Mat6
    damping: Mat6
    position_a: Vec3 = _ZERO3
    rotation_a: Mat3 = _IDENTITY
    position_b: Vec3 = _ZERO3
    rotation_b: Mat3 = _IDENTITY
    offset: tuple[float, ...] = (0.0,) * 6
    intrinsic: bool = True

    def __post_init__(self):
        _name(self.name, "bushing name")
        _set(self, "stiffness", _mat(self.stiffness, 6, f"bushing '{self.name}' stiffness"))
        _set(self, "damping", _mat(self.damping, 6, f"bushing '{self.name}' damping"))
        _check_frames(self, "bushing")
        _set(self, "offset", _vec(self.offset, 6, f"bushing '{self.name}' offset"))

    @staticmethod
    def at_global_frame(name: str, body_a: RigidBodySpec, body_b: RigidBodySpec,
                        position, rotation=_IDENTITY, **kwargs) -> "BushingSpec":
        """A bushing whose joint frame is ``position`` [mm] / ``rotation`` in the global frame
        at the bodies' start poses."""
        return BushingSpec(name=name, body_a=body_a.name, body_b=body_b.name, **kwargs,
                           **frames_at_global(name, body_a, body_b, position, rotation))


@dataclass(frozen=True)
class RevoluteSpec:
    """A revolute joint between two bodies with a torsional spring-damper and a torque actuator
    about its axis: the source's joints (three of them make a spherical joint).

    The joint frame is given in both bodies as for :class:`BushingSpec`; its z axis is the joint
    axis. ``stiffness`` [N·mm/rad] and ``damping`` [N·mm·s/rad] act on the angle of frame b about
    z relative to frame a, unloaded at ``offset`` [rad]; ``actuated`` joints take a torque
    [N·mm] set by a controller.
    """

    name: str
    body_a: str
    body_b: str
    position_a: Vec3 = _ZERO3
    rotation_a: Mat3 = _IDENTITY
    position_b: Vec3 = _ZERO3
    rotation_b: Mat3 = _IDENTITY
    stiffness: float = 0.0
    damping: float = 0.0
    offset: float = 0.0
    actuated: bool = True

    def __post_init__(self):
        _name(self.name, "revolute name")
        _check_frames(self, "revolute")
        for attr in ("stiffness", "damping"):
            v = getattr(self, attr)
            if not (np.isfinite(v) and v >= 0):
                raise InputError(f"revolute '{self.name}' {attr} must be >= 0", got=v)

    @staticmethod
    def about_global_axis(name: str, body_a: RigidBodySpec, body_b: RigidBodySpec, position,
                          axis, **kwargs) -> "RevoluteSpec":
        """A revolute about ``axis`` through ``position`` [mm], both global at the bodies'
        start poses."""
        return RevoluteSpec(name, body_a.name, body_b.name, **kwargs, **frames_at_global(
            name, body_a, body_b, position, frame_with_z(axis)))


@dataclass(frozen=True)
class FixedSpec:
    """Two bodies welded at one frame (given in both, as for :class:`BushingSpec`): the knee
    part's femur to the body's thigh, its tibia to the shank."""

    name: str
    body_a: str
    body_b: str
    position_a: Vec3 = _ZERO3
    rotation_a: Mat3 = _IDENTITY
    position_b: Vec3 = _ZERO3
    rotation_b: Mat3 = _IDENTITY

    def __post_init__(self):
        _name(self.name, "fixed joint name")
        _check_frames(self, "fixed joint")

    @staticmethod
    def at_global_point(name: str, body_a: RigidBodySpec, body_b: RigidBodySpec,
                        position) -> "FixedSpec":
        return FixedSpec(name, body_a.name, body_b.name,
                         **frames_at_global(name, body_a, body_b, position))


def frame_with_z(axis) -> np.ndarray:
    """A rotation matrix whose third column is the unit ``axis`` (the others completing a
    right-handed frame, the first as close to global x as the axis allows)."""
    z = np.asarray(_vec(axis, 3, "axis"))
    n = np.linalg.norm(z)
    if n == 0:
        raise InputError("an axis must not be the zero vector")
    z = z / n
    ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = ref - (ref @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


@dataclass(frozen=True)
class MeshContactPairSpec:
    """Contact between two bodies evaluated by a contact object known by name ``contact``.

    The contact object (supplied to the builder under that name) receives the poses of body_a
    and body_b (reference point [mm], rotation) and must return forces [N] and torques [N·mm]
    about each body's reference point, in global axes.
    """

    name: str
    contact: str
    body_a: str
    body_b: str

    def __post_init__(self):
        for attr in ("name", "contact", "body_a", "body_b"):
            _name(getattr(self, attr), f"contact pair {attr}")
        if self.body_a == self.body_b:
            raise InputError(f"contact pair '{self.name}' joins body '{self.body_a}' to itself")


@dataclass(frozen=True)
class Parts:
    """Everything the builder adds: bodies, ligaments, bushings, contact pairs, revolutes and
    fixed joints.

    Names are unique across all parts; every referenced body exists.
    """

    bodies: tuple[RigidBodySpec, ...] = ()
    ligaments: tuple[LigamentSpec, ...] = ()
    bushings: tuple[BushingSpec, ...] = ()
    contact_pairs: tuple[MeshContactPairSpec, ...] = field(default=())
    revolutes: tuple[RevoluteSpec, ...] = ()
    fixed: tuple[FixedSpec, ...] = ()

    def __post_init__(self):
        for attr in ("bodies", "ligaments", "bushings", "contact_pairs", "revolutes", "fixed"):
            _set(self, attr, tuple(getattr(self, attr)))
        seen: set[str] = set()
        for part in (self.bodies + self.ligaments + self.bushings + self.contact_pairs
                     + self.revolutes + self.fixed):
            if part.name in seen:
                raise InputError(f"part name '{part.name}' is used twice",
                                 expected="unique names across bodies, ligaments, bushings "
                                          "and contact pairs")
            seen.add(part.name)
        bodies = {b.name: b for b in self.bodies}
        for part in (self.ligaments + self.bushings + self.contact_pairs + self.revolutes
                     + self.fixed):
            for end in (part.body_a, part.body_b):
                if end not in bodies:
                    raise InputError(f"'{part.name}' refers to unknown body '{end}'",
                                     expected="one of " + ", ".join(sorted(bodies)))
            if bodies[part.body_a].fixed and bodies[part.body_b].fixed:
                raise InputError(f"'{part.name}' joins two fixed bodies and would do nothing")

    def body(self, name: str) -> RigidBodySpec:
        for b in self.bodies:
            if b.name == name:
                return b
        raise InputError(f"no body named '{name}'")
