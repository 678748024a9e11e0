"""The virtual examiner's motion and the lab's view of the femur (pure numpy)."""

import dataclasses

import numpy as np
import pytest

from kneeexu.experiments import laxity_motion as lm
from kneeexu.kinematics.grood_suntay import JointFrames
from kneeexu.scenario.schema import ExaminerMotion

AXIS = ((0.0, 21.0, 0.0), (0.0, 0.0, -1.0))
TIBIA = (np.eye(3), np.array([0.0, -20.0, 0.0]))


def test_pure_flexion_path_has_the_prescribed_grood_suntay_flexion():
    motion = ExaminerMotion(duration=4.0, varus_valgus=0.0, internal_external=0.0, drawer=0.0)
    t = np.linspace(0.0, lm.total_time(motion), 81)
    r, p = lm.examiner_path(t, motion, AXIS, TIBIA)
    frames = JointFrames.about_flexion_axis((np.zeros(3), np.eye(3)), (TIBIA[1], TIBIA[0]),
                                            AXIS[0], AXIS[1])
    gs = frames.coordinates(np.zeros(3), np.eye(3), p, r).as_dict()
    np.testing.assert_allclose(gs["flexion"], lm.flexion_of(t, motion), atol=1e-12)
    for key in ("adduction", "internal_rotation", "lateral", "anterior", "proximal"):
        np.testing.assert_allclose(gs[key], 0.0, atol=1e-9)
    assert lm.flexion_of(lm.total_time(motion) / 2 + motion.rest / 2, motion) == pytest.approx(
        motion.max_flexion)


def test_rest_and_both_ends_are_at_the_imaging_pose():
    motion = ExaminerMotion(duration=3.0)
    t = np.array([0.0, 0.5 * motion.rest, motion.rest, lm.total_time(motion)])
    r, p = lm.examiner_path(t, motion, AXIS, TIBIA)
    np.testing.assert_allclose(r, np.broadcast_to(np.eye(3), r.shape), atol=1e-12)
    np.testing.assert_allclose(p, np.broadcast_to(TIBIA[1], p.shape), atol=1e-12)


def test_laxity_excursions_reach_their_amplitudes_in_mid_test():
    motion = ExaminerMotion(duration=6.0, max_flexion=0.0)
    t = np.linspace(0.0, lm.total_time(motion), 6001)
    r, p = lm.examiner_path(t, motion, AXIS, TIBIA)
    frames = JointFrames.about_flexion_axis((np.zeros(3), np.eye(3)), (TIBIA[1], TIBIA[0]),
                                            AXIS[0], AXIS[1])
    gs = frames.coordinates(np.zeros(3), np.eye(3), p, r).as_dict()
    assert np.abs(gs["adduction"]).max() == pytest.approx(motion.varus_valgus, rel=0.02)
    assert np.abs(gs["internal_rotation"]).max() == pytest.approx(motion.internal_external, rel=0.02)
    assert np.abs(gs["anterior"]).max() == pytest.approx(motion.drawer, rel=0.05)


def test_thigh_swings_about_a_hip_fixed_in_the_lab():
    motion = dataclasses.replace(ExaminerMotion(), thigh_swing=0.4)
    t = np.linspace(0.0, lm.total_time(motion), 50)
    r, p = lm.femur_in_lab(t, motion)
    hip = p + r @ np.array([0.0, motion.hip_distance, 0.0])
    np.testing.assert_allclose(hip, np.broadcast_to(hip[0], hip.shape), atol=1e-9)
    angle = np.arccos(np.clip((np.trace(r, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert angle.max() == pytest.approx(0.4, rel=1e-3)


def test_compose_matches_matrix_products():
    rng = np.random.default_rng(3)
    a = (lm.rotation(rng.normal(size=3), rng.normal(size=4)), rng.normal(size=(4, 3)))
    b = (lm.rotation(rng.normal(size=3), rng.normal(size=4)), rng.normal(size=(4, 3)))
    r, p = lm.compose(a, b)
    x = rng.normal(size=3)
    np.testing.assert_allclose(np.einsum("nij,j->ni", r, x) + p,
                               np.einsum("nij,nj->ni", a[0], np.einsum("nij,j->ni", b[0], x) + b[1])
                               + a[1], atol=1e-12)
