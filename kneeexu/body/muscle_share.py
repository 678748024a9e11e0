"""The muscle forces that make a set of joint moments: moment arms from the muscles' paths on
the recorded poses, then per frame the forces of least summed squared activation (force over
maximum force) that meet the moments, each between 0 and its maximum. This is static
optimisation in its plainest form (Crowninshield & Brand 1981, J Biomech 14:793; squared
activation as Anderson & Pandy 2001, J Biomech Eng 123:381): rigid tendons, no force–length or
force–velocity scaling, so a muscle's maximum is its maximum isometric force throughout. Pure
numpy and scipy.

A path point rides on the segment it is on; turning a coordinate by δ about its axis turns
every point in the joint's distal subtree, so the moment arm is r = −dL/dδ, summed over the
path's pieces from the tangents (no finite differences). Units: mm, N, N·mm.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import lsq_linear

from .kinematics import point_positions

# A moment the muscles cannot make costs this much per N·mm, against 1 per unit activation²:
# 1 N·m unmet weighs as much as 10⁴ units of squared activation, so the moments are met
# wherever the muscles can meet them.
MOMENT_WEIGHT = 0.1


def moment_arms(paths, poses: dict, owner: dict, frames: dict, coordinates) -> np.ndarray:
    """(K, C, M) moment arms [mm] of the M ``paths`` about the C ``coordinates`` ((joint name,
    index in its chain, subtree set) each); ``poses``: segment → (R, t) recorded; ``frames``:
    joint → (centre (K, 3), axes [(K, 3)]) (:func:`.inverse_dynamics.generalised_forces`)."""
    first = next(iter(poses.values()))[1]
    arms = np.zeros((len(first), len(coordinates), len(paths)))
    for i, m in enumerate(paths):
        pts = [(owner.get(s, s), point_positions(poses, s, p)) for s, p in m.points]
        for (sa, a), (sb, b) in zip(pts, pts[1:]):
            tangent = b - a
            tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
            for c, (joint, k, below) in enumerate(coordinates):
                centre, axes = frames[joint]
                u = axes[k]
                move = np.zeros_like(a)
                if sb in below:
                    move += np.cross(u, b - centre)
                if sa in below:
                    move -= np.cross(u, a - centre)
                arms[:, c, i] -= np.einsum("ki,ki->k", tangent, move)
    return arms


def share(arms, moments, max_force) -> tuple[np.ndarray, np.ndarray]:
    """Muscle forces (K, M) [N] and the moments left unmet (K, C) [N·mm]: per frame, least
    Σ (F / F_max)² with arms·F = ``moments`` (K, C) [N·mm] as far as 0 ≤ F ≤ F_max allow."""
    arms = np.asarray(arms, float)
    moments = np.asarray(moments, float)
    f_max = np.asarray(max_force, float)
    k, c, m = arms.shape
    forces = np.zeros((k, m))
    # In activations a = F / F_max: least |a|² with (arms·F_max)·a = moments, 0 ≤ a ≤ 1.
    eye = np.eye(m)
    for n in range(k):
        a_mat = np.vstack([MOMENT_WEIGHT * arms[n] * f_max, eye])
        rhs = np.concatenate([MOMENT_WEIGHT * moments[n], np.zeros(m)])
        forces[n] = lsq_linear(a_mat, rhs, bounds=(0.0, 1.0), method="bvls").x * f_max
    unmet = moments - np.einsum("kcm,km->kc", arms, forces)
    return forces, unmet
