"""The knee's contact objects: one :class:`~kneeexu.contact.mesh_contact.MeshContact` per force
pair, each with the :class:`~kneeexu.parts.MeshContactPairSpec` that tells the builder
which bodies it joins (SDF body = body_a, point body = body_b).

- A scenario pair whose points are the tibial cartilage of both plateaus becomes two pairs,
  ``<name>_medial`` and ``<name>_lateral`` (the plateau meshes), so that in patch mode each
  compartment is one force of its own.
- An element-mode pair on the patellar cartilage uses the patellar grid
  (:func:`kneeexu.anatomy.patellar_grid.patellar_grid`, ``element_size`` cells): one contact per
  element, pressure = element force / element area.
- ``points_off`` / ``points_within`` keep only part of the point surface: the tibia's bare bone
  (off its cartilage) near the femoral cartilage is the tibial spines' pair. Only pairs on
  tibial cartilage count as tibiofemoral (the compartment forces, the contact pose).
- Every meniscus wedge gets two patch-mode pairs with the scenario's meniscus law (the source's
  k = 19 N/mm^3.37, n = 3.37, B = 0.1 N·s/mm unless ``knee.meniscus_contact`` says otherwise):
  its superior faces against the femoral cartilage and its inferior faces against the tibial
  cartilage of its compartment. A face counts as superior (inferior) if its outward normal lies
  within :data:`FACING_CONE_DEG` of the axial (−axial) direction; the steep peripheral wall and
  the cut faces between wedges are in neither set. Points are in the wedge body's frame.

Each SDF is built once per surface (and cached on disk by :func:`kneeexu.contact.sdf.build_sdf`).
Units: mm, N, s. No Exudyn here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from ..anatomy.cartilage import cone_region
from ..anatomy.mass_properties import volume_integrals
from ..anatomy.patellar_grid import patellar_grid
from ..contact.mesh_contact import MeshContact
from ..contact.points import vertex_points
from ..contact.sdf import build_sdf
from ..errors import InputError
from .geometry import KneeGeometry
from ..parts import MeshContactPairSpec
from ..tissues.hertz_contact import MENISCUS_CARTILAGE

FACING_CONE_DEG = 70.0
COVERED = 0.5  # mm: a point this close to a points_off surface counts as covered by it
TIBIA_BOTH = "tibia_cartilage"
SPLIT = {"medial": "tibia_cartilage_medial", "lateral": "tibia_cartilage_lateral"}


@dataclass
class KneeContacts:
    """What :func:`knee_contacts` returns: pair specs, contact objects by name, the names of the
    tibiofemoral contacts, the patellofemoral element contact and its element areas [mm²], the
    meniscus contacts per wedge body ((femur, tibia) names), and notes."""

    pairs: list = field(default_factory=list)
    objects: dict = field(default_factory=dict)
    tibiofemoral: list = field(default_factory=list)
    patellofemoral: str | None = None
    patellar_element_areas: np.ndarray | None = None
    meniscal: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    def add(self, name: str, contact: MeshContact, body_a: str, body_b: str) -> None:
        if name in self.objects:
            raise InputError(f"contact name '{name}' is produced twice", key=f"contacts.{name}",
                             expected="distinct contact pair names (a tibial pair 'x' also "
                                      "makes 'x_medial' and 'x_lateral')")
        self.objects[name] = contact
        self.pairs.append(MeshContactPairSpec(name=name, contact=name, body_a=body_a,
                                              body_b=body_b))


class _Fields:
    """SDFs by surface role, built (or loaded from the disk cache) once per geometry."""

    def __init__(self, geometry: KneeGeometry, spacing: float, margin: float):
        self.geometry, self.spacing, self.margin = geometry, spacing, margin

    def __call__(self, role: str):
        return self.geometry.derived(
            ("sdf", role, self.spacing, self.margin),
            lambda: build_sdf(self.geometry.contact_surface(role), spacing=self.spacing,
                              margin=self.margin))


def facing_points(mesh: trimesh.Trimesh, direction, cone_deg: float = FACING_CONE_DEG):
    """(points, outward normals, areas) [mm, -, mm²] of the vertices of ``mesh``'s faces whose
    outward normal lies within ``cone_deg`` of ``direction``; each vertex carries a third of the
    area of every selected face touching it."""
    faces = np.flatnonzero(cone_region(mesh, direction, cone_deg))
    if len(faces) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
    sub = mesh.submesh([faces], append=True, repair=False)
    pts, nrm, area, _ = vertex_points(sub)
    # vertex_points follows the winding; a closed inside-out mesh has inward normals.
    if volume_integrals(mesh.vertices, mesh.faces)[0] < 0:
        nrm = -nrm
    return pts, nrm, area


def _scenario_pairs(scenario, geometry, fields, out: KneeContacts, bodies: dict) -> None:
    for name, spec in scenario.contacts.items():
        if not spec.enabled:
            continue
        key = f"contacts.{name}"
        for role, sub in (("sdf_surface", spec.sdf_surface), ("point_surface", spec.point_surface)):
            if sub not in geometry.surfaces:
                raise InputError(f"contact '{name}': knee '{geometry.source}' has no surface "
                                 f"'{sub}'", key=f"{key}.{role}",
                                 expected="one of " + ", ".join(geometry.surfaces))
        a, b = geometry.surface(spec.sdf_surface), geometry.surface(spec.point_surface)
        if a.body == b.body:
            raise InputError(f"contact '{name}' joins body '{a.body}' to itself", key=key)
        if b.body.startswith("meniscus"):
            raise InputError(f"contact '{name}': meniscus contacts are made per wedge from the "
                             "knee section", key=f"{key}.point_surface",
                             expected="a cartilage surface of femur, tibia or patella "
                                      "(meniscus contact law: knee.meniscus_contact)")
        for body in (a.body, b.body):
            if body not in bodies:
                raise InputError(f"contact '{name}': no body '{body}' in the knee model", key=key)
        sdf = fields(spec.sdf_surface)
        if spec.point_surface == TIBIA_BOTH:
            targets = [(f"{name}_{side}", role) for side, role in SPLIT.items()]
        else:
            targets = [(name, spec.point_surface)]
        for cname, role in targets:
            if spec.mode == "element" and b.body == "patella":
                grid = patellar_grid(geometry.surface(role).mesh, cell=spec.element_size)
                contact = MeshContact(sdf, grid.centres, grid.normals, grid.areas, spec.law,
                                      mode="element")
                if out.patellofemoral is not None:
                    raise InputError("two patellofemoral element contacts", key=key,
                                     expected=f"one (already '{out.patellofemoral}')")
                out.patellofemoral = cname
                out.patellar_element_areas = np.asarray(grid.areas).copy()
                out.notes.append(f"{cname}: {len(grid)} patellar elements of "
                                 f"{spec.element_size:g} mm, {grid.total_area:.0f} mm² in all")
            else:
                # Articular side only: a penetrating point of the far side or the rim walls would
                # switch its force off and on as its normal turned past the kernel's facing test.
                pts, nrm, area, _ = vertex_points(geometry.contact_surface(role))
                keep = geometry.derived(
                    ("selected_points", role, spec.sdf_surface, spec.points_off,
                     spec.points_within), lambda: _selected_points(name, spec, geometry, role, pts))
                if keep is not None:
                    pts, nrm, area = pts[keep], nrm[keep], area[keep]
                    out.notes.append(f"{cname}: {len(pts)} of {len(keep)} points of {role} "
                                     + _selection_words(spec))
                contact = MeshContact(sdf, pts, nrm, area, spec.law, mode=spec.mode)
            out.add(cname, contact, a.body, b.body)
            if a.body == "femur" and b.body == "tibia" and role in (TIBIA_BOTH, *SPLIT.values()):
                out.tibiofemoral.append(cname)


def _selected_points(name, spec, geometry, role, pts):
    """Mask of the points the pair keeps (``points_within``, ``points_off``), or None for all."""
    if spec.points_within is None and spec.points_off is None:
        return None
    key, body = f"contacts.{name}", geometry.surface(role).body
    keep = np.ones(len(pts), dtype=bool)
    if spec.points_off is not None:
        if spec.points_off not in geometry.surfaces:
            raise InputError(f"contact '{name}': knee '{geometry.source}' has no surface "
                             f"'{spec.points_off}'", key=f"{key}.points_off",
                             expected="one of " + ", ".join(geometry.surfaces))
        cover = geometry.surface(spec.points_off)
        if cover.body != body:
            raise InputError(f"contact '{name}': points_off '{spec.points_off}' is on body "
                             f"'{cover.body}', the points on '{body}'",
                             key=f"{key}.points_off", expected="a surface of the points' body")
        _, gap, _ = trimesh.proximity.closest_point(cover.mesh, pts)
        keep &= gap > COVERED
    if spec.points_within is not None:
        target = geometry.in_femur_frame(spec.sdf_surface)
        _, gap, _ = trimesh.proximity.closest_point(
            target, geometry.reference_poses[body].apply(pts))
        keep &= gap <= spec.points_within
    if not keep.any():
        raise InputError(f"contact '{name}': no point of '{role}' is left", key=key,
                         expected="points_within / points_off that keep some of its points",
                         got=_selection_words(spec))
    return keep


def _selection_words(spec) -> str:
    words = []
    if spec.points_off is not None:
        words.append(f"off {spec.points_off}")
    if spec.points_within is not None:
        words.append(f"within {spec.points_within:g} mm of {spec.sdf_surface} at the imaging "
                     "pose")
    return " and ".join(words)


def _meniscus_pairs(scenario, geometry, fields, out: KneeContacts, wedges: dict) -> None:
    law = scenario.knee.meniscus_contact or MENISCUS_CARTILAGE
    mode = scenario.knee.meniscus_contact_mode
    if (mode == "elastic_foundation") != hasattr(law, "youngs_modulus"):
        raise InputError(f"meniscus contact mode '{mode}' does not fit its law "
                         f"{type(law).__name__}", key="knee.meniscus_contact",
                         expected="an elastic_foundation law for mode elastic_foundation, "
                                  "a hertz law otherwise")
    for side, bodies in wedges.items():
        against = (("femur", "femur_cartilage", +1.0), ("tibia", SPLIT[side], -1.0))
        angle = scenario.knee.menisci[side].wedge_angle
        for body in bodies:
            names = []
            for target, role, sign in against:
                pts, nrm, area = geometry.derived(
                    ("meniscus_facing", body.name, angle, target),
                    lambda: facing_points(body.wedge.mesh, sign * body.wedge.axial))
                if len(pts) == 0:
                    continue
                name = f"{body.name}_{target}"
                contact = MeshContact(fields(role), body.to_local(pts),
                                      body.directions_to_local(nrm), area, law, mode=mode)
                out.add(name, contact, target, body.name)
                names.append(name)
            out.meniscal[body.name] = tuple(names)
    if wedges:
        out.notes.append(f"meniscus contacts: each wedge's faces within {FACING_CONE_DEG:g}° of "
                         "axial against femur_cartilage and of -axial against its compartment's "
                         f"tibial cartilage, {mode} mode, law {law}")


def knee_contacts(scenario, geometry: KneeGeometry, bodies: dict, wedges: dict) -> KneeContacts:
    """All contact pairs of the knee. ``bodies``: body name -> RigidBodySpec; ``wedges``: side ->
    list of :class:`~kneeexu.knee.menisci.WedgeBody`."""
    fields = _Fields(geometry, scenario.geometry.sdf_spacing, scenario.geometry.sdf_margin)
    out = KneeContacts()
    _scenario_pairs(scenario, geometry, fields, out, bodies)
    _meniscus_pairs(scenario, geometry, fields, out, wedges)
    return out
