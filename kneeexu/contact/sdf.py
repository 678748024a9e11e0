"""Signed-distance field (SDF) of one surface on a regular grid, built once and cached on disk.

Units: mm. The field lives in the frame of the body that carries the surface (its mesh
coordinates). Sampling is trilinear; :meth:`SignedDistanceField.query` returns the interpolant and
its exact gradient, which the compiled contact kernel reproduces operation for operation.

Sign convention (one rule for closed and open meshes): d < 0 behind the surface, i.e. against its
face normals. At each grid node the sign is that of (p − c)·n, c the exact closest surface point
and n the angle-weighted pseudo-normal of the feature c lies on (the face normal inside a face,
the mean of the adjacent face normals on an edge, the angle-weighted mean at a vertex). For a
closed, outward-oriented mesh this is exactly "inside negative". For an OPEN surface (a cartilage
articulating patch) it is the side of the surface, except that nodes whose closest point lies on
the open rim are positive: behind the patch but beyond its rim there is nothing to penetrate.
The field therefore drops to zero force across the rim within one grid cell.

Narrow band: node values are exact only within ``band`` of the surface (|d| ≤ band, default
3 mm, far more than any cartilage penetration); every other node holds ±band with the sign of its
nearest band node, so the interpolated gradient vanishes there (no contact force beyond the band).
The interpolant is therefore accurate (to the trilinear error, ~0.01 mm at 0.5 mm spacing) for
|d| < band − √3·spacing (2.1 mm by default). Outside the grid the field is +band.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..errors import GeometryError, InputError
from ..io.mesh import mesh_hash
from ..paths import cache_dir
from . import _distance

FORMAT_VERSION = 1
DEFAULT_SPACING = 0.5  # mm
DEFAULT_MARGIN = 3.0  # mm
DEFAULT_BAND = 3.0  # mm


@dataclass(frozen=True, eq=False)
class SignedDistanceField:
    """Trilinear SDF: node (i, j, k) at ``origin + spacing·(i, j, k)`` [mm] has ``values[i, j, k]``.

    ``band`` [mm]: |values| ≤ band; the field is exact only where |d| < band.
    ``key``: the content hash it is cached under ("" if built without cache).
    ``build_seconds``: wall time of the build, or of the disk load if ``from_cache``.
    """

    origin: np.ndarray
    spacing: float
    values: np.ndarray
    band: float
    key: str = ""
    from_cache: bool = False
    build_seconds: float = field(default=float("nan"), compare=False)

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(self.values.shape)

    @property
    def upper(self) -> np.ndarray:
        """The grid's far corner [mm]."""
        return self.origin + self.spacing * (np.asarray(self.shape) - 1)

    def query(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance [mm] and its gradient [-] at ``points`` (N, 3) in the field's frame.

        Outside the grid: distance +band, gradient 0.
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        d, g, _ = trilinear_numpy(self.values, self.origin, 1.0 / self.spacing, self.band, p)
        return d, g

    def save(self, path) -> None:
        """Write atomically (a concurrent reader sees the old file or the whole new one)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez_compressed(fh, origin=self.origin, spacing=self.spacing,
                                    values=self.values, band=self.band, key=self.key,
                                    version=FORMAT_VERSION)
            os.chmod(tmp, 0o644)  # mkstemp makes it private; the cache is shared like any file
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path) -> "SignedDistanceField":
        t0 = time.perf_counter()
        with np.load(path, allow_pickle=False) as z:
            if int(z["version"]) != FORMAT_VERSION:
                raise InputError("SDF cache file of another format version", file=path,
                                 expected=str(FORMAT_VERSION), got=int(z["version"]))
            fields_ = dict(origin=np.array(z["origin"], dtype=float), spacing=float(z["spacing"]),
                           values=np.ascontiguousarray(z["values"]), band=float(z["band"]),
                           key=str(z["key"]))
        return cls(**fields_, from_cache=True, build_seconds=time.perf_counter() - t0)


def _node_gradient_numpy(v, i, j, k):
    """Central-difference gradients (per grid step) at nodes (i, j, k); one-sided at edges."""
    out = []
    for axis, idx in enumerate((i, j, k)):
        n = v.shape[axis]
        lo, hi = np.maximum(idx - 1, 0), np.minimum(idx + 1, n - 1)
        at = [i, j, k]
        at_hi, at_lo = list(at), list(at)
        at_hi[axis], at_lo[axis] = hi, lo
        out.append((v[tuple(at_hi)].astype(float) - v[tuple(at_lo)].astype(float)) / (hi - lo))
    return np.stack(out, axis=1)


def trilinear_numpy(values, origin, inv_h, band, p, value_gradient=False):
    """Trilinear interpolant at points ``p`` (N, 3): distance (N,), direction (N, 3) [1/mm·mm]
    and second derivatives (N, 6) = (xx, yy, zz, xy, xz, yz) [1/mm]. The direction is the
    trilinear interpolation of the nodes' central-difference gradients: continuous across cells,
    equal to the interpolant's gradient up to O(spacing × curvature); the second derivatives are
    its derivative, symmetrised. Outside the grid: +band, 0, 0. With ``value_gradient`` a
    fourth array: the trilinear interpolant's own gradient (N, 3) [1].
    """
    shape = np.asarray(values.shape)
    f = (p - origin) * inv_h
    inside = np.all((f >= 0.0) & (f <= shape - 1), axis=1)
    idx = np.minimum(np.floor(np.where(inside[:, None], f, 0.0)), shape - 2).astype(np.int64)
    t = np.where(inside[:, None], f - idx, 0.0)
    i, j, k = idx[:, 0], idx[:, 1], idx[:, 2]
    tx, ty, tz = t[:, 0], t[:, 1], t[:, 2]
    v = values
    c000 = v[i, j, k].astype(float)
    c100 = v[i + 1, j, k].astype(float)
    c010 = v[i, j + 1, k].astype(float)
    c110 = v[i + 1, j + 1, k].astype(float)
    c001 = v[i, j, k + 1].astype(float)
    c101 = v[i + 1, j, k + 1].astype(float)
    c011 = v[i, j + 1, k + 1].astype(float)
    c111 = v[i + 1, j + 1, k + 1].astype(float)
    # Same operation order as kernel._trilinear so that both agree to rounding.
    e00 = c100 - c000
    e10 = c110 - c010
    e01 = c101 - c001
    e11 = c111 - c011
    c00 = c000 + tx * e00
    c10 = c010 + tx * e10
    c01 = c001 + tx * e01
    c11 = c011 + tx * e11
    c0 = c00 + ty * (c10 - c00)
    c1 = c01 + ty * (c11 - c01)
    d = c0 + tz * (c1 - c0)
    # The direction is the interpolated nodal gradient (kernel._trilinear says why); its
    # derivative J, symmetrised, stands in for the Hessian.
    g = np.zeros((len(p), 3))
    jac = np.zeros((len(p), 3, 3))
    for a in range(2):
        wx, sx = (tx, 1.0) if a else (1 - tx, -1.0)
        for b in range(2):
            wy, sy = (ty, 1.0) if b else (1 - ty, -1.0)
            for c in range(2):
                wz, sz = (tz, 1.0) if c else (1 - tz, -1.0)
                u = _node_gradient_numpy(v, i + a, j + b, k + c)
                g += (wx * wy * wz)[:, None] * u
                dw = np.stack([sx * wy * wz, wx * sy * wz, wx * wy * sz], axis=1)
                jac += u[:, :, None] * dw[:, None, :]
    g *= inv_h
    sym = 0.5 * (jac + np.swapaxes(jac, 1, 2)) * (inv_h * inv_h)
    hm = np.stack([sym[:, 0, 0], sym[:, 1, 1], sym[:, 2, 2], sym[:, 0, 1], sym[:, 0, 2],
                   sym[:, 1, 2]], axis=1)
    d = np.where(inside, d, band)
    g[~inside] = 0.0
    hm[~inside] = 0.0
    if not value_gradient:
        return d, g, hm
    ex0 = e00 + ty * (e10 - e00)
    ex1 = e01 + ty * (e11 - e01)
    gt = np.stack([ex0 + tz * (ex1 - ex0), (c10 - c00) + tz * ((c11 - c01) - (c10 - c00)),
                   c1 - c0], axis=1) * inv_h
    gt[~inside] = 0.0
    return d, g, hm, gt


def _pseudo_normals(vertices: np.ndarray, faces: np.ndarray):
    """Per face, the pseudo-normals of its 7 features (face, 3 vertices, 3 edges) and whether
    each feature lies on an open boundary."""
    tri = vertices[faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(cross, axis=1)
    fn = np.divide(cross, norm[:, None], out=np.zeros_like(cross), where=norm[:, None] > 0)

    vn = np.zeros_like(vertices)
    for corner in range(3):
        e1 = tri[:, (corner + 1) % 3] - tri[:, corner]
        e2 = tri[:, (corner + 2) % 3] - tri[:, corner]
        cosang = np.einsum("ij,ij->i", e1, e2) / np.maximum(
            np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1), 1e-300)
        angle = np.arccos(np.clip(cosang, -1.0, 1.0))
        np.add.at(vn, faces[:, corner], angle[:, None] * fn)

    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, edge_id, edge_count = np.unique(edges, axis=0, return_inverse=True, return_counts=True)
    edge_id = edge_id.reshape(-1, 3)  # per face: edges (v0 v1), (v1 v2), (v2 v0)
    en = np.zeros((edge_count.size, 3))
    np.add.at(en, edge_id, fn[:, None, :])
    edge_open = edge_count[edge_id] == 1
    vertex_open = np.zeros(len(vertices), dtype=bool)
    vertex_open[faces[:, [0, 1]][edge_open[:, 0]].ravel()] = True
    vertex_open[faces[:, [1, 2]][edge_open[:, 1]].ravel()] = True
    vertex_open[faces[:, [2, 0]][edge_open[:, 2]].ravel()] = True

    table = np.empty((len(faces), 7, 3))
    table[:, _distance.FACE] = fn
    table[:, _distance.V0:_distance.V2 + 1] = vn[faces]
    table[:, _distance.E01:_distance.E20 + 1] = en[edge_id]
    boundary = np.zeros((len(faces), 7), dtype=np.bool_)
    boundary[:, _distance.V0:_distance.V2 + 1] = vertex_open[faces]
    boundary[:, _distance.E01:_distance.E20 + 1] = edge_open
    return table, boundary


def _mesh_arrays(mesh):
    try:
        vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
        faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    except AttributeError:
        raise InputError("not a triangle mesh", expected="a trimesh.Trimesh in mm",
                         got=type(mesh).__name__) from None
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise GeometryError("mesh has no triangles", expected="a non-empty triangle mesh",
                            got=faces.shape)
    if not np.all(np.isfinite(vertices)):
        raise GeometryError("mesh has non-finite vertex coordinates")
    return vertices, faces


def cache_key(mesh, spacing, margin, band) -> str:
    """sha256 of the mesh (:func:`kneeexu.io.mesh.mesh_hash`) and the grid parameters."""
    h = hashlib.sha256()
    h.update(f"kneeexu-sdf-v{FORMAT_VERSION};{mesh_hash(mesh)};".encode())
    h.update(np.array([spacing, margin, band], dtype="<f8").tobytes())
    return h.hexdigest()


def build_sdf(mesh, spacing: float = DEFAULT_SPACING, margin: float = DEFAULT_MARGIN,
              band: float = DEFAULT_BAND, cache: bool = True) -> SignedDistanceField:
    """SDF of ``mesh`` (trimesh.Trimesh, mm, body frame) on a grid of ``spacing`` [mm] covering
    its bounding box grown by ``margin`` [mm], exact within ``band`` [mm] of the surface.

    With ``cache`` the field is read from / written to
    ``cache_dir()/sdf/<sha256 of mesh_hash(mesh), spacing, margin, band>.npz``.
    """
    for name, value in (("spacing", spacing), ("margin", margin), ("band", band)):
        if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
            raise InputError(f"SDF {name} must be a positive length", key=name,
                             expected="a number of mm > 0", got=value)
    if margin < band:
        # The grid's outer nodes must already be clamped, else the field jumps at the grid edge.
        raise InputError("SDF margin smaller than its band", key="margin",
                         expected=f"margin >= band = {band} mm", got=margin)
    vertices, faces = _mesh_arrays(mesh)
    key = cache_key(mesh, spacing, margin, band)
    path = cache_dir() / "sdf" / f"{key}.npz"
    if cache and path.is_file():
        return SignedDistanceField.load(path)

    t0 = time.perf_counter()
    lo = vertices.min(axis=0) - margin
    shape = np.floor((vertices.max(axis=0) + margin - lo) / spacing).astype(np.int64) + 2
    tris = np.ascontiguousarray(vertices[faces])
    table, boundary = _pseudo_normals(vertices, faces)
    best, which = _distance.scatter_nearest(tris, lo, float(spacing), shape, float(band))
    signed = _distance.signed_band_values(tris, table, boundary, lo, float(spacing), best, which)
    in_band = ~np.isnan(signed)
    if not in_band.any():
        raise GeometryError("no grid node lies within the band of the surface",
                            expected=f"spacing ({spacing} mm) below the band ({band} mm)")
    nearest = ndimage.distance_transform_edt(~in_band, return_distances=False,
                                             return_indices=True)
    values = np.where(in_band, signed,
                      band * np.sign(signed[tuple(nearest)] + 0.0))
    # A far node whose nearest band node lies exactly on the surface (d = 0) has no side: call it +.
    values = np.where(~in_band & (values == 0.0), band, values)
    sdf = SignedDistanceField(origin=lo, spacing=float(spacing),
                              values=np.ascontiguousarray(values, dtype=np.float32),
                              band=float(band), key=key if cache else "", from_cache=False,
                              build_seconds=time.perf_counter() - t0)
    if cache:
        sdf.save(path)
    return sdf
