"""Compiled exact point-to-triangle-mesh distances on a grid narrow band (SDF construction).

Units: mm throughout (whatever the mesh is in; the SDF builder passes mm).

The builder scatters each triangle over the grid nodes inside its bounding box grown by the band,
so every node within ``band`` of the surface ends up with its exact nearest triangle. That costs
~(edge + 2·band)³/h³ point–triangle tests per triangle. Measured on the femoral articulating
surface (19k triangles, 0.5 mm, band 3 mm): 1.7 s for the whole build, where trimesh's
``closest_point`` took 15.4 s for its 408k band nodes alone. trimesh stays the reference the
tests compare against.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Closest-feature codes of _closest_on_triangle: 0 = face interior, 1..3 = vertex 0..2,
# 4..6 = edge (v0 v1), (v1 v2), (v2 v0). They index the per-face pseudo-normal table.
FACE, V0, V1, V2, E01, E12, E20 = range(7)


@njit(cache=True, fastmath=False)
def _closest_on_triangle(px, py, pz, a, b, c):
    """Closest point of triangle (a, b, c) to p and its feature code (Ericson, RTCD §5.1.5)."""
    abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    acx, acy, acz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    apx, apy, apz = px - a[0], py - a[1], pz - a[2]
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return a[0], a[1], a[2], V0
    bpx, bpy, bpz = px - b[0], py - b[1], pz - b[2]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return b[0], b[1], b[2], V1
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return a[0] + v * abx, a[1] + v * aby, a[2] + v * abz, E01
    cpx, cpy, cpz = px - c[0], py - c[1], pz - c[2]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return c[0], c[1], c[2], V2
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return a[0] + w * acx, a[1] + w * acy, a[2] + w * acz, E20
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return (b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]),
                b[2] + w * (c[2] - b[2]), E12)
    denom = va + vb + vc
    if denom == 0.0:  # degenerate (zero-area) triangle: fall back to its first vertex
        return a[0], a[1], a[2], V0
    v = vb / denom
    w = vc / denom
    return (a[0] + abx * v + acx * w, a[1] + aby * v + acy * w,
            a[2] + abz * v + acz * w, FACE)


@njit(cache=True, fastmath=False)
def scatter_nearest(tris, origin, spacing, shape, band):
    """Squared distance to, and index of, the nearest triangle for every node within ``band``.

    ``tris`` (F, 3, 3) triangle corners [mm]; nodes at ``origin + spacing·(i, j, k)``. Nodes
    farther than ``band`` from every triangle keep ``inf`` and index −1.
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
    best = np.full((nx, ny, nz), np.inf)
    which = np.full((nx, ny, nz), -1, dtype=np.int32)
    band2 = band * band
    for f in range(tris.shape[0]):
        a, b, c = tris[f, 0], tris[f, 1], tris[f, 2]
        lo = np.empty(3, dtype=np.int64)
        hi = np.empty(3, dtype=np.int64)
        for ax in range(3):
            mn = min(a[ax], b[ax], c[ax]) - band
            mx = max(a[ax], b[ax], c[ax]) + band
            lo[ax] = max(0, int(np.ceil((mn - origin[ax]) / spacing)))
            hi[ax] = min(shape[ax] - 1, int(np.floor((mx - origin[ax]) / spacing)))
        # Plane of the triangle: nodes farther than the band from it cannot be in the band.
        ux, uy, uz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        wx, wy, wz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
        nxv, nyv, nzv = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx
        nn = np.sqrt(nxv * nxv + nyv * nyv + nzv * nzv)
        if nn > 0.0:
            nxv, nyv, nzv = nxv / nn, nyv / nn, nzv / nn
        for i in range(lo[0], hi[0] + 1):
            px = origin[0] + spacing * i
            for j in range(lo[1], hi[1] + 1):
                py = origin[1] + spacing * j
                for k in range(lo[2], hi[2] + 1):
                    pz = origin[2] + spacing * k
                    if nn > 0.0:
                        h = (px - a[0]) * nxv + (py - a[1]) * nyv + (pz - a[2]) * nzv
                        if h * h > band2 or h * h >= best[i, j, k]:
                            continue
                    qx, qy, qz, _ = _closest_on_triangle(px, py, pz, a, b, c)
                    d2 = (px - qx) ** 2 + (py - qy) ** 2 + (pz - qz) ** 2
                    if d2 <= band2 and d2 < best[i, j, k]:
                        best[i, j, k] = d2
                        which[i, j, k] = f
    return best, which


@njit(cache=True, fastmath=False)
def signed_band_values(tris, pseudo_normals, on_boundary, origin, spacing, best, which):
    """Signed distance at every band node (NaN elsewhere) from its nearest triangle.

    Sign: that of (p − closest)·n with n the angle-weighted pseudo-normal of the closest feature
    (face, edge or vertex; Bærentzen & Aanæs 2005), which is exact for closed, consistently
    oriented meshes. If the closest feature lies on an open boundary (rim) the node is outside
    (+): behind an open patch but beyond its rim there is no material to penetrate.
    """
    nx, ny, nz = best.shape
    out = np.full((nx, ny, nz), np.nan)
    for i in range(nx):
        px = origin[0] + spacing * i
        for j in range(ny):
            py = origin[1] + spacing * j
            for k in range(nz):
                f = which[i, j, k]
                if f < 0:
                    continue
                pz = origin[2] + spacing * k
                qx, qy, qz, feat = _closest_on_triangle(
                    px, py, pz, tris[f, 0], tris[f, 1], tris[f, 2])
                dist = np.sqrt(best[i, j, k])
                if on_boundary[f, feat]:
                    out[i, j, k] = dist
                    continue
                nrm = pseudo_normals[f, feat]
                s = (px - qx) * nrm[0] + (py - qy) * nrm[1] + (pz - qz) * nrm[2]
                out[i, j, k] = dist if s >= 0.0 else -dist
    return out
