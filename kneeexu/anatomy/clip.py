"""Cut a closed triangle mesh by a plane and cap the cut: the solid's part on one side.

This does what ``trimesh.intersections.slice_mesh_plane(..., cap=True)`` does, without its
optional dependencies (shapely, networkx and a triangulation engine), which kneeexu does not
require. Each cut edge gets one intersection vertex shared by both of its faces, so the result is
closed whenever the input is. Caps are ear-clipped; a cut section with a hole gets a cap over
the outer loop and an oppositely wound one over the hole, which overlap geometrically but leave
volume integrals exact (the cut sections of menisci have no holes).

Unit-free: works in whatever length unit the vertices are in.
"""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError
from .topology import boundary_edges, directed_edges


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def triangulate_polygon(points: np.ndarray) -> np.ndarray:
    """Ear-clip a simple 2-D polygon; (n-2, 3) indices into ``points``, wound like the polygon.

    Robust to collinear runs of vertices. If rounding leaves no valid ear, the flattest vertex
    is clipped anyway, so the result always has the polygon as its boundary.
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n < 3:
        return np.zeros((0, 3), dtype=np.int64)
    area2 = float(_cross2(p, np.roll(p, -1, axis=0)).sum())
    idx = list(range(n)) if area2 >= 0 else list(range(n - 1, -1, -1))
    span = float(np.ptp(p, axis=0).max()) or 1.0
    eps = 1e-12 * span * span
    tris = []
    while len(idx) > 3:
        m = len(idx)
        q = p[idx]
        prev, nxt = np.roll(q, 1, axis=0), np.roll(q, -1, axis=0)
        turn = _cross2(q - prev, nxt - q)
        convex = turn > eps
        chosen = None
        for k in np.flatnonzero(convex):
            # Only non-convex vertices can lie inside a convex corner's triangle.
            others = ~convex
            others[(k - 1) % m] = others[(k + 1) % m] = False
            r = q[others]
            if len(r):
                a, b, c = prev[k], q[k], nxt[k]
                inside = ((_cross2(b - a, r - a) >= -eps) & (_cross2(c - b, r - b) >= -eps)
                          & (_cross2(a - c, r - c) >= -eps))
                if inside.any():
                    continue
            chosen = int(k)
            break
        if chosen is None:
            chosen = int(np.argmin(np.abs(turn)))
        tris.append((idx[(chosen - 1) % m], idx[chosen], idx[(chosen + 1) % m]))
        del idx[chosen]
    tris.append(tuple(idx))
    out = np.asarray(tris, dtype=np.int64)
    return out if area2 >= 0 else out[:, ::-1].copy()


def _loops(edges: np.ndarray) -> list[list[int]]:
    """Chain directed edges (each vertex with equal in- and out-degree) into closed vertex loops."""
    outgoing: dict[int, list[int]] = {}
    for a, b in edges:
        outgoing.setdefault(int(a), []).append(int(b))
    loops = []
    for start in list(outgoing):
        while outgoing.get(start):
            loop, v = [start], outgoing[start].pop()
            while v != start:
                nxt = outgoing.get(v)
                if not nxt:
                    raise GeometryError("cut boundary does not close into loops",
                                        expected="a closed (watertight) mesh to cut")
                loop.append(v)
                v = nxt.pop()
            loops.append(loop)
    return loops


def _plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(normal, u)


def clip_closed(vertices, faces, normal, origin) -> tuple[np.ndarray, np.ndarray]:
    """Keep the part of a closed surface with ``(x - origin)·normal >= 0`` and cap the cut.

    Returns ``(vertices, faces)`` of a closed surface (empty arrays if nothing is kept). Vertices
    within 1e-9 of the mesh size from the plane count as on it; faces lying in the plane are
    dropped and covered by the cap instead.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    o = np.asarray(origin, dtype=np.float64)
    size = float(np.ptp(v, axis=0).max()) if len(v) else 1.0
    d = (v - o) @ n
    d[np.abs(d) <= 1e-9 * max(size, 1e-300)] = 0.0
    s = np.sign(d)[f]  # (F, 3) of -1, 0, +1

    keep_whole = (s >= 0).all(axis=1) & (s > 0).any(axis=1)
    straddle = (s > 0).any(axis=1) & (s < 0).any(axis=1)
    if not keep_whole.any() and not straddle.any():
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)

    # One intersection vertex per crossing edge, computed from its lower-indexed end so that both
    # faces of the edge share it exactly.
    de = directed_edges(f[straddle])
    key = np.sort(de, axis=1)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel().reshape(-1, 3)
    a, b = uniq[:, 0], uniq[:, 1]
    crossing = d[a] * d[b] < 0
    t = np.where(crossing, d[a] / np.where(crossing, d[a] - d[b], 1.0), 0.0)
    new_pts = v[a] + t[:, None] * (v[b] - v[a])
    new_id = np.full(len(uniq), -1, dtype=np.int64)
    new_id[crossing] = len(v) + np.arange(int(crossing.sum()))
    all_v = np.vstack([v, new_pts[crossing]])

    pieces = [f[keep_whole]]
    for face, eids in zip(f[straddle], inv):
        poly = []
        for k in range(3):
            cur, nxt = face[k], face[(k + 1) % 3]
            if d[cur] >= 0:
                poly.append(cur)
            if d[cur] * d[nxt] < 0:
                poly.append(new_id[eids[k]])
        if len(poly) >= 3:
            pieces.append(np.array([[poly[0], poly[i], poly[i + 1]] for i in range(1, len(poly) - 1)]))
    kept = np.vstack(pieces).astype(np.int64)

    u, w = _plane_basis(n)
    caps = []
    for loop in _loops(boundary_edges(kept)):
        # The cap must traverse each cut edge opposite to the kept face that owns it.
        ring = np.asarray(loop[::-1], dtype=np.int64)
        rel = all_v[ring] - o
        if np.abs(rel @ n).max() > 1e-6 * max(size, 1e-300):
            raise GeometryError("an open rim of the mesh lies off the cutting plane",
                                expected="a closed (watertight) mesh to cut")
        tri = triangulate_polygon(np.stack([rel @ u, rel @ w], axis=1))
        caps.append(ring[tri])
    out_f = np.vstack([kept] + caps) if caps else kept
    used, remap = np.unique(out_f, return_inverse=True)
    return all_v[used], remap.reshape(-1, 3)
