"""The knee's functional flexion axis from recorded markers, and the femur-frame correction that
puts it on the model's flexion axis. Pure numpy.

Why: the femur frame of a laxity replay comes from the femur localizer as the model knows it. A
strap sitting a few degrees off its imaged place turns every tibia marker's path by that much,
so the knee seems to flex about a tilted axis and the bundles' lengths at deep flexion come out
wrong by millimetres (3 mm / 3° gave a 6 mm PCL error). The recorded motion itself says where
its flexion axis is: the tibia localizer turns about it. Fitting that axis (mean rotation axis
of the localizer against its rest pose, and the point the rotations leave fixed, as SARA does)
and rotating and shifting the femur frame so that it lies on the model's axis removes four of the
misplacement's six degrees of freedom. Rotation about the axis and shift along it stay; the
localizer equilibrium at rest takes up most of them.

Assumes the knee flexes about its anatomical (the model's) flexion axis on average, and that the
record spans enough flexion (frames turned by less than MIN_ANGLE are not used).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ..virtual_lab.rigid_fit import fit_track

MIN_ANGLE = np.radians(20.0)


def functional_axis(markers, local, rest) -> tuple[np.ndarray, np.ndarray]:
    """(point [mm], unit direction) of the axis the cluster ``markers`` (N, M, 3) turns about
    relative to its mean pose over the frames ``rest`` (N,) bool; ``local`` (M, 3) its shape."""
    r, p, _, ok = fit_track(local, markers)
    if not ok[rest].any():
        raise InputError("no frame of the rest has 3 markers of the localizer",
                         key="markers", expected="a visible localizer during the rest")
    r0 = Rotation.from_matrix(r[rest & ok]).mean().as_matrix()
    p0 = p[rest & ok].mean(axis=0)
    rel = r[ok] @ r0.T                        # x(t) = rel (x_rest − p0) + p(t): rest → frame
    trans = p[ok] - np.einsum("nij,j->ni", rel, p0)
    vec = Rotation.from_matrix(rel).as_rotvec()
    angle = np.linalg.norm(vec, axis=1)
    use = angle > MIN_ANGLE
    if use.sum() < 3:
        raise InputError("too little flexion in the record to find its flexion axis",
                         key="markers", expected=f"frames turned by more than "
                         f"{np.degrees(MIN_ANGLE):.0f}° from the rest")
    direction = np.sum(vec[use], axis=0)
    direction /= np.linalg.norm(direction)
    # A point c on the axis stays put: rel c + trans = c, i.e. (I − rel) c = trans.
    a = (np.eye(3) - rel[use]).reshape(-1, 3)
    c, *_ = np.linalg.lstsq(a, trans[use].reshape(-1), rcond=None)
    return c - direction * (c @ direction), direction


def align_to_axis(points, observed_axis, model_axis) -> np.ndarray:
    """``points`` (..., 3) moved rigidly so that ``observed_axis`` (point, direction) lands on
    ``model_axis``: the smallest rotation turning one direction into the other, about the
    observed point, then the shift taking that point to the closest point of the model axis."""
    (c_obs, d_obs), (c_mod, d_mod) = ((np.asarray(a, float), np.asarray(b, float) / np.linalg.norm(b))
                                       for a, b in (observed_axis, model_axis))
    d_obs = d_obs / np.linalg.norm(d_obs)
    if d_obs @ d_mod < 0:
        d_obs = -d_obs
    cross = np.cross(d_obs, d_mod)
    s = np.linalg.norm(cross)
    q = np.eye(3) if s < 1e-12 else Rotation.from_rotvec(
        cross / s * np.arctan2(s, d_obs @ d_mod)).as_matrix()
    target = c_mod + d_mod * ((c_obs - c_mod) @ d_mod)
    return np.einsum("ij,...j->...i", q, np.asarray(points, float) - c_obs) + target
