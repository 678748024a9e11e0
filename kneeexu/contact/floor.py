"""Contact of a body's spheres with the floor: the foot–ground contact.

Each sphere (centre in the body frame, radius) presses on the plane y = ``height`` (global, the
normal +y). Normal force: the source's Hertz law with penetration-ramped damping
(:mod:`kneeexu.tissues.hertz_contact`, 50 N/mm^1.5, ball of the foot 200 N/mm^1.5); friction:
:mod:`kneeexu.tissues.presliding_friction` at the contact point, with one floor anchor per
sphere that :meth:`FloorContact.commit` moves between steps.

``evaluate`` has the contact-object signature of :mod:`kneeexu.mbs.contact_loads` (body a the
floor, body b the body): forces [N] and torques [N·mm] about each body's reference point, global.
Exudyn differentiates the loads numerically, so no Jacobian is returned; everything inside one
step is a smooth function of the body's state (the anchors only move between steps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..tissues import hertz_contact, presliding_friction
from ..tissues.hertz_contact import HertzParams
from ..tissues.presliding_friction import PreslidingFriction
from .floor_kernel import floor_jacobians, floor_loads

# Central-difference steps of the Jacobians: mm, rad, mm/s, rad/s (the batched coupling's).
FD_STEPS = (1e-6, 1e-7, 1e-4, 1e-5)

_UP = np.array([0.0, 1.0, 0.0])


@dataclass
class FloorResult:
    """One evaluation: loads on the floor (a) and the body (b), and per sphere the penetration
    [mm], normal force [N] and tangential friction force [N, global]."""

    force_a: np.ndarray
    torque_a: np.ndarray
    force_b: np.ndarray
    torque_b: np.ndarray
    penetration: np.ndarray
    normal: np.ndarray
    friction: np.ndarray
    jacobian: np.ndarray | None = None            # (12, 12) d wrench / d pose (batched coupling)
    jacobian_velocity: np.ndarray | None = None   # (12, 12) d wrench / d velocity


class FloorContact:
    """Spheres ``centres`` (n, 3) [mm, body frame] with ``radii`` (n,) [mm] against the floor;
    ``laws``: one :class:`HertzParams` per sphere (or one for all)."""


    def __init__(self, centres, radii, laws, friction: PreslidingFriction = presliding_friction.SOURCE,
                 height: float = 0.0):
        self.centres = np.atleast_2d(np.asarray(centres, dtype=float))
        n = len(self.centres)
        self.radii = np.broadcast_to(np.asarray(radii, dtype=float), (n,)).copy()
        laws = [laws] * n if isinstance(laws, HertzParams) else list(laws)
        if self.centres.shape[1] != 3 or len(laws) != n or np.any(self.radii <= 0):
            raise InputError("floor contact: centres must be (n, 3) with n positive radii and "
                             "n contact laws", got=(self.centres.shape, len(laws)))
        self.groups = [(law, np.array([i for i in range(n) if laws[i] == law]))
                       for law in dict.fromkeys(laws)]
        # One row per sphere in floor_kernel's LAW_COLUMNS order (the compiled kernels' input).
        self.law_table = np.array([[law.stiffness, law.exponent, law.damping_max,
                                    law.damping_depth] for law in laws], dtype=float)
        self.friction = friction
        self.height = float(height)
        self.anchors = np.full((n, 3), np.nan)   # NaN: not in contact at the last commit
        self.committed: FloorResult | None = None  # the evaluation at the last commit
        self.scale = 1.0   # the floor's loads × this (a run ramps the floor in from 0)

    def _kinematics(self, pose, vel):
        (p, r), (v, w) = pose, vel
        centres = p + self.centres @ np.asarray(r).T
        points = centres - self.radii[:, None] * _UP
        depth = self.height - points[:, 1]
        point_vel = v + np.cross(w, points - p)
        return points, depth, point_vel

    def scaled_laws(self) -> np.ndarray:
        """The law table under the ramp: it scales stiffness and damping, so the force and the
        friction (∝ N) scale with them."""
        if self.scale == 1.0:
            return self.law_table
        return self.law_table * np.array([self.scale, 1.0, self.scale, 1.0])

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False) -> FloorResult:
        """The loads for one state (compiled, :mod:`.floor_kernel`)."""
        (p, r), (v, w) = pose_b, vel_b
        n = len(self.centres)
        normal, fric, depth = np.empty(n), np.empty((n, 3)), np.empty(n)
        fp = self.friction
        laws = self.scaled_laws()
        f, tq = floor_loads(np.asarray(p, float), np.ascontiguousarray(r, dtype=float),
                            np.asarray(v, float), np.asarray(w, float), self.centres,
                            self.radii, laws, self.anchors, self.height, fp.static,
                            fp.dynamic, fp.stiction_velocity, fp.friction_velocity,
                            fp.presliding, fp.damping_time, normal, fric, depth)
        # On the floor: the opposite loads, the torque moved to the floor's reference point
        # (Σ x × F = τ_b + p_b × F).
        d = np.asarray(p, float) - np.asarray(pose_a[0], float)
        tq_a = -(tq + np.array([d[1] * f[2] - d[2] * f[1], d[2] * f[0] - d[0] * f[2],
                                d[0] * f[1] - d[1] * f[0]]))
        result = FloorResult(-f, tq_a, f, tq, depth, normal, fric)
        if want_jacobian:
            # Central differences inside the kernel: one call instead of 48 from Python.
            result.jacobian, result.jacobian_velocity = floor_jacobians(
                np.asarray(p, float), np.ascontiguousarray(r, dtype=float),
                np.asarray(v, float), np.asarray(w, float), np.asarray(pose_a[0], float),
                self.centres, self.radii, laws, self.anchors, self.height, fp.static,
                fp.dynamic, fp.stiction_velocity, fp.friction_velocity, fp.presliding,
                fp.damping_time, *FD_STEPS)
        return result

    def evaluate_reference(self, pose_a, pose_b, vel_a, vel_b) -> FloorResult:
        """The same loads from the tissue-law modules in numpy (what the kernel is tested
        against)."""
        points, depth, pv = self._kinematics(pose_b, vel_b)
        normal = np.zeros(len(points))
        for law, idx in self.groups:
            normal[idx] = hertz_contact.force(depth[idx], -pv[idx, 1], law)
        tangential_vel = pv - pv[:, 1:2] * _UP
        anchor = np.where(np.isnan(self.anchors), points, self.anchors)
        slip = points - anchor
        slip[:, 1] = 0.0
        normal = normal * self.scale
        fric = presliding_friction.force(slip, tangential_vel, normal, self.friction)
        forces = normal[:, None] * _UP + fric
        f = forces.sum(axis=0)
        tq = np.cross(points - pose_b[0], forces).sum(axis=0)
        tq_a = np.cross(points - pose_a[0], -forces).sum(axis=0)
        return FloorResult(-f, tq_a, f, tq, depth, normal, fric)

    def reset(self) -> None:
        """Back to the start of a run (no anchors, nothing committed): a retried run must not
        start from the state where the failed attempt stopped."""
        self.anchors = np.full_like(self.anchors, np.nan)
        self.committed = None

    def commit(self, pose_b, vel_b) -> None:
        """Between steps: anchors for spheres touching the floor, slid along where they slipped
        past the presliding allowance; released for spheres off the floor."""
        self.committed = self.evaluate((np.zeros(3), np.eye(3)), pose_b, None, vel_b)
        points, depth, _ = self._kinematics(pose_b, vel_b)
        touching = depth > 0.0
        fresh = np.isnan(self.anchors[:, 0])
        anchors = presliding_friction.slide_anchor(np.where(fresh[:, None], points, self.anchors),
                                                   points, self.friction)
        anchors[:, 1] = self.height
        self.anchors = np.where(touching[:, None], anchors, np.nan)
