"""Cartilage from subchondral bone: offset the bone surface by a thickness, close it into a shell.

The real Lenhart 2015 knee has no femoral cartilage mesh, only the femur's subchondral bone
surface (an open patch over the condyles, wound with normals pointing out of the bone). Its
articulating surface is the bone surface moved along its vertex normals by the cartilage
thickness (about 2 mm); the cartilage solid, needed for its mass, lies between the two.

Direction: a closed bone surface is offset outward (an inside-out one is detected by its signed
volume and handled). An open patch has no inside, so it is offset along the normals its winding
gives (counter-clockwise seen from the side the normals point to); call ``mesh.invert()`` first
if they point into the bone. Thickness in mm, ≥ 0, scalar or one value per vertex of the input.
A thickness larger than the surface's concave radius of curvature folds the offset over itself
there; nothing here detects or repairs such folds.
"""

from __future__ import annotations

import numpy as np
import trimesh

from ..errors import GeometryError, InputError
from .mass_properties import volume_integrals
from .topology import boundary_edges, topology


def cone_region(mesh, axis, half_angle_deg: float) -> np.ndarray:
    """Face mask: faces whose normal (outward, for a closed surface) lies within
    ``half_angle_deg`` of ``axis``."""
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.linalg.norm(axis)
    n = face_normals(mesh) * _orientation_sign(mesh)
    return n @ axis >= np.cos(np.radians(half_angle_deg))


def _orientation_sign(mesh) -> float:
    """-1 for a closed, inside-out surface, else +1."""
    if topology(mesh).is_closed and volume_integrals(mesh.vertices, mesh.faces)[0] < 0:
        return -1.0
    return 1.0


def face_normals(mesh) -> np.ndarray:
    """Unit face normals (F, 3) from the geometry and winding (never from normals stored in a file)."""
    tri = np.asarray(mesh.vertices, dtype=np.float64)[np.asarray(mesh.faces)]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)


def vertex_normals(mesh) -> np.ndarray:
    """Unit vertex normals (V, 3): face normals weighted by the face's angle at the vertex, which
    keeps them independent of how finely neighbouring faces are split. Outward for a closed
    surface even if it is wound inside-out."""
    fn = face_normals(mesh) * _orientation_sign(mesh)
    vn = trimesh.geometry.weighted_vertex_normals(
        vertex_count=len(mesh.vertices), faces=np.asarray(mesh.faces), face_normals=fn,
        face_angles=trimesh.triangles.angles(np.asarray(mesh.vertices)[np.asarray(mesh.faces)]))
    return vn


def region_faces(mesh, region=None) -> np.ndarray:
    """Face mask from ``region``: None (all faces), a face mask, or a vertex mask (a face is in
    when all three of its vertices are)."""
    n_f, n_v = len(mesh.faces), len(mesh.vertices)
    if region is None:
        return np.ones(n_f, dtype=bool)
    r = np.asarray(region)
    if r.dtype != bool or r.ndim != 1 or len(r) not in (n_f, n_v):
        raise InputError("region must be a boolean mask over the faces or the vertices",
                         key="region", expected=f"bool array of length {n_f} (faces) or {n_v} "
                         "(vertices)", got=f"{r.dtype} array of shape {r.shape}")
    if n_f == n_v:
        raise InputError("region mask is ambiguous: the mesh has as many faces as vertices",
                         key="region", expected="a mesh where a face mask and a vertex mask differ")
    return r if len(r) == n_f else r[np.asarray(mesh.faces)].all(axis=1)


def _thickness(mesh, thickness) -> np.ndarray:
    t = np.asarray(thickness, dtype=np.float64)
    if t.ndim == 0:
        t = np.full(len(mesh.vertices), float(t))
    if t.shape != (len(mesh.vertices),):
        raise InputError("thickness must be a scalar or one value per vertex", key="thickness",
                         expected=f"a scalar or shape ({len(mesh.vertices)},) in mm",
                         got=f"shape {t.shape}")
    if not (np.isfinite(t).all() and (t >= 0).all()):
        raise InputError("thickness must be finite and non-negative", key="thickness",
                         expected="values >= 0 mm", got=float(np.nanmin(t)))
    return t


def _offset_parts(mesh, thickness, region):
    if len(mesh.faces) == 0:
        raise GeometryError("cannot offset an empty mesh", expected="a surface with triangles")
    t = _thickness(mesh, thickness)
    mask = region_faces(mesh, region)
    if not mask.any():
        raise GeometryError("region selects no faces", key="region",
                            expected="a region containing at least one face")
    faces = np.asarray(mesh.faces, dtype=np.int64)[mask]
    used, local = np.unique(faces, return_inverse=True)
    inner = np.asarray(mesh.vertices, dtype=np.float64)[used]
    outer = inner + t[used, None] * vertex_normals(mesh)[used]
    return inner, outer, local.reshape(-1, 3)


def offset_surface(mesh, thickness, *, region=None) -> trimesh.Trimesh:
    """The articulating surface: the (region of the) bone surface ``mesh`` [mm] moved along its
    vertex normals by ``thickness`` [mm]. Same faces and winding; unused vertices dropped."""
    _, outer, faces = _offset_parts(mesh, thickness, region)
    return trimesh.Trimesh(vertices=outer, faces=faces, process=False)


def cartilage_volume_mesh(bone_surface, thickness, *, region=None,
                          name: str = "cartilage") -> trimesh.Trimesh:
    """Closed, outward-wound solid between the bone surface [mm] and its offset by ``thickness``.

    An open patch (or region) gets side walls stitched between its rim and the offset rim; a
    closed surface gives two nested shells (offset outside, bone inside reversed). Raises
    ``GeometryError`` if the bone surface is non-manifold or inconsistently wound.
    """
    topo = topology(bone_surface)
    if topo.nonmanifold_edges or topo.misoriented_edges:
        raise GeometryError(f"{name}: bone surface cannot be thickened into a solid: "
                            + "; ".join(p for p in topo.problems() if not p.startswith("open")),
                            expected="a manifold, consistently wound surface")
    inner, outer, faces = _offset_parts(bone_surface, thickness, region)
    m = len(inner)
    sign = _orientation_sign(bone_surface)
    wound = faces if sign > 0 else faces[:, ::-1]  # wind so that normals point away from bone
    rim = boundary_edges(wound)
    a, b = rim[:, 0], rim[:, 1]
    walls = np.vstack([np.stack([a, b, b + m], axis=1), np.stack([a, b + m, a + m], axis=1)])
    solid = trimesh.Trimesh(vertices=np.vstack([inner, outer]),
                            faces=np.vstack([wound[:, ::-1], wound + m, walls]), process=False)
    check = topology(solid)
    if not check.is_closed:
        raise GeometryError(f"{name}: thickened shell is not closed: " + "; ".join(check.problems()),
                            expected="a bone surface whose rim is a set of simple loops")
    return solid


# Articular faces sit a cartilage thickness off the bone, facing away from it; the bone-side
# faces lie on the bone (distance ~0) and the rim walls run across the thickness (normal at right
# angles to the bone's). The default knee's thinnest cartilage (its rims) is 0.5 mm.
ARTICULAR_MIN_OFFSET = 0.1  # mm
ARTICULAR_MIN_COSINE = 0.5


def articular_surface(cartilage, bone, *, source: str = "cartilage") -> trimesh.Trimesh:
    """The articulating side of a closed cartilage solid: the open sheet of its faces that lie
    at least ARTICULAR_MIN_OFFSET off ``bone`` and whose outward normal points away from it
    (cosine ≥ ARTICULAR_MIN_COSINE with the direction from the closest bone point).

    Why: the signed distance to a closed shell of thickness t bottoms out at −t/2 mid-shell and
    then shrinks again, so a contact deeper than t/2 would lose force as it pressed harder
    (a snap-through Newton cannot follow). Behind the open articular sheet the depth keeps
    growing into the bone."""
    if not topology(cartilage).is_closed:
        raise GeometryError("articular_surface needs a closed cartilage solid", file=source,
                            expected="a watertight mesh (an open patch already is the surface)")
    centres = np.asarray(cartilage.triangles_center)
    normals = face_normals(cartilage) * _orientation_sign(cartilage)
    closest, dist, _ = trimesh.proximity.closest_point(bone, centres)
    away = np.einsum("ij,ij->i", centres - closest, normals)
    keep = (dist >= ARTICULAR_MIN_OFFSET) & (away >= ARTICULAR_MIN_COSINE * dist)
    if not keep.any():
        raise GeometryError("no cartilage face lies off the bone and faces away from it",
                            file=source, expected="cartilage on the outside of its bone")
    sheet = cartilage.submesh([np.flatnonzero(keep)], append=True, repair=False)
    if _orientation_sign(cartilage) < 0:
        sheet.invert()
    return sheet
