"""Smooth Coulomb friction with elastic presliding: the foot–ground friction.

The source (MSC Adams contact) gives static 0.8 and dynamic 0.7 friction, a stiction transition
velocity of 100 mm/s and a friction transition velocity of 1000 mm/s. Adams' law is a function
of slip velocity only, rising from 0 at rest to μs at the stiction velocity; it cannot hold a
foot at rest under a sideways load: with the source's 100 mm/s a foot pushed at half its friction
limit creeps at about 50 mm/s. Here the friction coefficient keeps the source's two transitions,
μ(v) = μs up to v_s, then a cubic step to μd at v_f, and a presliding spring replaces Adams'
zero-velocity region: each contact point has an anchor on the floor and

    F_t = −μ(v)·N·tanh(|s|/δ) · s/|s|,    s = (p_t − anchor) + τ·v_t

(smooth, and |F_t| < μN always). Below the limit the point sticks: it deflects by about
δ·atanh(F/μN) and stops. τ damps that spring (its damping is μN·τ/δ). Between steps the anchor
follows a sliding point so that |p_t − anchor| ≤ :data:`SLIDE_DEFLECTIONS`·δ, where tanh is
within 0.5 % of 1: sliding friction is then μ(v)·N. Units: mm, s, N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .param_checks import check_fields

SLIDE_DEFLECTIONS = 3.0   # tanh(3) = 0.995


@dataclass(frozen=True)
class PreslidingFriction:
    """static μs, dynamic μd [-]; stiction_velocity v_s and friction_velocity v_f [mm/s] (the
    source's transitions); presliding δ [mm] and its damping time τ [s] (ours: the source has
    none)."""

    static: float = field(default=0.8, metadata={"unit": "1", "nonnegative": True})
    dynamic: float = field(default=0.7, metadata={"unit": "1", "nonnegative": True})
    stiction_velocity: float = field(default=100.0, metadata={"unit": "mm/s", "positive": True})
    friction_velocity: float = field(default=1000.0, metadata={"unit": "mm/s", "positive": True})
    presliding: float = field(default=0.5, metadata={"unit": "mm", "positive": True})
    damping_time: float = field(default=5e-3, metadata={"unit": "s", "nonnegative": True})

    def __post_init__(self):
        check_fields(self)
        if not self.friction_velocity > self.stiction_velocity:
            raise InputError("friction_velocity must exceed stiction_velocity",
                             key="friction_velocity", expected=f"> {self.stiction_velocity} mm/s",
                             got=self.friction_velocity)


SOURCE = PreslidingFriction()


def coefficient(speed, p: PreslidingFriction = SOURCE):
    """μ(v) for slip speed ``speed`` [mm/s] ≥ 0: μs to v_s, cubic step to μd at v_f."""
    s = np.clip((np.asarray(speed, float) - p.stiction_velocity)
                / (p.friction_velocity - p.stiction_velocity), 0.0, 1.0)
    return (p.static + (p.dynamic - p.static) * s * s * (3.0 - 2.0 * s))[()]


def force(slip, velocity, normal, p: PreslidingFriction = SOURCE) -> np.ndarray:
    """Tangential force [N] on the point: ``slip`` = p_t − anchor [mm] and ``velocity`` [mm/s]
    are tangential vectors (…, k), ``normal`` N [N] ≥ 0."""
    slip, velocity = np.asarray(slip, float), np.asarray(velocity, float)
    s = slip + p.damping_time * velocity
    r = np.linalg.norm(s, axis=-1) / p.presliding
    # tanh(r)/r, → 1 as r → 0 (smooth through zero slip).
    gain = np.where(r > 1e-8, np.tanh(r) / np.maximum(r, 1e-300), 1.0 - r * r / 3.0)
    mu = coefficient(np.linalg.norm(velocity, axis=-1), p)
    return -(mu * np.asarray(normal, float) * gain / p.presliding)[..., None] * s


def slide_anchor(anchor, point, p: PreslidingFriction = SOURCE) -> np.ndarray:
    """The anchor [mm] after a step: it follows a point that has slid more than
    :data:`SLIDE_DEFLECTIONS`·δ from it, along the slip."""
    anchor, point = np.asarray(anchor, float), np.asarray(point, float)
    d = point - anchor
    n = np.linalg.norm(d, axis=-1, keepdims=True)
    limit = SLIDE_DEFLECTIONS * p.presliding
    return np.where(n > limit, point - limit * d / np.maximum(n, 1e-300), anchor)


def stick_deflection(load_ratio: float, p: PreslidingFriction = SOURCE) -> float:
    """Deflection [mm] at rest under a tangential load of ``load_ratio``·μs·N (< 1)."""
    return p.presliding * math.atanh(load_ratio)
