"""Solid homogeneous ellipsoids: the source's shape for every body segment.

Units: semi-axes in mm, density in t/mm³, so volume mm³, mass t, inertia t·mm² (about the
centre, principal axes along the semi-axes). Closed forms: V = 4/3·π·a·b·c and
I_a = m·(b² + c²)/5 (and cyclic).

:func:`from_gyration` inverts them: the ellipsoid whose inertia per unit mass equals given radii
of gyration (k_a² = (b² + c²)/5 ...), so a segment's ellipsoid carries the regression's inertia.
:func:`slab` cuts an ellipsoid across its first axis, for the two-part foot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Ellipsoid:
    """Semi-axes [mm] along the segment frame's axes (x anterior, y long axis, z lateral
    for an upright segment)."""

    semi_axes: tuple[float, float, float]

    def __post_init__(self):
        a = np.asarray(self.semi_axes, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise InputError("an ellipsoid needs three positive semi-axes", expected="mm > 0",
                             got=self.semi_axes)
        object.__setattr__(self, "semi_axes", tuple(float(x) for x in a))

    @property
    def volume(self) -> float:
        a, b, c = self.semi_axes
        return 4.0 / 3.0 * np.pi * a * b * c

    def inertia(self, mass: float) -> np.ndarray:
        """Principal inertia tensor [t·mm²] of a uniform solid of ``mass`` [t]."""
        a2 = np.square(self.semi_axes)
        return np.diag([a2[1] + a2[2], a2[0] + a2[2], a2[0] + a2[1]]) * mass / 5.0


def from_gyration(radii) -> Ellipsoid:
    """The ellipsoid whose radii of gyration about its axes are ``radii`` [mm].

    a² = 5/2·(k_b² + k_c² − k_a²) and cyclic; radii that break the triangle inequality of
    moments of inertia (no solid has them) are refused."""
    k2 = np.square(np.asarray(radii, dtype=float))
    if k2.shape != (3,) or np.any(~np.isfinite(k2)):
        raise InputError("radii of gyration must be three finite numbers", got=radii)
    s2 = 2.5 * (k2.sum() - 2.0 * k2)
    if np.any(s2 <= 0):
        raise InputError("radii of gyration no solid can have (one moment exceeds the sum of "
                         "the other two)", expected="k_a² < k_b² + k_c²", got=tuple(radii))
    return Ellipsoid(tuple(np.sqrt(s2)))


@dataclass(frozen=True)
class Slab:
    """The part of a uniform ellipsoid between two planes across its first axis.

    mass [t]; com [mm] along the first axis from the ellipsoid's centre; inertia [t·mm²] about
    the slab's own centre of mass, ellipsoid axes; volume [mm³]."""

    mass: float
    com: float
    inertia: np.ndarray
    volume: float


def slab(ellipsoid: Ellipsoid, lo: float, hi: float, density: float) -> Slab:
    """Cut ``ellipsoid`` between x = lo and x = hi [mm] (x its first axis, −a ≤ lo < hi ≤ a).

    Each cross-section is an ellipse of semi-axes b·s, c·s with s² = 1 − x²/a²: integrands are
    polynomials of degree ≤ 4 in x, so 3-point Gauss–Legendre is exact."""
    a, b, c = ellipsoid.semi_axes
    if not (-a - 1e-9 <= lo < hi <= a + 1e-9):
        raise InputError("slab planes must lie within the ellipsoid",
                         expected=f"-{a} <= lo < hi <= {a}",
                         got=(lo, hi))
    t, w = np.polynomial.legendre.leggauss(3)
    x = 0.5 * (hi - lo) * t + 0.5 * (hi + lo)
    w = 0.5 * (hi - lo) * w
    s2 = 1.0 - (x / a) ** 2
    area = np.pi * b * c * s2
    m = density * np.sum(w * area)
    xc = density * np.sum(w * area * x) / m
    # Per-slice second moments of an elliptic disc: ∫y² dA = A·(b·s)²/4, ∫z² dA = A·(c·s)²/4.
    yy = density * np.sum(w * area * b * b * s2 / 4.0)
    zz = density * np.sum(w * area * c * c * s2 / 4.0)
    xx = density * np.sum(w * area * (x - xc) ** 2)
    inertia = np.diag([yy + zz, xx + zz, xx + yy])
    return Slab(mass=float(m), com=float(xc), inertia=inertia, volume=float(m / density))
