"""Meniscus wedge-to-wedge 6×6 stiffness (thesis eq. 3.2, after Guess et al. 2010).

Units: force N, torque N·mm, translation mm, rotation rad; translational stiffness N/mm,
rotational N·mm/rad, damping ratio s.

Neighbouring 10° wedges are joined, in the wedge's local frame (circumferential θ, radial r,
axial z), by::

    [F_θ F_r F_z T_θ T_r T_z]ᵀ = K · [θ r z a b c]ᵀ
    K = [[Kθ  Kθr Kθz  0   0   0 ]
         [Kθr Kr  Krz  0   0   0 ]
         [Kθz Krz Kz   0   0   0 ]
         [0   0   0   TKθ  0   0 ]
         [0   0   0   0   TKr  0 ]
         [0   0   0   0   0   TKz]]

with the damping matrix C = damping_ratio · K (Adams FIELD's CRATIO, default 0 there too: the
thesis gives no meniscus damping, so the builder must choose one).

The frame (e_θ, e_r, e_z) is right-handed, so with e_r pointing away from the meniscus centre
and e_z proximal, e_θ = e_r × e_z (see :func:`wedge_frame`); the sign of the couplings Kθr, Kθz
depends on that choice. The thesis does not list the values (they differ medial/lateral);
:func:`from_tissue_moduli` derives a set from tissue moduli by beam theory.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from ..errors import InputError
from .param_checks import check_fields

_N_MM = {"unit": "N/mm", "positive": True}
_COUPLING = {"unit": "N/mm"}
_N_MM_RAD = {"unit": "N*mm/rad", "positive": True}

# Typical meniscal moduli (from memory, not checked against the papers): the transversely
# isotropic set widely used in FE knee models since Haut Donahue et al. 2002/2003, whose FE
# menisci are what Guess et al. 2010 tuned the wedge matrices against. E_θ = 120 MPa lies in the
# measured 100–150 MPa range of circumferential tensile moduli. G = 57.7 MPa is their longitudinal
# shear modulus (G_θr = G_θz), the one a beam along θ shears with; measured matrix shear moduli
# (≈ 0.1–1 MPa) describe the r–z plane and would let neighbouring wedges slide almost freely.
# Their E_r = E_z = 20 MPa do not enter beam stiffness along θ and are therefore not inputs here.
TYPICAL_E_CIRCUMFERENTIAL = 120.0  # MPa
TYPICAL_SHEAR_MODULUS = 57.7  # MPa


@dataclass(frozen=True, kw_only=True)
class MeniscusMatrixParams:
    """Wedge-to-wedge stiffness in the local (θ, r, z) frame.

    k_theta, k_r, k_z [N/mm]; couplings k_theta_r, k_theta_z, k_r_z [N/mm] (any sign, default 0);
    tk_theta, tk_r, tk_z [N·mm/rad]; damping_ratio [s] scales K into the damping matrix;
    name labels the set (e.g. "medial") in error messages. The translational block must be
    positive definite.
    """

    k_theta: float = field(metadata=_N_MM)
    k_r: float = field(metadata=_N_MM)
    k_z: float = field(metadata=_N_MM)
    k_theta_r: float = field(default=0.0, metadata=_COUPLING)
    k_theta_z: float = field(default=0.0, metadata=_COUPLING)
    k_r_z: float = field(default=0.0, metadata=_COUPLING)
    tk_theta: float = field(metadata=_N_MM_RAD)
    tk_r: float = field(metadata=_N_MM_RAD)
    tk_z: float = field(metadata=_N_MM_RAD)
    damping_ratio: float = field(default=0.0, metadata={"unit": "s", "nonnegative": True})
    name: str = ""

    def __post_init__(self):
        check_fields(self)
        _check_positive_definite(self)


def _translational_block(p: MeniscusMatrixParams) -> np.ndarray:
    return np.array([[p.k_theta, p.k_theta_r, p.k_theta_z],
                     [p.k_theta_r, p.k_r, p.k_r_z],
                     [p.k_theta_z, p.k_r_z, p.k_z]])


def _describe(p: MeniscusMatrixParams) -> str:
    values = ", ".join(f"{f.name}={getattr(p, f.name):g}" for f in fields(p)
                       if f.name not in ("name", "damping_ratio"))
    label = f"'{p.name}' " if p.name else ""
    return f"meniscus stiffness set {label}({values})"


def _check_positive_definite(p: MeniscusMatrixParams) -> None:
    pairs = (("k_theta_r", p.k_theta_r, p.k_theta, p.k_r),
             ("k_theta_z", p.k_theta_z, p.k_theta, p.k_z),
             ("k_r_z", p.k_r_z, p.k_r, p.k_z))
    for key, coupling, a, b in pairs:
        if coupling * coupling >= a * b:
            raise InputError(f"{_describe(p)} is not positive definite: coupling {key} is too "
                             "large for its two diagonal terms", key=key,
                             expected=f"|{key}| < {np.sqrt(a * b):g} N/mm", got=coupling)
    eig = np.linalg.eigvalsh(_translational_block(p))
    # Every 2×2 minor can pass while the three couplings together still make K indefinite.
    if eig[0] <= 1e-12 * eig[-1]:
        raise InputError(f"{_describe(p)} is not positive definite: the three couplings "
                         "together exceed the diagonal", key="k_theta_r, k_theta_z, k_r_z",
                         expected="a translational block with positive eigenvalues",
                         got=[float(x) for x in eig])


def stiffness_matrix(params: MeniscusMatrixParams) -> np.ndarray:
    """The symmetric (6, 6) K [N/mm | N·mm/rad] in the wedge's (θ, r, z) frame."""
    k = np.zeros((6, 6))
    k[:3, :3] = _translational_block(params)
    k[3:, 3:] = np.diag([params.tk_theta, params.tk_r, params.tk_z])
    return k


def damping_matrix(params: MeniscusMatrixParams) -> np.ndarray:
    """C = damping_ratio · K (6, 6) [N·s/mm | N·mm·s/rad]."""
    return params.damping_ratio * stiffness_matrix(params)


def wedge_frame(radial, axial) -> np.ndarray:
    """(3, 3) rotation whose columns are the wedge's e_θ, e_r, e_z in the frame of the inputs.

    radial: direction away from the meniscus centre; axial: proximal direction (need not be
    exactly perpendicular: the radial part along axial is removed). e_θ = e_r × e_z keeps the
    (θ, r, z) frame right-handed.
    """
    z = np.asarray(axial, dtype=float)
    r = np.asarray(radial, dtype=float)
    nz = np.linalg.norm(z)
    if not nz > 0.0:
        raise InputError("wedge axial direction has zero length", key="axial", got=z.tolist())
    z = z / nz
    r = r - np.dot(r, z) * z
    nr = np.linalg.norm(r)
    if not nr > 1e-9 * max(np.linalg.norm(radial), 1.0):
        raise InputError("wedge radial direction is parallel to the axial direction",
                         key="radial", expected="a direction not along axial", got=list(radial))
    r = r / nr
    return np.column_stack([np.cross(r, z), r, z])


def rotate_to_frame(K, R) -> np.ndarray:
    """Express a 6×6 K (translations then rotations) given in a local frame in another frame.

    R (3, 3): columns are the local axes in the target frame (local → target), so
    K' = T·K·Tᵀ with T = diag(R, R). Broadcasts over leading dimensions of K (…, 6, 6) and
    R (…, 3, 3). R must be a proper rotation: torques and angles are pseudo-vectors.
    """
    K = np.asarray(K, dtype=float)
    R = np.asarray(R, dtype=float)
    if K.shape[-2:] != (6, 6) or R.shape[-2:] != (3, 3):
        raise InputError("rotate_to_frame needs K of shape (..., 6, 6) and R of shape (..., 3, 3)",
                         expected="K (...,6,6), R (...,3,3)", got=(K.shape, R.shape))
    eye = np.broadcast_to(np.eye(3), R.shape)
    if not np.allclose(np.swapaxes(R, -1, -2) @ R, eye, atol=1e-9) or np.any(np.linalg.det(R) <= 0):
        raise InputError("R is not a proper rotation matrix", key="R",
                         expected="orthonormal columns with determinant +1")
    T = np.zeros(R.shape[:-2] + (6, 6))
    T[..., :3, :3] = R
    T[..., 3:, 3:] = R
    return T @ K @ np.swapaxes(T, -1, -2)


def _is_positive_number(value) -> bool:
    if isinstance(value, bool):
        return False
    try:
        return bool(np.isfinite(value) and value > 0.0)
    except TypeError:
        return False


def from_tissue_moduli(*, cross_section_area: float, second_moments, length: float,
                       E_circ: float = TYPICAL_E_CIRCUMFERENTIAL,
                       G: float = TYPICAL_SHEAR_MODULUS, torsion_constant: float | None = None,
                       damping_ratio: float = 0.0, name: str = "") -> MeniscusMatrixParams:
    """Wedge-to-wedge stiffness of a meniscus segment as a beam along θ between two centroids.

    cross_section_area A [mm²] of the wedge's section (the r–z plane); second_moments
    (I_r, I_z) [mm⁴] about the radial and axial axes through the section's centroid; length L
    [mm] between the two wedge centroids along the arc; E_circ, G [MPa] (defaults
    :data:`TYPICAL_E_CIRCUMFERENTIAL`, :data:`TYPICAL_SHEAR_MODULUS`); torsion_constant J [mm⁴],
    default the polar moment I_r + I_z (exact for a circle, an upper bound otherwise).

        Kθ = E_θ·A/L   Kr = Kz = G·A/L   TKθ = G·J/L   TKr = E_θ·I_r/L   TKz = E_θ·I_z/L

    Bending stretches circumferential fibres, hence E_θ in TKr, TKz. Kr, Kz are pure shear
    stiffnesses (no shear correction factor, no bending–shear coupling) and the couplings are 0:
    a deliberately simple starting point, not the fitted Guess et al. 2010 values.
    """
    try:
        i_r, i_z = (float(x) for x in second_moments)
    except (TypeError, ValueError):
        raise InputError("second_moments must be two numbers (I_r, I_z)", key="second_moments",
                         expected="(I_r, I_z) in mm^4", got=second_moments) from None
    j = i_r + i_z if torsion_constant is None else torsion_constant
    inputs = {"cross_section_area": (cross_section_area, "mm^2"), "length": (length, "mm"),
              "E_circ": (E_circ, "MPa"), "G": (G, "MPa"), "second_moments[0]": (i_r, "mm^4"),
              "second_moments[1]": (i_z, "mm^4"), "torsion_constant": (j, "mm^4")}
    for key, (value, unit) in inputs.items():
        if not _is_positive_number(value):
            raise InputError(f"meniscus tissue input {key} must be a positive number", key=key,
                             expected=f"a value > 0 in {unit}", got=value)
    a, L = float(cross_section_area), float(length)
    return MeniscusMatrixParams(
        k_theta=E_circ * a / L, k_r=G * a / L, k_z=G * a / L,
        tk_theta=G * j / L, tk_r=E_circ * i_r / L, tk_z=E_circ * i_z / L,
        damping_ratio=damping_ratio, name=name)
