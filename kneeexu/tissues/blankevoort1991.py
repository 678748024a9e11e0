"""Blankevoort 1991 ligament bundle: quadratic toe, linear above, with a parallel damper.

Units: lengths mm, velocities mm/s, forces N; ``stiffness`` k is force per unit strain (N), the
source's "stiffness parameter with dimension of force"; damping N·s/mm acting on the lengthening
speed l̇ (not on the strain rate).

Spring (thesis eq. 2.2, after Blankevoort et al. 1991 / Wismans 1980)::

    ε = (l − l₀)/l₀
    F_s = 0                 ε < 0
        = ¼·k·ε²/ε₁         0 ≤ ε ≤ 2ε₁
        = k·(ε − ε₁)        ε > 2ε₁

ε₁ is the source's (0.03): the toe ends at ε = 2ε₁ = 0.06 where both branches equal k·ε₁ with
slope k. OpenSim's ``Blankevoort1991Ligament.transition_strain`` is the END of the toe, i.e. 2ε₁;
:func:`params_from_opensim` converts.

Damper (thesis ch. 2): F_d = w(ε)·c·l̇ with c = 0.5 N·s/mm while lengthening (l̇ ≥ 0) and
0.01 N·s/mm while shortening, only while taut (ε > 0): a slack bundle has no fibres under load
to dissipate. (The thesis's appendix summary swaps the two coefficients; the chapter-2 text is
followed here.) w is the taut switch: with ``ramp`` = 0 (the source's law, the default) it jumps
from 0 to 1 at ε = 0, so F_d jumps by c·l̇ when a moving bundle becomes taut; with ``ramp`` > 0 it
is the quintic step 10s³ − 15s⁴ + 6s⁵, s = clip(ε/ramp, 0, 1), which makes F continuous.

Total F = max(F_s + F_d, 0). The shortening damper is negative, and fast enough shortening of a
barely taut bundle would make the sum negative: the total is clamped at 0 because a ligament
cannot push.

OpenSim 4.6's ``Blankevoort1991Ligament`` (measured with the ``opensim`` package, not read from
its source) damps only while lengthening, c·ε̇ with the quintic ramp over 0.01 strain: that is
this law with c_short = 0 and ramp = 0.01, as :func:`params_from_opensim` sets up.

All functions broadcast over bundles: every argument may be a scalar or an array. l₀ > 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .param_checks import check_fields

DEFAULT_TRANSITION_STRAIN = 0.03  # ε₁ [-], Li et al. 1999 via the thesis
DEFAULT_DAMPING_LENGTHENING = 0.5  # N·s/mm
DEFAULT_DAMPING_SHORTENING = 0.01  # N·s/mm
DEFAULT_DAMPING_RAMP = 0.0  # strain [-]: the source switches the damper on sharply
OPENSIM_DAMPING_RAMP = 0.01  # strain [-] over which OpenSim 4.6 ramps its damper in


@dataclass(frozen=True)
class Blankevoort1991Params:
    """One bundle's law parameters (l₀ is not here: it comes from geometry and calibration).

    stiffness [N] force per unit strain; transition_strain ε₁ [-] (half of OpenSim's
    ``transition_strain``); damping_lengthening / damping_shortening [N·s/mm];
    damping_ramp_strain [-] over which the damper ramps in above ε = 0 (0: sharp, as the source).
    """

    stiffness: float = field(metadata={"unit": "N", "positive": True})
    transition_strain: float = field(
        default=DEFAULT_TRANSITION_STRAIN,
        metadata={"unit": "1", "positive": True,
                  "why": "ε₁, the toe ends at 2·ε₁ (OpenSim's transition_strain is 2·ε₁)"})
    damping_lengthening: float = field(default=DEFAULT_DAMPING_LENGTHENING,
                                       metadata={"unit": "N*s/mm", "nonnegative": True})
    damping_shortening: float = field(default=DEFAULT_DAMPING_SHORTENING,
                                      metadata={"unit": "N*s/mm", "nonnegative": True})
    damping_ramp_strain: float = field(default=DEFAULT_DAMPING_RAMP,
                                       metadata={"unit": "1", "nonnegative": True})

    def __post_init__(self):
        check_fields(self)


def _a(x) -> np.ndarray:
    return np.asarray(x, dtype=float)


def strain(length, l0):
    """Engineering strain ε = (l − l₀)/l₀ [-]; length and l0 in mm."""
    length, l0 = _a(length), _a(l0)
    return ((length - l0) / l0)[()]


def _spring_of_strain(eps, stiffness, eps1):
    toe = 0.25 * stiffness * eps * eps / eps1
    linear = stiffness * (eps - eps1)
    return np.where(eps <= 0.0, 0.0, np.where(eps <= 2.0 * eps1, toe, linear))


def _spring_slope_of_strain(eps, stiffness, eps1):
    """dF_s/dε [N]; continuous: 0 at ε = 0, k at ε = 2ε₁."""
    toe = 0.5 * stiffness * eps / eps1
    return np.where(eps <= 0.0, 0.0, np.where(eps <= 2.0 * eps1, toe, stiffness))


def _taut_weight(eps, ramp):
    """(w, dw/dε): the damper's taut switch, sharp for ramp = 0, else a quintic step."""
    safe_ramp = np.where(ramp > 0.0, ramp, 1.0)
    x = np.clip(eps / safe_ramp, 0.0, 1.0)
    smooth = x ** 3 * (10.0 - 15.0 * x + 6.0 * x * x)
    smooth_slope = 30.0 * x * x * (1.0 - x) ** 2 / safe_ramp
    sharp = ramp <= 0.0
    w = np.where(sharp, (eps > 0.0).astype(float), smooth)
    dw = np.where(sharp, 0.0, smooth_slope)
    return np.where(eps > 0.0, w, 0.0), np.where(eps > 0.0, dw, 0.0)


def _damping_coefficient(velocity, c_len, c_short):
    # At l̇ = 0 the force is 0 either way; the lengthening value is the one a Jacobian sees there.
    return np.where(velocity >= 0.0, c_len, c_short)


def spring_force(length, l0, stiffness, eps1=DEFAULT_TRANSITION_STRAIN):
    """Elastic tension F_s [N] at ``length`` [mm] of bundles with zero-load length ``l0`` [mm],
    ``stiffness`` [N] and toe parameter ``eps1`` [-]. Never negative."""
    eps = _a(strain(length, l0))
    return _spring_of_strain(eps, _a(stiffness), _a(eps1))[()]


def damping_force(length, velocity, l0, c_len=DEFAULT_DAMPING_LENGTHENING,
                  c_short=DEFAULT_DAMPING_SHORTENING, ramp=DEFAULT_DAMPING_RAMP):
    """Damper force F_d = w(ε)·c·l̇ [N] (negative while shortening), zero unless taut (ε > 0).

    velocity: lengthening speed l̇ [mm/s]; c_len, c_short [N·s/mm]; ramp [-] strain of the taut
    switch (module docstring). This is the raw damper term; :func:`force` clamps the sum so that
    the bundle never pushes.
    """
    eps, v = _a(strain(length, l0)), _a(velocity)
    c = _damping_coefficient(v, _a(c_len), _a(c_short))
    w, _ = _taut_weight(eps, _a(ramp))
    return (w * c * v)[()]


def force(length, velocity, l0, stiffness, eps1=DEFAULT_TRANSITION_STRAIN,
          c_len=DEFAULT_DAMPING_LENGTHENING, c_short=DEFAULT_DAMPING_SHORTENING,
          ramp=DEFAULT_DAMPING_RAMP):
    """Total tension max(F_s + F_d, 0) [N]; arguments and units as in :func:`spring_force` and
    :func:`damping_force`."""
    total = _a(spring_force(length, l0, stiffness, eps1)) + _a(
        damping_force(length, velocity, l0, c_len, c_short, ramp))
    return np.maximum(total, 0.0)[()]


def force_derivatives(length, velocity, l0, stiffness, eps1=DEFAULT_TRANSITION_STRAIN,
                      c_len=DEFAULT_DAMPING_LENGTHENING, c_short=DEFAULT_DAMPING_SHORTENING,
                      ramp=DEFAULT_DAMPING_RAMP):
    """(dF/dl [N/mm], dF/dl̇ [N·s/mm]) of :func:`force`.

    Both are 0 where the total is clamped at 0 (slack, or shortening so fast the damper would
    push). The spring part of dF/dl is continuous in l; with ramp = 0 the damper's jump at ε = 0
    has no derivative and is left out. dF/dl̇ jumps between c_short and c_len at l̇ = 0 and is
    the lengthening value at l̇ = 0 exactly.
    """
    length, v, l0 = _a(length), _a(velocity), _a(l0)
    stiffness, eps1 = _a(stiffness), _a(eps1)
    eps = (length - l0) / l0
    c = _damping_coefficient(v, _a(c_len), _a(c_short))
    w, dw = _taut_weight(eps, _a(ramp))
    total = _spring_of_strain(eps, stiffness, eps1) + w * c * v
    active = (eps > 0.0) & (total > 0.0)
    d_strain = _spring_slope_of_strain(eps, stiffness, eps1) + dw * c * v
    d_length = np.where(active, d_strain / l0, 0.0)
    d_velocity = np.where(active, w * c, 0.0)
    return d_length[()], d_velocity[()]


def l0_for_force(length, force, stiffness, eps1=DEFAULT_TRANSITION_STRAIN):
    """Zero-load length l₀ [mm] at which a bundle of ``length`` [mm] carries exactly the elastic
    ``force`` [N] (damping not included), by inverting the law branch by branch.

    Toe (F ≤ k·ε₁): ε = 2·√(ε₁·F/k); linear (F > k·ε₁): ε = F/k + ε₁; then l₀ = l/(1 + ε).
    For F = 0 every l₀ ≥ l qualifies; the returned l₀ = l is the one at which the bundle is just
    taut. A negative force is rejected: a ligament cannot push.
    """
    length, force, stiffness, eps1 = _a(length), _a(force), _a(stiffness), _a(eps1)
    if np.any(~np.isfinite(force)) or np.any(force < 0.0):
        raise InputError("a ligament bundle cannot carry a compressive or non-finite force",
                         key="force", expected="force >= 0 N", got=force.tolist())
    if np.any(~(length > 0.0)):
        raise InputError("bundle length must be positive", key="length",
                         expected="length > 0 mm", got=length.tolist())
    if np.any(~(stiffness > 0.0)) or np.any(~(eps1 > 0.0)):
        raise InputError("stiffness and transition strain must be positive",
                         key="stiffness", expected="stiffness > 0 N and eps1 > 0",
                         got={"stiffness": stiffness.tolist(), "eps1": eps1.tolist()})
    in_toe = force <= stiffness * eps1
    eps = np.where(in_toe, 2.0 * np.sqrt(eps1 * force / stiffness), force / stiffness + eps1)
    return (length / (1.0 + eps))[()]


def params_from_opensim(linear_stiffness: float, transition_strain: float,
                        damping_coefficient: float, l0: float) -> Blankevoort1991Params:
    """Our parameters for an OpenSim ``Blankevoort1991Ligament``.

    linear_stiffness [N] is the same k; OpenSim's transition_strain [-] is 2·ε₁; its
    damping_coefficient [N·s per unit strain] multiplies the strain rate l̇/l₀, so
    c = damping_coefficient / l₀ with ``l0`` the slack length in mm. OpenSim does not damp while
    shortening, hence damping_shortening = 0, and ramps its damper in over 0.01 strain.
    """
    if not l0 > 0.0:
        raise InputError("slack length must be positive", key="slack_length",
                         expected="l0 > 0 mm", got=l0)
    return Blankevoort1991Params(stiffness=float(linear_stiffness),
                                 transition_strain=0.5 * float(transition_strain),
                                 damping_lengthening=float(damping_coefficient) / float(l0),
                                 damping_shortening=0.0,
                                 damping_ramp_strain=OPENSIM_DAMPING_RAMP)
