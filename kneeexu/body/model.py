"""A body description: segments, joints, sites. Pure data, no Exudyn here.

Frames: global x anterior, y superior, z to the right (OpenSim's). The body is described in its
build pose (standing, arms at the sides, feet flat); each segment's frame is parallel to the
global frame in that pose, with its origin at the segment's proximal joint centre (the pelvis at
the mid-point of the hip joint centres). Units: mm, t, s, N; rotational stiffness N·mm/rad.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..parts import RigidBodySpec
from .ellipsoid import Ellipsoid


@dataclass(frozen=True)
class Regression:
    """What the regression itself gives a segment: mass [t], CoM [mm, segment frame], inertia
    [t·mm², about the CoM]; ``source`` names the table and row, or says how it was derived."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple
    source: str


@dataclass(frozen=True)
class Segment:
    """A rigid segment: ``origin`` [mm, global, build pose]; ``com`` [mm] in the segment frame;
    ``mass`` [t] and ``inertia`` [t·mm²] from its ellipsoid at the body's mean density."""

    name: str
    origin: tuple[float, float, float]
    mass: float
    com: tuple[float, float, float]
    inertia: tuple
    ellipsoid: Ellipsoid
    regression: Regression | None = None

    def rigid_body(self) -> RigidBodySpec:
        return RigidBodySpec(name=self.name, mass=self.mass, com=self.com, inertia=self.inertia,
                             position=self.origin)


@dataclass(frozen=True)
class Joint:
    """A joint between ``parent`` and ``child`` at ``position`` [mm, global, build pose].

    kind: ``spherical`` (three perpendicular revolutes about ``axes``' columns, in order, as the
    source builds it), ``universal`` (the first two), ``revolute`` (about ``axes[:, 0]``, which
    may be skew: the ankle), ``fixed`` (welded), or ``knee`` (left to the knee part attached at
    the segments' ``knee`` sites). Each revolute has a
    torsional spring ``stiffness`` [N·mm/rad] and damper ``damping`` [N·mm·s/rad] and, where
    ``actuated``, a torque actuator."""

    name: str
    kind: str
    parent: str
    child: str
    position: tuple[float, float, float]
    axes: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    stiffness: float = 0.0
    damping: float = 0.0
    actuated: bool = True
    # Names of its revolutes' coordinates (an OpenSim model's: hip_flexion_r, ...); empty: the
    # joint's name with the axis names (see revolute_names).
    coordinate_names: tuple[str, ...] = ()

    @property
    def axis_matrix(self) -> np.ndarray:
        """Columns: the revolute axes (global, build pose)."""
        return np.asarray(self.axes, dtype=float).T


SPHERICAL_AXIS_NAMES = ("flexion", "adduction", "rotation")


def revolute_names(joint: "Joint") -> tuple[str, ...]:
    """The revolutes a joint is built from, in axis order: ``<joint>_flexion``, ``_adduction``,
    ``_rotation`` for a spherical joint (axes z, x, y), the joint's name for a revolute, none for
    the anatomical knee (its part has its own coordinates)."""
    if joint.kind == "fixed":
        return ()
    if joint.coordinate_names:
        return tuple(joint.coordinate_names)
    if joint.kind in ("spherical", "universal"):
        n = 3 if joint.kind == "spherical" else 2
        return tuple(f"{joint.name}_{a}" for a in SPHERICAL_AXIS_NAMES[:n])
    return (joint.name,) if joint.kind == "revolute" else ()


@dataclass(frozen=True)
class Site:
    """A named frame on a segment, where a part attaches (the knee) or a marker sits:
    ``point`` [mm] and ``rotation`` (site → segment) in the segment frame."""

    segment: str
    point: tuple[float, float, float]
    rotation: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    # A knee site: "flexion_axis" puts the knee part's flexion-axis point at the site (the
    # anthropometric body, whose knee frame is its own); "frame" puts the knee part's own frame
    # there (an OpenSim body whose femur frame is the knee geometry's).
    align: str = "flexion_axis"


@dataclass(frozen=True)
class Bushing:
    """A six-axis spring-damper between two segments at ``position`` [mm, global]: the foot's
    skin parts. Translational stiffness [N/mm] / damping [N·s/mm], rotational [N·mm/rad] /
    [N·mm·s/rad], the same about every axis."""

    name: str
    parent: str
    child: str
    position: tuple[float, float, float]
    stiffness: float
    damping: float
    rotational_stiffness: float
    rotational_damping: float


@dataclass(frozen=True)
class BodyModel:
    """A whole body: segments by name, joints parent-first (a tree rooted at ``root``), skin
    bushings, sites, the landmarks it was built from [mm, global], and notes saying what was
    derived how."""

    name: str
    root: str
    segments: dict[str, Segment]
    joints: tuple[Joint, ...]
    bushings: tuple[Bushing, ...] = ()
    sites: dict[str, Site] = field(default_factory=dict)
    landmarks: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    muscles: tuple = ()   # MusclePath s (kneeexu.body.muscles)

    @property
    def mass(self) -> float:
        return float(sum(s.mass for s in self.segments.values()))

    def centre_of_mass(self) -> np.ndarray:
        """Whole-body CoM [mm, global] in the build pose."""
        m = np.array([s.mass for s in self.segments.values()])
        c = np.array([np.add(s.origin, s.com) for s in self.segments.values()])
        return (m[:, None] * c).sum(axis=0) / m.sum()

    def children(self, segment: str) -> list[Joint]:
        return [j for j in self.joints if j.parent == segment]

    def subtree(self, segment: str) -> set[str]:
        """``segment`` and every segment below it (joints, welds and skin bushings)."""
        out, todo = set(), [segment]
        while todo:
            s = todo.pop()
            out.add(s)
            todo += [j.child for j in self.joints if j.parent == s]
            todo += [b.child for b in self.bushings if b.parent == s]
        return out
