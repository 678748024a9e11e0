"""Mass, centre of mass and inertia of a homogeneous closed triangle mesh.

Units: mesh in mm, density in t/mm³, so mass in t, COM in mm, inertia in t·mm², volume in mm³.

The integrals come from the divergence theorem (a signed tetrahedron from a reference point to
every face), which is exact for the polyhedron. That is only meaningful for a closed,
consistently wound surface, so anything else is refused with a ``GeometryError`` saying what is
wrong. An inside-out closed mesh (all faces wound inward, negative signed volume) is accepted:
reversing every face negates every integral together, so the magnitudes are those of the solid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError, InputError
from .topology import topology


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class MassProperties:
    """Rigid-body properties of a solid.

    mass [t]; com [mm], shape (3,); inertia [t·mm²], (3, 3), about the COM, axes of the mesh
    frame; volume [mm³]. Arrays are read-only.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray
    volume: float
    name: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "com", _frozen(self.com))
        object.__setattr__(self, "inertia", _frozen(self.inertia))

    @property
    def density(self) -> float:
        """Mean density [t/mm³]."""
        return self.mass / self.volume

    def principal(self) -> tuple[np.ndarray, np.ndarray]:
        """Principal moments [t·mm²] (ascending) and axes (columns, right-handed)."""
        w, v = np.linalg.eigh(self.inertia)
        if np.linalg.det(v) < 0:
            v[:, 2] *= -1.0
        return w, v

    def inertia_about(self, point) -> np.ndarray:
        """Inertia [t·mm²] about ``point`` [mm] (parallel-axis theorem), mesh-frame axes."""
        d = self.com - np.asarray(point, dtype=np.float64)
        return self.inertia + self.mass * (d @ d * np.eye(3) - np.outer(d, d))


def volume_integrals(vertices: np.ndarray, faces: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Signed ∫dV [mm³], ∫x dV [mm⁴] (3,), ∫x xᵀ dV [mm⁵] (3, 3) of a closed oriented surface.

    No topology check: callers that need a meaningful solid check first.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    # Integrate about a point near the mesh so that far-from-origin meshes keep their precision.
    ref = v.mean(axis=0) if len(v) else np.zeros(3)
    a, b, c = (v[f[:, k]] - ref for k in range(3))
    vol6 = np.einsum("ij,ij->i", a, np.cross(b, c))  # 6 × signed volume of tetra (ref, a, b, c)
    vol = vol6 / 6.0
    s = a + b + c
    first = (vol[:, None] * s / 4.0).sum(axis=0)
    # Tetrahedron with one vertex at the origin: ∫xxᵀ = V/20 (Σ p pᵀ + s sᵀ) over its corners.
    second = np.einsum("i,ij,ik->jk", vol / 20.0, a, a) + np.einsum("i,ij,ik->jk", vol / 20.0, b, b)
    second += np.einsum("i,ij,ik->jk", vol / 20.0, c, c) + np.einsum("i,ij,ik->jk", vol / 20.0, s, s)
    total = float(vol.sum())
    # Shift the moments back to the mesh origin.
    first_o = first + total * ref
    second_o = second + np.outer(first, ref) + np.outer(ref, first) + total * np.outer(ref, ref)
    return total, first_o, second_o


def mass_properties(mesh, density: float, *, name: str | None = None) -> MassProperties:
    """Mass properties of a homogeneous solid bounded by the closed mesh ``mesh`` [mm].

    ``density`` in t/mm³ (e.g. ``kneeexu.units.DENSITY_BONE``). ``name`` labels error messages and
    the result. Raises ``GeometryError`` if the mesh is open, non-manifold, inconsistently wound
    or of zero volume; ``InputError`` for a non-positive density.
    """
    label = name or getattr(mesh, "metadata", {}).get("source_file") or "mesh"
    if not (np.isfinite(density) and density > 0):
        raise InputError(f"{label}: density must be positive", key="density",
                         expected="a density in t/mm³ > 0", got=density)
    topo = topology(mesh)
    if not topo.is_closed:
        raise GeometryError(f"{label} does not bound a volume: " + "; ".join(topo.problems()),
                            expected="a closed, manifold, consistently wound surface")
    vol, first, second = volume_integrals(mesh.vertices, mesh.faces)
    scale = float(np.ptp(np.asarray(mesh.vertices), axis=0).max()) ** 3
    if not abs(vol) > 1e-12 * scale:
        raise GeometryError(f"{label} encloses no volume (signed volume {vol:.3g} mm³)",
                            expected="a solid of positive volume")
    if vol < 0:  # inside-out: see module docstring
        vol, first, second = -vol, -first, -second
    com = first / vol
    cov = second - vol * np.outer(com, com)  # ∫(x-c)(x-c)ᵀ dV
    inertia = density * (np.trace(cov) * np.eye(3) - cov)
    inertia = 0.5 * (inertia + inertia.T)
    return MassProperties(mass=float(density * vol), com=com, inertia=inertia, volume=float(vol),
                          name=name)
