r"""Menisci as wedge bodies joined by 6×6 spring-dampers, with the joint stiffness derived from
tissue moduli and each wedge's geometry.

Each meniscus is cut into the scenario's wedges (:func:`kneeexu.anatomy.meniscus_wedges.
section_meniscus`, 10° by default). A wedge is one rigid body whose frame sits at its centre of
mass with axes (e_θ, e_r, e_z) = :func:`kneeexu.tissues.meniscus_matrix.wedge_frame` (e_r
outward from the meniscus centre, e_z axial/proximal, e_θ = e_r × e_z), so a 6×6 matrix given in
(θ, r, z) acts directly in the body's axes. Neighbouring wedges are joined by a
:class:`~kneeexu.parts.BushingSpec` at the midpoint of their centres of mass whose frame is
the mean of the two wedge frames, made orthonormal again (the nearest rotation, by SVD).

Stiffness of one joint (derivation; numbers for both knees in docs/meniscus_matrix_defaults.md)
------------------------------------------------------------------------------------------
Between two centres of mass the meniscus is a curved beam along θ. Wedge i is a sector of angle
Δθᵢ of that beam, with volume Vᵢ, density ρ and inertia Jᵢ about its centre of mass.

1. *Section area.* By Pappus' theorem a solid swept by a section A through the angle Δθ has
   V = A·r_c·Δθ, r_c the radius of the section's area centroid. The sector's centre of mass lies
   at r_com = sinc(Δθ/2)·r_v (sinc x = sin x / x; 0.9987 for 10°), r_v = ∫r²dA/∫r dA the
   section's r-weighted centroid radius; we take **r_c ≈ r_v = r_com/sinc(Δθ/2)**, the centroid
   arc **ℓᵢ = r_c·Δθᵢ** and **Aᵢ = Vᵢ/ℓᵢ**, the wedge's mean section.
2. *Second moments of the section.* The volume covariance Cᵢ = ∫(x−c)(x−c)ᵀdV follows from the
   inertia, J = ρ(tr C·1 − C), as **C = (½ tr J·1 − J)/ρ**; in the wedge axes a piece of
   centroid arc ℓ has C_rr ≈ ℓ·∫r'²dA and C_zz ≈ ℓ·∫z'²dA. The beam bends about e_r with
   I_r = ∫z'²dA and about e_z with I_z = ∫r'²dA, hence **I_r = C_zz/ℓᵢ, I_z = C_rr/ℓᵢ**; the
   torsion constant is the polar moment **Jᵢ = I_r + I_z** (exact for a circle, an upper bound
   otherwise). Steps 1–2 neglect the sector's curvature across the section: r_v − r_c = I_z/(A r_c)
   biases A and I_z low by about (k/r_c)², k = √(I_z/A) the section's radial radius of gyration
   (0.15 % and 0.5 % for the 4 mm × 3 mm test ring at 30 mm, tests/test_knee.py; ≈ 2 % for a
   10 mm wide meniscal section at 20 mm), plus ∫r'³dA/r_c for a section not symmetric about its
   centroid; the spread of the sector's points along the chord adds ≈ R²Δθ⁴/180 to the
   r-variance (0.002 mm² at R = 20 mm, 10°). All far below the beam model's own approximation.
3. *Joint = two half-wedges in series.* From centre of mass i to the boundary plane shared with
   wedge i+1 the beam runs an arc ℓᵢ* = r_c,ᵢ·φᵢ (φᵢ the angle from the centre of mass to the
   plane), and likewise ℓᵢ₊₁* on the other side. Springs in series add compliances, so with
   L = ℓᵢ* + ℓᵢ₊₁* each section property P ∈ {A, I_r, I_z, J} enters as the length-weighted
   harmonic mean **P_eff = L/(ℓᵢ*/Pᵢ + ℓᵢ₊₁*/Pᵢ₊₁)**, giving E·A_eff/L = 1/(ℓᵢ*/(E Aᵢ) +
   ℓᵢ₊₁*/(E Aᵢ₊₁)) exactly.
4. *Beam stiffnesses* (:func:`~kneeexu.tissues.meniscus_matrix.from_tissue_moduli`):
   Kθ = E_θ·A/L (stretch along the fibres), Kr = Kz = G·A/L (shear), TKθ = G·J/L (torsion),
   TKr = E_θ·I_r/L, TKz = E_θ·I_z/L (bending stretches circumferential fibres); couplings 0.
   E_θ and G are the scenario's ``youngs_circumferential`` and ``shear_modulus``.
5. *Damping* C = ``damping_ratio``·K (Adams FIELD's CRATIO form).

An explicit ``matrix:`` in the scenario replaces steps 1–4 for every joint of that meniscus.

Units: mm, t, s, N, rad; stiffness N/mm and N·mm/rad. No Exudyn here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..anatomy.mass_properties import MassProperties
from ..anatomy.meniscus_wedges import MeniscusWedge, section_meniscus
from ..errors import InputError
from .geometry import KneeGeometry, rotation_about
from ..parts import BushingSpec, RigidBodySpec
from ..tissues.meniscus_matrix import (MeniscusMatrixParams, damping_matrix, from_tissue_moduli,
                                      stiffness_matrix, wedge_frame)

SIDES = ("medial", "lateral")


@dataclass(frozen=True, eq=False)
class WedgeBody:
    """One wedge as a body: ``spec`` (frame at the COM, axes (e_θ, e_r, e_z)); ``frame`` (3, 3)
    wedge axes in the meniscus's geometry frame (columns e_θ, e_r, e_z); ``com`` [mm] in that
    frame; ``section`` the wedge's section properties (:class:`WedgeSection`)."""

    name: str
    side: str
    wedge: MeniscusWedge
    spec: RigidBodySpec
    frame: np.ndarray
    com: np.ndarray
    section: "WedgeSection"

    def to_local(self, points) -> np.ndarray:
        """Points [mm] from the meniscus geometry frame into this wedge body's frame."""
        return (np.asarray(points, float) - self.com) @ self.frame

    def directions_to_local(self, vectors) -> np.ndarray:
        return np.asarray(vectors, float) @ self.frame


@dataclass(frozen=True)
class WedgeSection:
    """Mean section of a wedge (step 1–2 of the module docstring): ``centroid_radius`` r_c [mm],
    ``arc_length`` ℓ = r_c·Δθ [mm], ``area`` A [mm²], ``i_r``, ``i_z``, ``torsion`` [mm⁴]."""

    centroid_radius: float
    arc_length: float
    area: float
    i_r: float
    i_z: float
    torsion: float


@dataclass(frozen=True)
class WedgeJoint:
    """One neighbour joint's derivation (steps 3–4): arc ``length`` L [mm] between the COMs,
    effective ``area`` [mm²], ``i_r``, ``i_z``, ``torsion`` [mm⁴], and the resulting ``params``
    (derived or the scenario's explicit matrix); ``explicit`` says which."""

    name: str
    body_a: str
    body_b: str
    length: float
    area: float
    i_r: float
    i_z: float
    torsion: float
    params: MeniscusMatrixParams
    explicit: bool

    @property
    def stiffness(self) -> np.ndarray:
        return stiffness_matrix(self.params)


def wedge_section(wedge: MeniscusWedge) -> WedgeSection:
    """Mean section of ``wedge`` from its volume and inertia (module docstring, steps 1–2)."""
    mp: MassProperties = wedge.mass_properties
    frame = wedge_frame(wedge.radial, wedge.axial)
    rel = mp.com - wedge.centre
    r_com = float(np.linalg.norm(rel - (rel @ wedge.axial) * wedge.axial))
    half = 0.5 * wedge.span
    r_c = r_com * half / math.sin(half)
    arc = r_c * wedge.span
    area = mp.volume / arc
    density = mp.mass / mp.volume
    j = np.asarray(mp.inertia)
    cov = (0.5 * np.trace(j) * np.eye(3) - j) / density  # ∫(x−c)(x−c)ᵀ dV [mm⁵], mesh axes
    local = frame.T @ cov @ frame  # axes (θ, r, z)
    i_r, i_z = local[2, 2] / arc, local[1, 1] / arc
    return WedgeSection(r_c, arc, area, i_r, i_z, i_r + i_z)


def wedge_bodies(geometry: KneeGeometry, side: str, wedge_angle: float) -> list[WedgeBody]:
    """The wedges of the ``side`` meniscus as bodies placed at the geometry's reference pose;
    ``wedge_angle`` [rad]. Names ``meniscus_<side>_wNN`` numbered horn to horn from 0."""
    body = f"meniscus_{side}"
    surface = geometry.surface(body)
    pose = geometry.reference_poses[surface.body]
    wedges = geometry.derived(("meniscus_wedges", side, wedge_angle), lambda: section_meniscus(
        surface.mesh, wedge_deg=math.degrees(wedge_angle), name=body))
    out = []
    for w in wedges:
        frame = wedge_frame(w.radial, w.axial)
        mp = w.mass_properties
        name = f"{body}_w{w.index:02d}"
        spec = RigidBodySpec(name=name, mass=mp.mass, com=(0.0, 0.0, 0.0),
                             inertia=frame.T @ np.asarray(mp.inertia) @ frame,
                             position=pose.apply(mp.com[None])[0],
                             rotation=pose.rotation @ frame)
        out.append(WedgeBody(name, side, w, spec, frame, np.asarray(mp.com), wedge_section(w)))
    return out


def _arc_to_boundary(body: WedgeBody, boundary_angle: float) -> float:
    """Arc [mm] along the centroid radius from the wedge's COM to its cut plane at angle
    ``boundary_angle`` [rad, same measure as the wedge's angles]."""
    w = body.wedge
    plane_dir = rotation_about(w.axial, boundary_angle - w.mid_angle) @ w.radial
    rel = body.com - w.centre
    rel = rel - (rel @ w.axial) * w.axial
    cosang = float(np.clip(rel @ plane_dir / np.linalg.norm(rel), -1.0, 1.0))
    return body.section.centroid_radius * math.acos(cosang)


def _series(values, lengths) -> float:
    return float(sum(lengths) / sum(l / v for l, v in zip(lengths, values)))


def mean_rotation(*rotations) -> np.ndarray:
    """The rotation nearest (Frobenius) to the mean of ``rotations``: polar factor by SVD."""
    u, _, vt = np.linalg.svd(np.mean(rotations, axis=0))
    r = u @ vt
    if np.linalg.det(r) < 0:
        u[:, -1] *= -1.0
        r = u @ vt
    return r


def joint_params(a: WedgeBody, b: WedgeBody, meniscus, name: str) -> WedgeJoint:
    """The 6×6 parameters of the joint between neighbouring wedges ``a`` and ``b`` (b follows a
    in θ) from the scenario's ``meniscus`` section (:class:`kneeexu.scenario.schema.Meniscus`)."""
    boundary = a.wedge.angle_end
    la, lb = _arc_to_boundary(a, boundary), _arc_to_boundary(b, boundary)
    lengths = (la, lb)
    length = la + lb
    sa, sb = a.section, b.section
    area = _series((sa.area, sb.area), lengths)
    i_r = _series((sa.i_r, sb.i_r), lengths)
    i_z = _series((sa.i_z, sb.i_z), lengths)
    torsion = _series((sa.torsion, sb.torsion), lengths)
    explicit = meniscus.matrix is not None
    if explicit:
        m = meniscus.matrix
        if m.damping_ratio not in (0.0, meniscus.damping_ratio):
            raise InputError("two damping ratios for one meniscus",
                             key=f"knee.menisci.{a.side}.matrix.damping_ratio",
                             expected=f"0 or the meniscus's damping_ratio {meniscus.damping_ratio:g} s",
                             got=m.damping_ratio)
        params = replace(m, damping_ratio=meniscus.damping_ratio, name=name)
    else:
        params = from_tissue_moduli(cross_section_area=area, second_moments=(i_r, i_z),
                                    length=length, E_circ=meniscus.youngs_circumferential,
                                    G=meniscus.shear_modulus, torsion_constant=torsion,
                                    damping_ratio=meniscus.damping_ratio, name=name)
    return WedgeJoint(name, a.name, b.name, length, area, i_r, i_z, torsion, params, explicit)


def joint_bushings(bodies: list[WedgeBody], meniscus) -> list[tuple[BushingSpec, WedgeJoint]]:
    """Bushings between neighbouring wedges (horn to horn), each with its derivation record."""
    out = []
    for a, b in zip(bodies[:-1], bodies[1:]):
        name = f"{a.name}_{b.name.rsplit('_', 1)[-1]}"
        joint = joint_params(a, b, meniscus, name)
        position = 0.5 * (np.asarray(a.spec.position) + np.asarray(b.spec.position))
        rotation = mean_rotation(np.asarray(a.spec.rotation), np.asarray(b.spec.rotation))
        spec = BushingSpec.at_global_frame(name, a.spec, b.spec, position, rotation,
                                           stiffness=joint.stiffness,
                                           damping=damping_matrix(joint.params))
        out.append((spec, joint))
    return out


def nearest_wedge(bodies: list[WedgeBody], point) -> WedgeBody:
    """The wedge whose angular sector (about the meniscus centre and axis) contains ``point``
    [mm, meniscus geometry frame], or the one angularly nearest to it."""
    best, best_gap = None, math.inf
    for body in bodies:
        w = body.wedge
        rel = np.asarray(point, float) - w.centre
        rel = rel - (rel @ w.axial) * w.axial
        angle = math.acos(float(np.clip(rel @ w.radial / np.linalg.norm(rel), -1.0, 1.0)))
        gap = angle - 0.5 * w.span
        if gap < best_gap:
            best, best_gap = body, gap
    return best
