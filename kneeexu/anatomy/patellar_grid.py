"""Patellar cartilage cut into square contact elements (the source model's 3 mm × 3 mm grid).

A grid of ``cell`` × ``cell`` squares is laid on a plane fitted to the articulating surface (the
posterior face of the patellar cartilage, the faces whose normals point towards the femur).
Every such triangle goes to the cell containing its centroid's projection. An element's area is
the true area of its triangles (not the nominal cell², which only flat interior cells reach), its
centre the area-weighted centroid and its normal the area-weighted mean normal. Pressure from an
element force is force / ``areas`` (the source divided by 9 mm² for every element).

Units: mm, mm². Default facing direction −x: posterior in OpenSim's patella frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError, InputError
from .cartilage import face_normals

POSTERIOR = (-1.0, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class PatellarGrid:
    """Contact elements, one row per non-empty cell.

    centres [mm] (N, 3); normals (N, 3) unit; areas [mm²] (N,); cells (N, 2) integer cell
    indices (i along ``axes[0]``, j along ``axes[1]``, cell (0, 0) has its corner at
    ``origin``); face_indices: N arrays of surface face indices. ``origin`` [mm], ``plane_normal``
    and ``axes`` (2, 3) define the grid plane; ``cell`` [mm] the cell size.
    """

    centres: np.ndarray
    normals: np.ndarray
    areas: np.ndarray
    cells: np.ndarray
    face_indices: tuple
    origin: np.ndarray
    plane_normal: np.ndarray
    axes: np.ndarray
    cell: float

    def __len__(self) -> int:
        return len(self.areas)

    @property
    def total_area(self) -> float:
        return float(self.areas.sum())


def _unit(v, key: str) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).reshape(3)
    n = np.linalg.norm(v)
    if not (np.isfinite(n) and n > 0):
        raise InputError(f"{key} must be a non-zero 3-vector", key=key, got=v.tolist())
    return v / n


def articulating_faces(surface, facing=POSTERIOR, min_cos: float = 0.0) -> np.ndarray:
    """Face mask: faces whose unit normal has a component above ``min_cos`` along ``facing``."""
    return face_normals(surface) @ _unit(facing, "facing") > min_cos


def _in_plane_axes(tri: np.ndarray, area: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Principal in-plane directions of the faces' area (exact second moments of each triangle,
    so a rectangle gives its sides however it is triangulated); sign fixed for reproducibility."""
    c = tri.mean(axis=1)
    o = np.average(c, axis=0, weights=area)
    # ∫(x−o)(x−o)ᵀ dA over a triangle = A[(c−o)(c−o)ᵀ + Σᵢ(vᵢ−c)(vᵢ−c)ᵀ / 12].
    dc = c - o
    dv = tri - c[:, None, :]
    m = np.einsum("k,ki,kj->ij", area, dc, dc) + np.einsum("k,kai,kaj->ij", area / 12.0, dv, dv)
    P = np.eye(3) - np.outer(normal, normal)
    _, vecs = np.linalg.eigh(P @ m @ P)
    u = vecs[:, 2] - (vecs[:, 2] @ normal) * normal
    u /= np.linalg.norm(u)
    if u[np.argmax(np.abs(u))] < 0:
        u = -u
    return np.stack([u, np.cross(normal, u)])


def patellar_grid(surface, *, cell: float = 3.0, facing=POSTERIOR, min_cos: float = 0.0,
                  plane_normal=None, axes=None, origin=None, min_area: float = 0.0) -> PatellarGrid:
    """Grid the articulating faces of ``surface`` [mm] into ``cell`` × ``cell`` [mm] elements.

    ``facing``/``min_cos`` select the faces (see :func:`articulating_faces`). The grid plane's
    normal defaults to the area-weighted mean normal of those faces, its axes to their principal
    in-plane directions (``axes``: two in-plane directions, the first kept, the second
    re-orthogonalised), its origin to their area-weighted centroid. Elements under ``min_area``
    [mm²] are dropped (default: none).
    """
    if not (np.isfinite(cell) and cell > 0):
        raise InputError("cell size must be positive", key="cell", expected="mm > 0", got=cell)
    if len(surface.faces) == 0:
        raise GeometryError("patellar surface has no faces", expected="a triangle surface")
    fn = face_normals(surface)
    tri = np.asarray(surface.vertices, dtype=np.float64)[np.asarray(surface.faces)]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    centroid = tri.mean(axis=1)
    sel = np.flatnonzero(articulating_faces(surface, facing, min_cos) & (area > 0))
    if len(sel) == 0:
        raise GeometryError("no face of the patellar surface faces the femur",
                            expected=f"faces with normal·{list(facing)} > {min_cos}")
    a, c, nrm = area[sel], centroid[sel], fn[sel]

    if axes is not None:
        ax = np.asarray(axes, dtype=np.float64).reshape(2, 3)
        u = _unit(ax[0], "axes")
        normal = _unit(np.cross(u, ax[1]), "axes")
    else:
        normal = _unit(plane_normal if plane_normal is not None else (a[:, None] * nrm).sum(0),
                       "plane_normal")
    if axes is None:
        grid_axes = _in_plane_axes(tri[sel], a, normal)
    else:
        grid_axes = np.stack([u, np.cross(normal, u)])
    o = (np.asarray(origin, dtype=np.float64).reshape(3) if origin is not None
         else np.average(c, axis=0, weights=a))

    ij = np.floor((c - o) @ grid_axes.T / cell).astype(np.int64)
    cells, inv = np.unique(ij, axis=0, return_inverse=True)
    inv = inv.ravel()
    k = len(cells)
    areas = np.bincount(inv, weights=a, minlength=k)
    centres = np.stack([np.bincount(inv, weights=a * c[:, d], minlength=k) for d in range(3)], 1)
    centres /= areas[:, None]
    nsum = np.stack([np.bincount(inv, weights=a * nrm[:, d], minlength=k) for d in range(3)], 1)
    normals = nsum / np.linalg.norm(nsum, axis=1, keepdims=True)
    order = np.argsort(inv, kind="stable")
    groups = np.split(sel[order], np.cumsum(np.bincount(inv, minlength=k))[:-1])

    keep = areas >= min_area
    return PatellarGrid(centres=centres[keep], normals=normals[keep], areas=areas[keep],
                        cells=cells[keep], face_indices=tuple(g for g, kk in zip(groups, keep) if kk),
                        origin=o, plane_normal=normal, axes=grid_axes, cell=float(cell))
