"""Toy laxity "simulations" with closed-form or cheaply solved peaks (no Exudyn)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from kneeexu.calibration import SimulationPeaks
from kneeexu.tissues import blankevoort1991 as blk

K = {"ACL": 2000.0, "MCL": 2750.0, "PCL": 3000.0}  # N
EPS1 = 0.03  # -
FIXED = {"ACL": np.array([0.0, 0.0, 0.0]), "MCL": np.array([5.0, 0.0, 0.0]),
         "PCL": np.array([-5.0, 0.0, 0.0])}  # mm, attachments on the fixed body
MOVING = {"ACL": np.array([0.0, 0.0, 30.0]), "MCL": np.array([7.0, 2.0, 34.0]),
          "PCL": np.array([-8.0, -1.0, 26.0])}  # mm, on the moved body


def path(t):
    """Prescribed translation [mm] of the moved body over the test time t [s]."""
    t = np.asarray(t)[:, None]
    return np.hstack([4.0 * np.sin(t), 3.0 * np.sin(2.0 * t), 6.0 * np.sin(0.5 * t) ** 2])


T = np.linspace(0.0, 2.0 * np.pi, 2001)  # s


def lengths(bundle):
    """Bundle length [mm] over the prescribed path: independent of l0 (kinematics imposed)."""
    return np.linalg.norm(MOVING[bundle] + path(T) - FIXED[bundle], axis=1)


L_MAX = {b: float(lengths(b).max()) for b in K}  # mm


class PrescribedPath:
    """Two-body toy: each bundle's peak length is L_MAX whatever its l0."""

    def __init__(self):
        self.calls = 0

    def __call__(self, l0):
        self.calls += 1
        force = {b: float(np.max(blk.spring_force(lengths(b), l0[b], K[b], EPS1))) for b in K}
        return SimulationPeaks(force, {b: float(lengths(b).max()) for b in K}, True, T[-1])


class SoftKnee:
    """One bundle holding a body pulled by a spring of k_spring [N/mm] towards L_free [mm]:
    at the extreme of the test L = L_free − F(L, l0)/k_spring, so the peak length grows as l0
    grows (the knee is less constrained). Solved for L by bracketing root finding."""

    L_FREE, K_SPRING, K_BUNDLE = 45.0, 20.0, 2000.0  # mm, N/mm, N

    def __init__(self):
        self.calls = 0

    def peak(self, l0):
        def residual(length):
            f = blk.spring_force(length, l0, self.K_BUNDLE, EPS1)
            return length - self.L_FREE + f / self.K_SPRING
        length = brentq(residual, 1e-6, self.L_FREE, xtol=1e-13, rtol=1e-15)
        return length, float(blk.spring_force(length, l0, self.K_BUNDLE, EPS1))

    def __call__(self, l0):
        self.calls += 1
        length, force = self.peak(l0["ACL"])
        return SimulationPeaks({"ACL": force}, {"ACL": length}, True, 1.0)
