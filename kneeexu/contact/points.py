"""Contact points of a surface mesh: its vertices with normals, areas and region labels.

Units: mm, mm².
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import GeometryError


def vertex_points(mesh):
    """(points (V, 3) [mm], unit normals (V, 3), areas (V,) [mm²], labels (V,)) of ``mesh``.

    Each vertex carries a third of the area of every triangle touching it, so the areas sum to the
    mesh area; its normal is the area-weighted mean of those triangles' normals. Labels number
    the connected pieces of the mesh (largest first) so that, e.g., the medial and lateral
    tibial cartilage become separate contact regions. Vertices in no triangle get area 0 and are
    dropped.
    """
    v = np.asarray(mesh.vertices, dtype=float)
    f = np.asarray(mesh.faces, dtype=np.int64)
    if len(f) == 0:
        raise GeometryError("mesh has no triangles", expected="a triangle mesh")
    cross = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])  # 2·area·normal
    area = np.zeros(len(v))
    normal = np.zeros_like(v)
    for c in range(3):
        np.add.at(area, f[:, c], 0.5 * np.linalg.norm(cross, axis=1) / 3.0)
        np.add.at(normal, f[:, c], cross)
    used = area > 0
    norm = np.linalg.norm(normal, axis=1)
    used &= norm > 0
    rows = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    cols = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(v), len(v)))
    _, comp = connected_components(graph, directed=False)
    # Renumber pieces by size so that labels do not depend on vertex order details.
    sizes = np.bincount(comp[used])
    order = np.argsort(-sizes, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    labels = rank[comp[used]]
    return v[used], normal[used] / norm[used, None], area[used], labels
