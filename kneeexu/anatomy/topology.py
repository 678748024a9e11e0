"""Edge topology of triangle meshes: is it a closed, consistently wound volume, and if not, why.

Everything here is combinatorial (vertex indices only), so it is unit-free. Vertices are expected
to be merged already (``kneeexu.io.mesh.load_mesh`` does that): an STL triangle soup whose
corners were never merged has every edge on the boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def directed_edges(faces: np.ndarray) -> np.ndarray:
    """The (3F, 2) directed edges a→b of every face, in face order (edges of face i at 3i..3i+2)."""
    faces = np.asarray(faces, dtype=np.int64)
    return faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)


def boundary_edges(faces: np.ndarray) -> np.ndarray:
    """Directed edges a→b (as wound in their one face) of edges that belong to one face only."""
    d = directed_edges(faces)
    if len(d) == 0:
        return d
    _, inverse, counts = np.unique(np.sort(d, axis=1), axis=0, return_inverse=True,
                                   return_counts=True)
    return d[counts[inverse.ravel()] == 1]


def _components(n_nodes: int, pairs: np.ndarray) -> tuple[int, np.ndarray]:
    if n_nodes == 0:
        return 0, np.zeros(0, dtype=np.int64)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n_nodes, n_nodes))
    return connected_components(graph, directed=False)


def _count(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


@dataclass(frozen=True)
class Topology:
    """Edge counts of a triangle mesh.

    ``boundary_edges``: edges used by one face (holes, open rims). ``nonmanifold_edges``: edges
    used by more than two faces. ``misoriented_edges``: edges of two faces that traverse them in
    the same direction (neighbouring faces wound oppositely). ``boundary_loops``: connected chains
    of boundary edges. ``components``: face-connected pieces.
    """

    faces: int
    boundary_edges: int
    nonmanifold_edges: int
    misoriented_edges: int
    boundary_loops: int
    components: int

    @property
    def is_closed(self) -> bool:
        """True for a watertight, manifold, consistently wound surface (it can bound a volume)."""
        return (self.faces > 0 and self.boundary_edges == 0 and self.nonmanifold_edges == 0
                and self.misoriented_edges == 0)

    def problems(self) -> list[str]:
        """Why this mesh cannot bound a volume, one short phrase per reason (empty if it can)."""
        out = []
        if self.faces == 0:
            out.append("empty: no faces")
        if self.boundary_edges:
            out.append(f"open: {_count(self.boundary_edges, 'boundary edge')} in "
                       f"{_count(self.boundary_loops, 'loop')}")
        if self.nonmanifold_edges:
            out.append(f"non-manifold: {_count(self.nonmanifold_edges, 'edge')} shared by more "
                       "than two faces")
        if self.misoriented_edges:
            out.append(f"inconsistent winding: {_count(self.misoriented_edges, 'edge')} traversed "
                       "in the same direction by both of their faces")
        return out

    def describe(self) -> str:
        """One line for reports, e.g. ``'open: 443 boundary edges in 1 loop; 1 component'``."""
        comps = _count(self.components, "component")
        return "; ".join((["closed"] if self.is_closed else self.problems()) + [comps])


def topology(mesh) -> Topology:
    """Count boundary, non-manifold and misoriented edges, boundary loops and components."""
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if len(faces) == 0:
        return Topology(0, 0, 0, 0, 0, 0)
    d = directed_edges(faces)
    und, inverse, counts = np.unique(np.sort(d, axis=1), axis=0, return_inverse=True,
                                     return_counts=True)
    inverse = inverse.ravel()
    n_boundary = int((counts == 1).sum())
    n_nonmanifold = int((counts > 2).sum())
    # A manifold edge is wound consistently iff its two faces traverse it in opposite directions,
    # i.e. the directed edge a→b occurs once; a repeated directed edge flags a flipped neighbour.
    _, dinv, dcounts = np.unique(d, axis=0, return_inverse=True, return_counts=True)
    repeated = dcounts[dinv.ravel()] > 1
    n_misoriented = int(np.unique(inverse[repeated & (counts[inverse] == 2)]).size)

    bnd = und[counts == 1]
    if len(bnd):
        verts, local = np.unique(bnd, return_inverse=True)
        n_loops, _ = _components(len(verts), local.reshape(-1, 2))
    else:
        n_loops = 0

    # Faces are connected through shared edges: link each face to its edge ids.
    n_faces = len(faces)
    face_of_edge = np.repeat(np.arange(n_faces), 3)
    pairs = np.stack([face_of_edge, n_faces + inverse], axis=1)
    _, labels = _components(n_faces + len(und), pairs)
    n_components = int(np.unique(labels[:n_faces]).size)
    return Topology(n_faces, n_boundary, n_nonmanifold, n_misoriented, int(n_loops), n_components)
