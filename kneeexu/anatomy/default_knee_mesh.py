"""Mesh primitives for the generated default knee: closed shells from grids, implicit surfaces.

Private helper of :mod:`kneeexu.anatomy.default_knee`. Everything is pure numpy and
deterministic (no random numbers, no hash-ordered containers), so the same code writes the same
bytes. Lengths are in mm.

- :func:`grid_shell` closes a thin sheet given as two node grids (outer and inner surface) into a
  watertight triangle mesh with side walls — cartilage layers, menisci, the patella.
- :func:`surface_nets` meshes the zero level set of an implicit function (negative inside) on a
  regular grid — the bones.
- :func:`polygon_sdf` and the smooth min/max give the implicit shapes their building blocks.
"""

from __future__ import annotations

import struct

import numpy as np

# --------------------------------------------------------------------------- implicit blocks


def smoothstep(edge0: float, edge1: float, x):
    """C1 ramp from 0 at ``edge0`` to 1 at ``edge1`` (either order)."""
    t = np.clip((np.asarray(x, dtype=float) - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def smin(a, b, k: float):
    """Polynomial smooth minimum (union of implicit solids) with blend radius ``k`` in mm."""
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - h * h * k * 0.25


def smax(a, b, k: float):
    """Polynomial smooth maximum (intersection) with blend radius ``k`` in mm."""
    return -smin(-a, -b, k)


def ellipsoid_sdf(p: np.ndarray, centre, radii) -> np.ndarray:
    """Approximate signed distance (mm) of points ``p`` (..., 3) to an axis-aligned ellipsoid.

    The first-order form ``k0 (k0 - 1) / k1`` is exact on the surface and has unit gradient there,
    which is what the smooth unions need.
    """
    q = (p - np.asarray(centre, dtype=float)) / np.asarray(radii, dtype=float)
    k0 = np.linalg.norm(q, axis=-1)
    k1 = np.linalg.norm(q / np.asarray(radii, dtype=float), axis=-1)
    return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)


def ellipse_sdf(u, v, cu: float, cv: float, au: float, av: float):
    """Approximate signed distance (mm) in a plane to an ellipse with semi-axes ``au``, ``av``."""
    qu, qv = (np.asarray(u) - cu) / au, (np.asarray(v) - cv) / av
    k0 = np.sqrt(qu * qu + qv * qv)
    k1 = np.sqrt((qu / au) ** 2 + (qv / av) ** 2)
    return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)


def polygon_sdf(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Exact signed distance (negative inside) of 2-D points ``pts`` (N, 2) to a closed polygon.

    ``poly`` (M, 2) lists the vertices once (the closing edge is implied). Sign by the even-odd
    rule, so the winding direction does not matter.
    """
    a = np.asarray(poly, dtype=float)
    e = np.roll(a, -1, axis=0) - a
    with np.errstate(divide="ignore"):
        slope = np.where(e[:, 1] != 0.0, e[:, 0] / e[:, 1], 0.0)
    # Few points: one (N, M) pass; many points: loop over the edges on long point arrays.
    if len(pts) <= 64 * len(a):
        px, py = pts[:, 0:1], pts[:, 1:2]
        w0, w1 = px - a[:, 0], py - a[:, 1]
        t = np.clip((w0 * e[:, 0] + w1 * e[:, 1]) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
        d2 = ((w0 - t * e[:, 0]) ** 2 + (w1 - t * e[:, 1]) ** 2).min(axis=1)
        crosses = (a[:, 1] > py) != (a[:, 1] + e[:, 1] > py)
        inside = np.count_nonzero(crosses & (px < a[:, 0] + w1 * slope), axis=1) % 2 == 1
    else:
        px, py = pts[:, 0], pts[:, 1]
        d2 = np.full(len(pts), np.inf)
        inside = np.zeros(len(pts), dtype=bool)
        for ak, ek, sk in zip(a, e, slope):
            w0, w1 = px - ak[0], py - ak[1]
            t = np.clip((w0 * ek[0] + w1 * ek[1]) / (ek @ ek), 0.0, 1.0)
            np.minimum(d2, (w0 - t * ek[0]) ** 2 + (w1 - t * ek[1]) ** 2, out=d2)
            inside ^= ((ak[1] > py) != (ak[1] + ek[1] > py)) & (px < ak[0] + w1 * sk)
    d = np.sqrt(d2)
    return np.where(inside, -d, d)


def arc(centre, radius: float, a0_deg: float, a1_deg: float, step_deg: float = 2.0) -> np.ndarray:
    """Points of a circular arc from angle ``a0`` to ``a1`` (degrees, either direction), in mm."""
    n = max(2, int(np.ceil(abs(a1_deg - a0_deg) / step_deg)) + 1)
    a = np.radians(np.linspace(a0_deg, a1_deg, n))
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])


# --------------------------------------------------------------------------- closed grid shells


def _split_cells(p: np.ndarray) -> np.ndarray:
    """Per cell of a node grid (nu+1, nv+1, 3): True to split along the a–c diagonal.

    Picks the diagonal whose two triangles have the larger smallest angle, so the squeezed cells
    of the disc mappings and of tapering rows stay well shaped.
    """
    a, b, c, d = p[:-1, :-1], p[1:, :-1], p[1:, 1:], p[:-1, 1:]

    def min_angle(x, y, z):
        def ang(o, q, r):
            u, w = q - o, r - o
            norms = np.linalg.norm(u, axis=-1) * np.linalg.norm(w, axis=-1)
            cos = np.sum(u * w, -1) / np.maximum(norms, 1e-12)
            return np.arccos(np.clip(cos, -1.0, 1.0))
        return np.minimum(np.minimum(ang(x, y, z), ang(y, z, x)), ang(z, x, y))

    ac = np.minimum(min_angle(a, b, c), min_angle(a, c, d))
    bd = np.minimum(min_angle(a, b, d), min_angle(b, c, d))
    return ac >= bd - 1e-9


def grid_shell(outer: np.ndarray, inner: np.ndarray, cell_mask: np.ndarray | None = None):
    """Close two node grids (nu+1, nv+1, 3) into one watertight, outward-oriented mesh.

    ``outer`` and ``inner`` are the two faces of a sheet (same topology); ``cell_mask`` (nu, nv)
    selects the cells that exist (default all). Side walls join the two faces along every boundary
    edge of the selected cells. The mask must not contain cells touching only at a corner.
    Returns ``(vertices (V, 3), faces (F, 3))``.
    """
    nu, nv = outer.shape[0] - 1, outer.shape[1] - 1
    mask = np.ones((nu, nv), dtype=bool) if cell_mask is None else np.asarray(cell_mask, dtype=bool)
    used = np.zeros((nu + 1, nv + 1), dtype=bool)
    for di in (0, 1):
        for dj in (0, 1):
            used[di:nu + di, dj:nv + dj] |= mask
    n_used = int(used.sum())
    index = np.full((nu + 1, nv + 1), -1, dtype=np.int64)
    index[used] = np.arange(n_used)
    verts = np.concatenate([outer[used], inner[used]])
    o, i_ = index, index + n_used

    ci, cj = np.nonzero(mask)
    split = _split_cells(outer)[ci, cj]
    a, b, c, d = o[ci, cj], o[ci + 1, cj], o[ci + 1, cj + 1], o[ci, cj + 1]
    tri_ac = np.stack([np.column_stack([a, b, c]), np.column_stack([a, c, d])], axis=1)
    tri_bd = np.stack([np.column_stack([a, b, d]), np.column_stack([b, c, d])], axis=1)
    top = np.where(split[:, None, None], tri_ac, tri_bd).reshape(-1, 3)
    bottom = (top + n_used)[:, ::-1]

    walls = [_walls(mask, o, i_)]
    faces = np.concatenate([top, bottom] + walls)
    verts, faces = _orient_outward(verts, faces)
    return verts, faces


def _walls(mask: np.ndarray, o: np.ndarray, i_: np.ndarray) -> np.ndarray:
    """Wall quads along the boundary edges of the selected cells, oriented like the top faces."""
    nu, nv = mask.shape
    padded = np.zeros((nu + 2, nv + 2), dtype=bool)
    padded[1:-1, 1:-1] = mask
    quads = []
    # Each cell's loop a(i,j) -> b(i+1,j) -> c(i+1,j+1) -> d(i,j+1); a boundary edge p->q of the
    # top face gets the wall (q, p, p', q') so that it runs opposite to the top and inner faces.
    edges = [
        ((0, -1), (0, 0), (1, 0)),   # edge a->b, neighbour below in j
        ((1, 0), (1, 0), (1, 1)),    # edge b->c, neighbour right in i
        ((0, 1), (1, 1), (0, 1)),    # edge c->d, neighbour above in j
        ((-1, 0), (0, 1), (0, 0)),   # edge d->a, neighbour left in i
    ]
    ci, cj = np.nonzero(mask)
    for (ni, nj), (pi, pj), (qi, qj) in edges:
        open_ = ~padded[ci + 1 + ni, cj + 1 + nj]
        ei, ej = ci[open_], cj[open_]
        p, q = o[ei + pi, ej + pj], o[ei + qi, ej + qj]
        pp, qq = i_[ei + pi, ej + pj], i_[ei + qi, ej + qj]
        quads.append(np.column_stack([q, p, pp]))
        quads.append(np.column_stack([q, pp, qq]))
    return np.concatenate(quads) if quads else np.zeros((0, 3), dtype=np.int64)


def signed_volume(verts: np.ndarray, faces: np.ndarray) -> float:
    """Volume (mm³) enclosed by a closed triangle mesh; negative if its faces point inward."""
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    return float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) / 6.0)


def _orient_outward(verts: np.ndarray, faces: np.ndarray):
    if signed_volume(verts, faces) < 0.0:
        faces = faces[:, ::-1]
    return verts, np.ascontiguousarray(faces)


# --------------------------------------------------------------------------- surface nets


def surface_nets(fn, lo, hi, h: float, phase: float = 0.381966):
    """Mesh the zero level set of ``fn`` (negative inside, mm) on a regular grid of spacing ``h``.

    ``fn`` maps points (N, 3) to values (N,). The solid must stay strictly inside the box
    ``[lo, hi]``. Naive surface nets: one vertex per sign-changing cell at the mean of its edge
    crossings, one quad per sign-changing grid edge; a closed solid gives a closed mesh.
    The grid is shifted by ``phase * h`` so that its nodes miss the round numbers the shapes are
    built from (a surface through a node gives two cells the same vertex).
    Returns ``(vertices, faces)`` with outward faces.
    """
    axes = [np.arange(lo[k] + phase * h, hi[k] + 0.5 * h, h) for k in range(3)]
    gx, gy, gz = np.meshgrid(*axes, indexing="ij")
    f = fn(np.stack([gx, gy, gz], axis=-1).reshape(-1, 3)).reshape(gx.shape)
    if np.any(f[[0, -1], :, :] <= 0) or np.any(f[:, [0, -1], :] <= 0) or np.any(f[:, :, [0, -1]] <= 0):
        raise ValueError("surface_nets: the solid touches the sampling box")
    f = np.where(f == 0.0, 1e-9, f)
    shape = np.array(f.shape)
    cell_shape = tuple(shape - 1)
    acc = np.zeros(cell_shape + (3,))
    cnt = np.zeros(cell_shape)
    corners = [(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    origin = np.array([axes[0][0], axes[1][0], axes[2][0]])
    for c0 in corners:
        for axis in range(3):
            if c0[axis] == 1:
                continue
            c1 = list(c0)
            c1[axis] = 1
            f0 = _corner(f, c0, cell_shape)
            f1 = _corner(f, tuple(c1), cell_shape)
            cross = (f0 < 0) != (f1 < 0)
            t = np.where(cross, f0 / np.where(cross, f0 - f1, 1.0), 0.0)
            pos = np.array(c0, dtype=float)[None, None, None, :] + 0.0
            pos = np.broadcast_to(pos, cell_shape + (3,)).copy()
            pos[..., axis] += t
            acc += np.where(cross[..., None], pos, 0.0)
            cnt += cross
    active = cnt > 0
    cell_index = np.full(cell_shape, -1, dtype=np.int64)
    cell_index[active] = np.arange(int(active.sum()))
    ii, jj, kk = np.nonzero(active)
    local = acc[active] / cnt[active][:, None]
    verts = origin + h * (np.column_stack([ii, jj, kk]) + local)
    faces = np.concatenate([_edge_quads(f, cell_index, axis) for axis in range(3)])
    return _orient_outward(verts, faces)


def _corner(f: np.ndarray, c, cell_shape):
    return f[c[0]:c[0] + cell_shape[0], c[1]:c[1] + cell_shape[1], c[2]:c[2] + cell_shape[2]]


def _edge_quads(f: np.ndarray, cell_index: np.ndarray, axis: int) -> np.ndarray:
    """Two triangles per sign-changing grid edge along ``axis`` joining its four cells."""
    u, v = [(1, 2), (2, 0), (0, 1)][axis]  # (u, v, axis) right-handed
    n = f.shape
    sl0 = [slice(None)] * 3
    sl1 = [slice(None)] * 3
    sl0[axis] = slice(0, n[axis] - 1)
    sl1[axis] = slice(1, n[axis])
    for d in (u, v):  # edges on the box faces have fewer than four cells; the solid avoids them
        sl0[d] = slice(1, n[d] - 1)
        sl1[d] = slice(1, n[d] - 1)
    f0, f1 = f[tuple(sl0)], f[tuple(sl1)]
    cross = (f0 < 0) != (f1 < 0)
    idx = np.array(np.nonzero(cross))  # indices into the sliced arrays
    base = idx.copy()
    base[u] += 1
    base[v] += 1  # back to full-grid node indices along u and v
    inside_low = f0[cross] < 0

    def cell(du, dv):
        c = base.copy()
        c[u] += du
        c[v] += dv
        return cell_index[c[0], c[1], c[2]]

    q0, q1, q2, q3 = cell(-1, -1), cell(0, -1), cell(0, 0), cell(-1, 0)
    # Inside at the low end: the outward normal is +axis and (u, v, axis) is right-handed, so the
    # loop -u-v -> +u-v -> +u+v -> -u+v runs counter-clockwise seen from outside.
    t1 = np.column_stack([q0, q1, q2])
    t2 = np.column_stack([q0, q2, q3])
    flip = ~inside_low
    t1[flip] = t1[flip][:, ::-1]
    t2[flip] = t2[flip][:, ::-1]
    return np.concatenate([t1, t2])


# --------------------------------------------------------------------------- output


def stl_bytes(verts: np.ndarray, faces: np.ndarray, name: str) -> bytes:
    """Binary STL of a mesh in mm, byte-for-byte reproducible (fixed header, float32 values)."""
    header = f"kneeexu default knee: {name} [mm]".encode("ascii")[:80].ljust(80, b" ")
    tri = verts[faces].astype(np.float64)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    rec = np.zeros(len(faces), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["n"] = n
    rec["v"] = tri
    return header + struct.pack("<I", len(faces)) + rec.tobytes()
