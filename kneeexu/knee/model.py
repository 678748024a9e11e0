"""The knee as a pure description ready for the builder: parts, contact objects and what a run
needs to drive and report it. Produced by :func:`kneeexu.knee.describe_knee`; no Exudyn here.

Frames: the femur is fixed with its frame = the global frame (x anterior, y superior, z lateral,
right knee); every other body's points are in its own body frame, whose start pose is in its
:class:`~kneeexu.parts.RigidBodySpec`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from ..parts import Parts


@dataclass(frozen=True)
class QuadricepsLine:
    """A constant force on the patella at ``point`` [mm, patella frame] pulling towards
    ``origin`` [mm, femur = global frame]: magnitude ``force`` [N]."""

    name: str
    point: tuple
    origin: tuple
    force: float


@dataclass(frozen=True)
class ToneLine:
    """A muscle's tone on ``body`` (tibia or patella) at ``point`` [mm, its frame] pulling
    towards ``origin`` [mm, femur = global frame]: ``force`` [N], or, with ``muscle``
    (:class:`kneeexu.tissues.hill_rigid_tendon.HillMuscle`), its force at the muscle–tendon
    length ``path_rest`` [mm, the path off this line] + the line's length; ``force`` is then
    the value at the reading pose."""

    name: str
    body: str
    point: tuple
    origin: tuple
    force: float
    muscle: Any = None
    path_rest: float = 0.0


@dataclass(frozen=True)
class KneeModel:
    name: str
    source: str  # "default" or "lenhart2015"
    parts: Parts
    contacts: MappingProxyType  # contact name (MeshContactPairSpec.contact) -> MeshContact
    quadriceps: tuple[QuadricepsLine, ...] = ()
    tone: tuple[ToneLine, ...] = ()
    # Flexion: the tibia rotates by +angle about this axis (point [mm], unit direction), global.
    flexion_axis: tuple = ((0.0, 0.0, 0.0), (0.0, 0.0, -1.0))
    # Source bundle name (ACL_AM, sMCL_A, MA, AIML...) -> names of its ligament parts.
    bundle_groups: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    # Meniscus ("medial"/"lateral") -> names of its wedge bodies, horn to horn.
    wedges: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    # Name of the patellofemoral element-mode contact and its grid element areas [mm²].
    patellofemoral_contact: str | None = None
    patellar_element_areas: np.ndarray | None = None
    # Names of the medial / lateral tibiofemoral contacts.
    tibiofemoral_contacts: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    # Bundle name -> its origin-insertion distance at the imaging (reference) pose [mm].
    bundle_imaging_lengths: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    # Meniscus bushing name -> its derivation (kneeexu.knee.menisci.WedgeJoint: L, A, I, params).
    meniscus_joints: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    # Wedge body name -> names of its contacts (against the femur, against the tibia).
    meniscal_contacts: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    # Bodies that move with the tibia when the knee is flexed rigidly (tibia and wedges).
    tibia_carried: tuple[str, ...] = ()
    # Lenhart knee: how smith2019 strands map onto the bundles (kneeexu.knee.bundles.BundleMapping
    # rows); empty for the default knee.
    bundle_report: tuple = ()
