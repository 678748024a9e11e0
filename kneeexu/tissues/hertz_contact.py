"""Hertz-type contact with penetration-ramped damping, as MSC Adams' IMPACT function.

Units: penetration δ mm, its rate δ̇ mm/s (positive while the bodies approach), force N,
stiffness N/mm^n, damping N·s/mm.

    F = k·δⁿ + B(δ)·δ̇      for δ > 0, clamped at F ≥ 0;   F = 0 for δ ≤ 0
    B(δ) = B_max·STEP(δ; 0 → 0, d_max → 1),   STEP(s) = 3s² − 2s³,  s = clip(δ/d_max, 0, 1)

The damping ramps in over the first d_max of penetration so that the force is continuous at
first touch (a full damper there would jump to B·δ̇). The clamp forbids the sticky pull a fast
separation would otherwise produce: contact cannot pull. The exponent must be ≥ 1, otherwise
dF/dδ is infinite at first contact; for n > 1 it is 0 there.

Source values (thesis ch. 2 and 3, from Guess et al. 2010; foot–ground from Nigg et al. 2000):
:data:`CARTILAGE` (tibiofemoral and patellofemoral), :data:`MENISCUS_CARTILAGE`,
:data:`FOOT_GROUND`, :data:`FOOT_BALL_GROUND`. The thesis gives the damping depth (0.1 mm) only
for foot–ground; the knee contacts use the same 0.1 mm as the default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .param_checks import check_fields

DEFAULT_DAMPING_DEPTH = 0.1  # mm


@dataclass(frozen=True)
class HertzParams:
    """stiffness k [N/mm^n], exponent n [-] (≥ 1), damping_max B_max [N·s/mm], damping_depth
    d_max [mm] at which the damping reaches B_max.

    The stiffness unit depends on the exponent: its metadata unit is the template
    ``"N/mm^{exponent}"`` (see :func:`kneeexu.tissues.param_checks.field_unit`).
    """

    stiffness: float = field(metadata={"unit": "N/mm^{exponent}", "positive": True})
    exponent: float = field(metadata={"unit": "1", "range": (1.0, math.inf),
                                      "why": "n < 1 gives infinite stiffness at first contact"})
    damping_max: float = field(metadata={"unit": "N*s/mm", "nonnegative": True})
    damping_depth: float = field(default=DEFAULT_DAMPING_DEPTH,
                                 metadata={"unit": "mm", "positive": True})

    def __post_init__(self):
        check_fields(self)


CARTILAGE = HertzParams(stiffness=327.0, exponent=2.07, damping_max=5.0)
MENISCUS_CARTILAGE = HertzParams(stiffness=19.0, exponent=3.37, damping_max=0.1)
FOOT_GROUND = HertzParams(stiffness=50.0, exponent=1.5, damping_max=0.1)
FOOT_BALL_GROUND = HertzParams(stiffness=200.0, exponent=1.5, damping_max=0.1)


def _a(x) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _step_fraction(delta, depth):
    return np.clip(delta / depth, 0.0, 1.0)


def damping_coefficient(delta, params: HertzParams):
    """B(δ) [N·s/mm]: 0 at δ ≤ 0, B_max at δ ≥ d_max, cubic step between (C¹ at both ends)."""
    s = _step_fraction(_a(delta), params.damping_depth)
    return (params.damping_max * s * s * (3.0 - 2.0 * s))[()]


def _damping_slope(delta, params: HertzParams):
    s = _step_fraction(delta, params.damping_depth)
    return params.damping_max * 6.0 * s * (1.0 - s) / params.damping_depth


def _raw(delta, delta_rate, params: HertzParams):
    d = np.maximum(delta, 0.0)
    return params.stiffness * d ** params.exponent + damping_coefficient(d, params) * delta_rate


def force(delta, delta_rate, params: HertzParams):
    """Contact force [N] ≥ 0 for penetration ``delta`` [mm] and its rate ``delta_rate`` [mm/s]."""
    delta, delta_rate = _a(delta), _a(delta_rate)
    raw = _raw(delta, delta_rate, params)
    return np.where(delta > 0.0, np.maximum(raw, 0.0), 0.0)[()]


def force_derivatives(delta, delta_rate, params: HertzParams):
    """(dF/dδ [N/mm], dF/dδ̇ [N·s/mm]); both 0 where F is 0 (no contact, or clamped)."""
    delta, delta_rate = _a(delta), _a(delta_rate)
    active = (delta > 0.0) & (_raw(delta, delta_rate, params) > 0.0)
    d = np.maximum(delta, 0.0)
    n = params.exponent
    elastic_slope = params.stiffness * n * d ** (n - 1.0)
    d_delta = elastic_slope + _damping_slope(d, params) * delta_rate
    d_rate = _a(damping_coefficient(d, params))
    return np.where(active, d_delta, 0.0)[()], np.where(active, d_rate, 0.0)[()]
