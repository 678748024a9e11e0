"""The virtual examiner's laxity test and the localizers it is recorded with. Pure numpy.

Frames: the femur frame is the knee model's global frame (x anterior, y superior, z lateral,
right knee). The lab frame is where the markers are recorded; the femur moves in it.

Examiner (:func:`examiner_path`): the tibia's pose in the femur frame over the test — flexion
0 → max → 0 (two minimum-jerk halves) about the knee's flexion axis, with varus–valgus (about
the anterior axis), internal–external rotation (about the tibial long axis) and an
anterior–posterior drawer on top. Those three oscillate at 5, 3 and 7 cycles per test so that
they meet every flexion angle in different combinations, and are faded in and out (sin²) so
that the test starts and ends at the imaging pose. Before it the knee rests at the imaging pose
for ``rest`` seconds (a static trial: the localizer equilibrium is found from it).

The thigh swings about a hip centre ``hip_distance`` above the knee (:func:`femur_in_lab`):
the femur is not still in a lab, and the replay must express the tibia markers in the femur
frame to be right.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..virtual_lab.localizer import Localizer, localizer_cluster
from .passive_flexion import minimum_jerk

# Localizer plates (centre [mm], outward normal), femur frame at the imaging pose: on the
# anterolateral thigh and the anteromedial shank, about 120 mm from the joint line, as the
# source's straps sit. Plate 40 mm, one marker raised 10 mm (four non-coplanar markers).
FEMUR_LOCALIZER = ((45.0, 130.0, 35.0), (1.0, 0.0, 1.0))
TIBIA_LOCALIZER = ((40.0, -120.0, -25.0), (1.0, 0.0, -0.6))


def rotation(axis, angle) -> np.ndarray:
    """Rotation matrices (N, 3, 3) by ``angle`` (N,) [rad] about ``axis`` (3,) or (N, 3)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    ang = np.atleast_1d(np.asarray(angle, float))
    return Rotation.from_rotvec(np.broadcast_to(a, (len(ang), 3)) * ang[:, None]).as_matrix()


def _fade(t, duration):
    """0 at both ends, 1 over the middle: sin² ramps over the first and last 15 %."""
    ramp = 0.15 * duration
    x = np.clip(np.minimum(t, duration - t) / ramp, 0.0, 1.0)
    return np.sin(0.5 * np.pi * x) ** 2


def total_time(motion) -> float:
    """Rest plus motion [s]."""
    return motion.rest + motion.duration


def flexion_of(t, motion) -> np.ndarray:
    """Examiner's flexion angle [rad] at times t [s]: 0 during the rest, 0 → max → 0 over the
    motion."""
    s = np.clip((np.asarray(t, float) - motion.rest) / motion.duration, 0.0, 1.0)
    x = np.where(s <= 0.5, 2.0 * s, 2.0 - 2.0 * s)
    return motion.max_flexion * np.vectorize(minimum_jerk)(x)


def examiner_path(t, motion, flexion_axis, tibia_pose) -> tuple[np.ndarray, np.ndarray]:
    """(R (N, 3, 3), p (N, 3)): the tibia body's pose in the femur frame at times t [s].

    flexion_axis: (point [mm], unit direction) of the knee (tibia turns by +angle about it);
    tibia_pose: (rotation, position) of the tibia body at the imaging pose."""
    t = np.clip(np.atleast_1d(np.asarray(t, float)) - motion.rest, 0.0, None)
    T = motion.duration
    w = _fade(np.minimum(t, T), T)
    point, direction = (np.asarray(v, float) for v in flexion_axis)
    r0, p0 = (np.asarray(v, float) for v in tibia_pose)
    vv = motion.varus_valgus * w * np.sin(2 * np.pi * 5 * t / T)
    ie = motion.internal_external * w * np.sin(2 * np.pi * 3 * t / T + 0.7)
    drawer = motion.drawer * w * np.sin(2 * np.pi * 7 * t / T + 1.3)
    r_flex = rotation(direction, flexion_of(t + motion.rest, motion))
    # Varus-valgus about the femoral anterior axis, internal rotation about the tibia's long
    # axis (flexed with it): the order a clinician applies them in.
    r_vv = rotation((1.0, 0.0, 0.0), vv)
    long_axis = np.einsum("nij,j->ni", r_flex, (0.0, 1.0, 0.0))
    r_ie = rotation(long_axis, ie)
    r_rel = r_vv @ r_ie @ r_flex
    anterior = np.einsum("nij,j->ni", r_flex, (1.0, 0.0, 0.0))
    p = point + np.einsum("nij,j->ni", r_rel, p0 - point) + drawer[:, None] * anterior
    return r_rel @ r0, p


def femur_in_lab(t, motion) -> tuple[np.ndarray, np.ndarray]:
    """(R, p): the femur frame in the lab at times t [s]: a swing of ``thigh_swing`` about the
    medio-lateral axis through a hip centre ``hip_distance`` above the knee, plus a lab offset
    (the lab origin is on the floor, 0.5 m below and 1 m behind the knee)."""
    t = np.clip(np.atleast_1d(np.asarray(t, float)) - motion.rest, 0.0, motion.duration)
    swing = motion.thigh_swing * np.sin(np.pi * t / motion.duration) ** 2
    hip = np.array([0.0, motion.hip_distance, 0.0])
    r = rotation((0.0, 0.0, 1.0), swing)
    offset = np.array([1000.0, 500.0, 0.0])
    return r, offset + hip - np.einsum("nij,j->ni", r, hip)


def nominal_localizers(tibia_pose) -> tuple[Localizer, Localizer]:
    """The femur and tibia localizers as the model knows them (from the 'MRI'), each in its own
    body frame."""
    femur = localizer_cluster("FL", "femur", *FEMUR_LOCALIZER)
    centre, normal = (np.asarray(v, float) for v in TIBIA_LOCALIZER)
    r0, p0 = (np.asarray(v, float) for v in tibia_pose)
    tibia = localizer_cluster("TL", "tibia", r0.T @ (centre - p0), r0.T @ normal)
    return femur, tibia


def compose(outer, inner) -> tuple[np.ndarray, np.ndarray]:
    """Pose ``outer ∘ inner`` for stacks of poses (R (N,3,3), p (N,3))."""
    ro, po = outer
    ri, pi = inner
    return ro @ ri, po + np.einsum("nij,nj->ni", ro, pi)
