"""A muscle's static force at a given muscle–tendon length: Hill-type, rigid tendon, no force–
velocity. For tone that holds a relaxed leg: a muscle at 2 % activation pulls with a share of
its maximum force that depends on how long its fibres are, and a stretched one adds its passive
force (a hamstring with the hip flexed and the knee straight).

Curves of Thelen 2003 (J Biomech Eng 125:70-77), normalised fibre length l̃ = l_f / l_opt:
- active force–length f_L(l̃) = exp(−(l̃ − 1)² / γ), γ = 0.45;
- passive f_PE(l̃) = (exp(k_PE (l̃ − 1) / ε0) − 1) / (exp(k_PE) − 1) for l̃ > 1, else 0;
  k_PE = 4, ε0 = 0.6 (f_PE = 1 at 60 % fibre strain).
Pennation at constant thickness, l_f sin α = l_opt sin α0; rigid tendon,
l_f cos α = l_MT − l_ts. The force along the tendon is F = Fmax (a f_L + f_PE) cos α.

Units: mm, N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GAMMA = 0.45
K_PE = 4.0
STRAIN_PE = 0.6


def active_force_length(l_norm: float) -> float:
    return math.exp(-((l_norm - 1.0) ** 2) / GAMMA)


def passive_force_length(l_norm: float) -> float:
    if l_norm <= 1.0:
        return 0.0
    return (math.exp(K_PE * (l_norm - 1.0) / STRAIN_PE) - 1.0) / (math.exp(K_PE) - 1.0)


@dataclass(frozen=True)
class HillMuscle:
    """``max_force`` [N], ``optimal_fiber_length`` and ``tendon_slack_length`` [mm],
    ``pennation`` at optimal length [rad], ``activation`` (0..1)."""

    max_force: float
    optimal_fiber_length: float
    tendon_slack_length: float
    pennation: float
    activation: float

    def fiber(self, length: float) -> tuple[float, float]:
        """(l̃, cos α) at muscle–tendon length ``length`` [mm]. A muscle–tendon unit shorter
        than its tendon's slack length leaves the fibres at their thickness (α = 90°)."""
        height = self.optimal_fiber_length * math.sin(self.pennation)
        along = length - self.tendon_slack_length
        if along <= 0.0:
            return height / self.optimal_fiber_length, 0.0
        fiber = math.hypot(along, height)
        return fiber / self.optimal_fiber_length, along / fiber

    def force(self, length: float) -> float:
        """Tendon force [N] at muscle–tendon length ``length`` [mm]."""
        l_norm, cos_a = self.fiber(length)
        return self.max_force * (self.activation * active_force_length(l_norm)
                                 + passive_force_length(l_norm)) * cos_a
