"""Linear elastic foundation ("bed of springs"): contact pressure proportional to local overlap.

Units: overlap δ and thickness h mm, modulus and pressure MPa (= N/mm²), area mm², force N.

    p = M·δ/h,   M = E·(1 − ν) / ((1 + ν)·(1 − 2ν))     for δ > 0;  p = 0 for δ ≤ 0

M is the constrained (oedometric) modulus of a thin layer bonded to rigid bone, the linear
formulation of JAM's ``Smith2018ArticularContactForce`` (after Bei & Fregly 2003). ν = 0.5
(incompressible) makes M infinite and is rejected; 0 ≤ ν < 0.5.

Defaults are the typical JAM cartilage values, as in the JAM knee models in the shared data
(``lenhart2015.osim`` and ``smith2019.osim``): E = 5 MPa, ν = 0.45, a uniform thickness of 3 mm
(those models switch on per-triangle variable thickness, clipped to 1–10 mm; pass a thickness
array to use it). Their meniscus meshes use E = 1 MPa with the same ν and 3 mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .param_checks import check_fields


@dataclass(frozen=True)
class ElasticFoundationParams:
    """youngs_modulus E [MPa], poissons_ratio ν [-] in [0, 0.5), thickness h [mm]."""

    youngs_modulus: float = field(default=5.0, metadata={"unit": "MPa", "positive": True})
    poissons_ratio: float = field(
        default=0.45,
        metadata={"unit": "1", "range_open_hi": (0.0, 0.5),
                  "why": "ν = 0.5 (incompressible) makes the foundation modulus infinite"})
    thickness: float = field(default=3.0, metadata={"unit": "mm", "positive": True})

    def __post_init__(self):
        check_fields(self)


CARTILAGE = ElasticFoundationParams()
MENISCUS = ElasticFoundationParams(youngs_modulus=1.0)


def foundation_modulus(params: ElasticFoundationParams) -> float:
    """M = E(1 − ν)/((1 + ν)(1 − 2ν)) [MPa]."""
    e, nu = params.youngs_modulus, params.poissons_ratio
    return e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))


def lumped(a: ElasticFoundationParams, b: ElasticFoundationParams) -> ElasticFoundationParams:
    """Two facing layers as one (JAM's lumped model, Bei & Fregly 2003): thicknesses add,
    E and ν are averaged."""
    return ElasticFoundationParams(
        youngs_modulus=0.5 * (a.youngs_modulus + b.youngs_modulus),
        poissons_ratio=0.5 * (a.poissons_ratio + b.poissons_ratio),
        thickness=a.thickness + b.thickness)


def _thickness(params: ElasticFoundationParams, thickness):
    if thickness is None:
        return params.thickness
    h = np.asarray(thickness, dtype=float)
    if not np.all(h > 0.0):
        raise InputError("elastic foundation thickness must be positive", key="thickness",
                         expected="thickness > 0 mm everywhere",
                         got=float(np.min(h)) if h.size else h.tolist())
    return h


def pressure_derivative(delta, params: ElasticFoundationParams, thickness=None):
    """dp/dδ [MPa/mm]: M/h where δ > 0, else 0. ``thickness`` [mm] overrides params.thickness
    (scalar or per-element array)."""
    d = np.asarray(delta, dtype=float)
    slope = foundation_modulus(params) / _thickness(params, thickness)
    return np.where(d > 0.0, slope, 0.0)[()]


def pressure(delta, params: ElasticFoundationParams, thickness=None):
    """Pressure p [MPa] at overlap ``delta`` [mm]; 0 where δ ≤ 0."""
    d = np.asarray(delta, dtype=float)
    return (np.maximum(d, 0.0) * np.asarray(pressure_derivative(d, params, thickness)))[()]


def force(delta, area, params: ElasticFoundationParams, thickness=None):
    """Normal force p·A [N] of elements of ``area`` [mm²] at overlap ``delta`` [mm]."""
    return (np.asarray(pressure(delta, params, thickness)) * np.asarray(area, dtype=float))[()]
