"""Cut a meniscus into angular wedges (the source model's 10° parts) with their mass properties.

The wedges are sectors about the meniscus's own centre: the centre of the circle best fitting
its vertices projected on the tibial-plateau plane (perpendicular to the axial direction, by
default +y, superior in OpenSim's frames). Angles θ are measured about the axial direction
(right-handed) from a reference direction in the plane, by default anterior (+x) projected; with
axis +y, θ = 90° is −z (medial for a right knee). Sectors start at one horn, where the largest
angular gap of the C ends (for a closed ring, at the smallest vertex angle θ ≥ 0), so only the
last wedge may be partial; a sliver under ``min_end_deg`` joins its neighbour.

Each wedge is the exact Boolean intersection of the closed meniscus with its sector (two capped
planar cuts, see :mod:`kneeexu.anatomy.clip`), so the wedge masses add up to the meniscus's.
Units: mm, t, t/mm³, angles in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.optimize import least_squares

from ..errors import GeometryError, InputError
from ..units import DENSITY_MENISCUS
from .clip import clip_closed
from .mass_properties import MassProperties, mass_properties, volume_integrals
from .topology import topology

SUPERIOR = (0.0, 1.0, 0.0)
ANTERIOR = (1.0, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class MeniscusWedge:
    """One wedge. ``angle_start``/``angle_end`` [rad]: the part of its sector the meniscus fills
    (``angle_end - angle_start`` is 10° except perhaps for the last wedge). Unit vectors at the
    mid-angle: ``circumferential`` (towards increasing θ), ``radial`` (outward from the centre),
    ``axial``; (radial, circumferential, axial) is right-handed. ``centre`` [mm] is the
    sectioning centre, shared by all wedges of a meniscus."""

    index: int
    angle_start: float
    angle_end: float
    mesh: trimesh.Trimesh
    mass_properties: MassProperties
    circumferential: np.ndarray
    radial: np.ndarray
    axial: np.ndarray
    centre: np.ndarray

    @property
    def mid_angle(self) -> float:
        return 0.5 * (self.angle_start + self.angle_end)

    @property
    def span(self) -> float:
        return self.angle_end - self.angle_start

    def rotation(self) -> np.ndarray:
        """Right-handed rotation, columns (radial, circumferential, axial), local → mesh frame."""
        return np.column_stack([self.radial, self.circumferential, self.axial])


def _unit(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).reshape(3)
    norm = np.linalg.norm(v)
    if not (np.isfinite(norm) and norm > 0):
        raise InputError(f"{what} must be a non-zero 3-vector", key=what, got=v.tolist())
    return v / norm


def plane_basis(axis, reference=ANTERIOR) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(e1, e2, axis): e1 = ``reference`` projected on the plane ⟂ axis, e2 = axis × e1."""
    axis = _unit(axis, "axis")
    ref = np.asarray(reference, dtype=np.float64)
    e1 = ref - (ref @ axis) * axis
    if np.linalg.norm(e1) < 1e-6 * max(np.linalg.norm(ref), 1e-300):
        raise InputError("reference direction is parallel to the axis", key="reference",
                         got=np.asarray(reference).tolist())
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1), axis


def fit_centre(mesh, axis=SUPERIOR) -> tuple[np.ndarray, float]:
    """Centre [mm] and radius [mm] of the circle best fitting the vertices projected on the plane
    ⟂ ``axis`` (least squares on the distance to the circle); the centre sits at the vertices'
    mean height along the axis.

    The geometric fit is used, not the algebraic one alone: for a thick arc covering less than a
    full turn the algebraic fit is biased towards the arc, the geometric one is not.
    """
    e1, e2, ax = plane_basis(axis)
    p = np.asarray(mesh.vertices, dtype=np.float64)
    xy = np.column_stack([p @ e1, p @ e2])
    # Algebraic (Kåsa) start: x² + y² = 2ax + 2by + c is linear in (a, b, c).
    A = np.column_stack([2 * xy, np.ones(len(xy))])
    (a, b, c), *_ = np.linalg.lstsq(A, (xy * xy).sum(axis=1), rcond=None)
    r0 = math.sqrt(max(c + a * a + b * b, 0.0))

    def residual(q):
        return np.linalg.norm(xy - q[:2], axis=1) - q[2]

    def jacobian(q):
        d = xy - q[:2]
        dist = np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-300)
        return np.column_stack([-d / dist, -np.ones(len(d))])

    # Analytic Jacobian: finite differences stall the poorly conditioned short-arc fits at ~1e-6.
    fit = least_squares(residual, x0=[a, b, r0], jac=jacobian, method="lm", xtol=1e-15,
                        ftol=1e-15, gtol=1e-15)
    cx, cy, radius = fit.x
    return cx * e1 + cy * e2 + float((p @ ax).mean()) * ax, float(abs(radius))


def _angular_range(theta: np.ndarray, wedge: float) -> tuple[float, float, bool]:
    """Start and end angle of the material (start at the end of the largest gap), and whether
    the gap is too small to call it a C (then it is treated as a full ring)."""
    t = np.sort(np.mod(theta, 2 * math.pi))
    gaps = np.diff(np.concatenate([t, [t[0] + 2 * math.pi]]))
    k = int(np.argmax(gaps))
    if gaps[k] < wedge:
        return float(t[0]), float(t[0]) + 2 * math.pi, True
    start = float(t[(k + 1) % len(t)])
    end = float(t[k]) + (2 * math.pi if k + 1 < len(t) else 0.0)
    return start, end, False


def section_meniscus(mesh, *, wedge_deg: float = 10.0, density: float = DENSITY_MENISCUS,
                     axis=SUPERIOR, centre=None, reference=ANTERIOR, start_angle=None,
                     min_end_deg: float = 1.0, name: str = "meniscus") -> list[MeniscusWedge]:
    """Cut the closed meniscus ``mesh`` [mm] into ``wedge_deg`` sectors; one wedge per non-empty
    sector, in order of increasing θ.

    ``centre`` [mm] defaults to :func:`fit_centre`; ``axis`` is the axial (superior) direction;
    ``start_angle`` [rad, about ``axis`` from ``reference``] overrides the horn start. ``density``
    in t/mm³ (1100 kg/m³ by default). A piece filling less than ``min_end_deg`` of its sector
    joins the neighbouring wedge (the real lateral meniscus ends 0.04° into a sector); with an
    explicit ``start_angle`` choose it inside the C's gap, as a sliver across the start is kept.
    """
    if not (0 < wedge_deg < 180):
        raise InputError("wedge angle out of range", key="wedge_deg",
                         expected="0 < wedge_deg < 180 (each sector is cut by two planes)",
                         got=wedge_deg)
    if not (0 <= min_end_deg < wedge_deg):
        raise InputError("end-wedge threshold out of range", key="min_end_deg",
                         expected=f"0 <= min_end_deg < wedge_deg ({wedge_deg})", got=min_end_deg)
    topo = topology(mesh)
    if not topo.is_closed:
        raise GeometryError(f"{name} cannot be cut into solid wedges: " + "; ".join(topo.problems()),
                            expected="a closed, manifold, consistently wound meniscus surface")
    e1, e2, ax = plane_basis(axis, reference)
    c = fit_centre(mesh, ax)[0] if centre is None else np.asarray(centre, dtype=np.float64)
    verts = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    rel = verts - c
    theta = np.arctan2(rel @ e2, rel @ e1)
    w = math.radians(wedge_deg)

    if start_angle is None:
        lo, hi, ring = _angular_range(theta, w)
    else:
        lo, ring = float(start_angle), True
        hi = lo + 2 * math.pi
    if not ring:
        count = max(1, math.ceil((hi - lo) / w - 1e-9))
        # Open the outer ends of the first and last sector into the empty gap so that no cut
        # grazes the horn tips; the sectors still partition the material.
        margin = min(0.25 * (2 * math.pi - (hi - lo)), 0.25 * (math.pi - w))
    else:
        count, margin = math.ceil(2 * math.pi / w - 1e-9), 0.0
    sectors = []
    for k in range(count):
        a0 = lo + k * w
        a1 = hi if (k == count - 1 and not ring) else min(lo + (k + 1) * w, lo + 2 * math.pi)
        sectors.append((a0, a1, a0 - (margin if k == 0 else 0.0),
                        a1 + (margin if k == count - 1 else 0.0)))

    def tangent(angle: float) -> np.ndarray:
        return -math.sin(angle) * e1 + math.cos(angle) * e2

    whole_volume = volume_integrals(verts, faces)[0]

    def cut(sector):
        """The sector's piece and the angles it fills, or None if it holds no material."""
        a0, a1, cut0, cut1 = sector
        # {θ ≥ cut0} ∩ {θ ≤ cut1}: two half-spaces bounded by planes through the axis.
        v, f = clip_closed(verts, faces, tangent(cut0), c)
        if len(f):
            v, f = clip_closed(v, f, -tangent(cut1), c)
        if len(f) == 0 or abs(volume_integrals(v, f)[0]) <= 1e-12 * abs(whole_volume):
            return None
        mid = 0.5 * (cut0 + cut1)
        r = v - c
        d = np.mod(np.arctan2(r @ e2, r @ e1) - mid + math.pi, 2 * math.pi) - math.pi
        return (v, f, max(a0, mid + d.min()), min(a1, mid + d.max()))

    pieces = [(sec, res) for sec in sectors if (res := cut(sec)) is not None]
    # A piece filling less than min_end_deg of its sector (a horn tip just crossing a boundary)
    # joins its angular neighbour: a sliver body of almost no mass would only stiffen the model.
    merged = True
    while merged and len(pieces) > 1:
        merged = False
        for i, (sec, res) in enumerate(pieces):
            if res[3] - res[2] >= math.radians(min_end_deg):
                continue
            for j in (i - 1, i + 1):
                if not 0 <= j < len(pieces):
                    continue
                other = pieces[j][0]
                if not (math.isclose(other[1], sec[0]) or math.isclose(other[0], sec[1])):
                    continue
                lo_s, hi_s = (other, sec) if j < i else (sec, other)
                union = (lo_s[0], hi_s[1], lo_s[2], hi_s[3])
                if union[3] - union[2] >= math.pi:
                    continue
                pieces[min(i, j):max(i, j) + 1] = [(union, cut(union))]
                merged = True
                break
            if merged:
                break

    wedges = []
    for (a0, a1, _, _), (v, f, start, end) in pieces:
        piece = trimesh.Trimesh(vertices=v, faces=f, process=False)
        label = f"{name} wedge {len(wedges)} ({math.degrees(start):.0f}°–{math.degrees(end):.0f}°)"
        mp = mass_properties(piece, density, name=label)
        mid = 0.5 * (start + end)
        radial = math.cos(mid) * e1 + math.sin(mid) * e2
        wedges.append(MeniscusWedge(index=len(wedges), angle_start=start, angle_end=end,
                                    mesh=piece, mass_properties=mp,
                                    circumferential=tangent(mid), radial=radial, axial=ax.copy(),
                                    centre=c.copy()))
    return wedges
