"""Test geometry for the contact tests: grids of points, a spherical cap, an exact sphere SDF."""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from kneeexu.contact.sdf import SignedDistanceField


def rot(rotvec) -> np.ndarray:
    return Rotation.from_rotvec(np.asarray(rotvec, dtype=float)).as_matrix()


def plane_points(half: float, step: float):
    """Points of the square [−half, half]² at z = 0 [mm], normals +z, area step² each."""
    g = np.arange(-half, half + 0.5 * step, step)
    x, y = np.meshgrid(g, g, indexing="ij")
    pts = np.c_[x.ravel(), y.ravel(), np.zeros(x.size)]
    return pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), np.full(len(pts), step * step)


def plane_mesh(half: float, step: float) -> trimesh.Trimesh:
    """Triangulated square at z = 0, normals +z."""
    g = np.arange(-half, half + 0.5 * step, step)
    n = len(g)
    x, y = np.meshgrid(g, g, indexing="ij")
    v = np.c_[x.ravel(), y.ravel(), np.zeros(x.size)]
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    b, c, d = a + n, a + 1, a + n + 1  # b = (i+1, j), c = (i, j+1)
    faces = np.vstack([np.c_[a, b, c], np.c_[b, d, c]])
    return trimesh.Trimesh(v, faces, process=False)


def spherical_cap(radius: float, half: float, step: float) -> trimesh.Trimesh:
    """The bottom of a sphere of ``radius`` centred at (0, 0, radius), over the square
    [−half, half]²: an OPEN surface touching z = 0 at the origin, normals out of the sphere (−z)."""
    m = plane_mesh(half, step)
    v = m.vertices.copy()
    v[:, 2] = radius - np.sqrt(radius ** 2 - v[:, 0] ** 2 - v[:, 1] ** 2)
    return trimesh.Trimesh(v, m.faces[:, ::-1], process=False)


def exact_sphere_sdf(radius: float, spacing: float = 0.5, band: float = 2.0):
    """The exact sphere distance |p| − R sampled on a grid (no mesh faceting): isolates the
    kernel's and the interpolation's errors from the mesh's."""
    lo = -(radius + band + spacing)
    n = int(np.ceil(2 * -lo / spacing)) + 1
    g = lo + spacing * np.arange(n)
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    d = np.clip(np.sqrt(x * x + y * y + z * z) - radius, -band, band)
    return SignedDistanceField(origin=np.full(3, lo), spacing=spacing,
                               values=d.astype(np.float32), band=band)


def wrench(result) -> np.ndarray:
    return np.concatenate([result.force_a, result.torque_a, result.force_b, result.torque_b])
