"""Grood–Suntay joint coordinates: angles, order, signs and translations for a right knee."""

from __future__ import annotations

import numpy as np
import pytest

from kneeexu.kinematics.grood_suntay import (JointFrames, jcs_rotation, rot_x, rot_y, rot_z)

ORIGIN = np.array([0.0, 21.0, 0.0])  # a flexion-axis point, mm
FEMUR = (np.zeros(3), np.eye(3))


def _frames(tibia_rotation=np.eye(3), tibia_position=np.zeros(3), femur=FEMUR):
    return JointFrames.aligned_at(femur, (tibia_position, tibia_rotation), ORIGIN)


def _move(rel_rotation, about=ORIGIN, shift=np.zeros(3), rot0=np.eye(3), pos0=np.zeros(3)):
    """Tibia pose after rotating it rigidly by ``rel_rotation`` (global) about ``about`` and
    shifting it by ``shift`` [mm], from its imaging pose (pos0, rot0)."""
    return rel_rotation @ (pos0 - about) + about + shift, rel_rotation @ rot0


@pytest.mark.parametrize("angle", [-0.2, 0.3, 1.2, 2.0])
def test_pure_flexion_about_the_axis_recovers_its_angle_and_no_translation(angle):
    frames = _frames()
    # Flexion is a rotation about -z (the KneeModel's flexion axis direction).
    p, r = _move(rot_z(-angle))
    q = frames.coordinates(*FEMUR, p, r)
    assert q.flexion[0] == pytest.approx(angle, abs=1e-12)
    for k in ("adduction", "internal_rotation", "lateral", "anterior", "proximal"):
        assert getattr(q, k)[0] == pytest.approx(0.0, abs=1e-10), k


@pytest.mark.parametrize("name,rotation", [("adduction", rot_x), ("internal_rotation", rot_y)])
@pytest.mark.parametrize("angle", [-0.4, 0.25])
def test_pure_secondary_rotations_recover_their_angle(name, rotation, angle):
    q = _frames().coordinates(*FEMUR, *_move(rotation(angle)))
    assert getattr(q, name)[0] == pytest.approx(angle, abs=1e-12)
    others = {"flexion", "adduction", "internal_rotation"} - {name}
    for k in others:
        assert getattr(q, k)[0] == pytest.approx(0.0, abs=1e-12), k


def test_signs_follow_the_anatomy_of_a_right_knee():
    """Checked on points of the tibia, not on the formula: x anterior, y superior, z lateral."""
    frames = _frames()
    distal = ORIGIN + np.array([0.0, -300.0, 0.0])   # ankle end of the tibia
    anterior = ORIGIN + np.array([30.0, -20.0, 0.0])  # tibial tuberosity side

    def moved(point, r):
        return r @ (point - ORIGIN) + ORIGIN

    # Flexion moves the ankle posteriorly (-x).
    r = jcs_rotation(0.5, 0.0, 0.0)
    assert moved(distal, r)[0] < -100 and frames.coordinates(*FEMUR, *_move(r)).flexion[0] > 0
    # Adduction (varus) moves the ankle medially (-z for a right knee).
    r = jcs_rotation(0.0, 0.1, 0.0)
    assert moved(distal, r)[2] < -20 and frames.coordinates(*FEMUR, *_move(r)).adduction[0] > 0
    # Internal rotation turns the anterior face medially (-z).
    r = jcs_rotation(0.0, 0.0, 0.2)
    assert moved(anterior, r)[2] < -5
    assert frames.coordinates(*FEMUR, *_move(r)).internal_rotation[0] > 0


def test_composed_rotations_recover_all_three_angles_in_order():
    rng = np.random.default_rng(3)
    a = np.column_stack([rng.uniform(-0.2, 2.1, 20), rng.uniform(-0.4, 0.4, 20),
                         rng.uniform(-0.6, 0.6, 20)])
    poses = [_move(jcs_rotation(*x)) for x in a]
    q = _frames().coordinates(*FEMUR, np.array([p for p, _ in poses]),
                              np.array([r for _, r in poses]))
    np.testing.assert_allclose(np.column_stack([q.flexion, q.adduction, q.internal_rotation]),
                               a, atol=1e-12)
    # The reverse order (tibial axis first) is a different joint pose: its angles differ.
    f, ad, ie = 1.0, 0.3, 0.5
    r_rev = rot_y(ie) @ rot_x(ad) @ rot_z(-f)
    qr = _frames().coordinates(*FEMUR, *_move(r_rev))
    # (here the adduction even changes sign: 1.006, -0.266, 0.518 rad)
    assert qr.adduction[0] == pytest.approx(-0.2664, abs=1e-3)
    assert abs(qr.flexion[0] - f) > 5e-3 and abs(qr.internal_rotation[0] - ie) > 1e-2


def test_flexion_is_measured_about_the_femoral_axis_whatever_the_tibial_rotation():
    """Rotating the tibia about its own long axis never changes flexion or adduction."""
    frames = _frames()
    for ie in np.linspace(-0.6, 0.6, 7):
        q = frames.coordinates(*FEMUR, *_move(jcs_rotation(0.9, 0.15, ie)))
        assert q.flexion[0] == pytest.approx(0.9, abs=1e-12)
        assert q.adduction[0] == pytest.approx(0.15, abs=1e-12)


def test_known_translations():
    frames = _frames()
    # No rotation: the JCS axes are the global ones.
    q = frames.coordinates(*FEMUR, *_move(np.eye(3), shift=np.array([2.0, -3.0, 1.5])))
    assert (q.anterior[0], q.proximal[0], q.lateral[0]) == pytest.approx((2.0, -3.0, 1.5))
    # 90 deg flexion: the tibial long axis points anteriorly; a shift along it is proximal.
    r = jcs_rotation(np.pi / 2, 0.0, 0.0)
    shift = 4.0 * (r @ np.array([0.0, 1.0, 0.0]))
    q = frames.coordinates(*FEMUR, *_move(r, shift=shift))
    assert shift[0] == pytest.approx(4.0)
    assert (q.proximal[0], q.anterior[0], q.lateral[0]) == pytest.approx((4.0, 0.0, 0.0),
                                                                          abs=1e-12)
    # Adducted: the axes are not orthogonal; the components rebuild the shift.
    r = jcs_rotation(0.4, 0.3, -0.2)
    shift = np.array([1.0, 2.0, -3.0])
    q = frames.coordinates(*FEMUR, *_move(r, shift=shift))
    e1 = np.array([0.0, 0.0, 1.0])
    e3 = r @ np.array([0.0, 1.0, 0.0])
    e2 = np.cross(e3, e1) / np.linalg.norm(np.cross(e3, e1))
    np.testing.assert_allclose(q.lateral[0] * e1 + q.anterior[0] * e2 + q.proximal[0] * e3,
                               shift, atol=1e-12)
    assert abs(e1 @ e3) > 0.2  # the case really tests a non-orthogonal basis


def test_body_frames_not_aligned_with_the_anatomy_give_the_same_coordinates():
    """Body frames of any orientation: only the motion from the imaging pose counts."""
    rot0 = rot_x(0.3) @ rot_y(-1.1) @ rot_z(0.7)   # tibia body frame at the imaging pose
    pos0 = np.array([5.0, -40.0, 3.0])
    femur_rot = rot_y(0.4) @ rot_x(-0.2)           # femur frame, moved as a whole
    femur_pos = np.array([10.0, 20.0, -5.0])
    frames = _frames(rot0, pos0)
    assert frames.coordinates(*FEMUR, pos0, rot0).flexion[0] == pytest.approx(0.0, abs=1e-12)
    angles = (1.1, -0.12, 0.35)
    shift = np.array([0.5, -1.0, 2.0])
    p, r = _move(jcs_rotation(*angles), shift=shift, rot0=rot0, pos0=pos0)
    reference = frames.coordinates(*FEMUR, p, r)
    # Move femur and tibia together rigidly: nothing relative changes.
    q = frames.coordinates(femur_pos, femur_rot, femur_rot @ p + femur_pos, femur_rot @ r)
    for k, v in q.as_dict().items():
        assert v[0] == pytest.approx(getattr(reference, k)[0], abs=1e-10), k
    assert (q.flexion[0], q.adduction[0], q.internal_rotation[0]) == pytest.approx(angles)


def test_frames_about_a_tilted_flexion_axis_measure_rotation_about_that_axis():
    """A flexion axis a few degrees off -z (as a measured transepicondylar axis would be)."""
    from kneeexu.knee.geometry import rotation_about
    direction = np.array([0.05, -0.08, -1.0])
    direction /= np.linalg.norm(direction)
    frames = JointFrames.about_flexion_axis(FEMUR, (np.zeros(3), np.eye(3)), ORIGIN, direction)
    for angle in (0.3, 1.5):
        q = frames.coordinates(*FEMUR, *_move(rotation_about(direction, angle)))
        assert q.flexion[0] == pytest.approx(angle, abs=1e-12)
        assert q.adduction[0] == pytest.approx(0.0, abs=1e-12)
        assert q.internal_rotation[0] == pytest.approx(0.0, abs=1e-12)
    # With the global axes instead, the same motion leaks into the secondary angles.
    q = _frames().coordinates(*FEMUR, *_move(rotation_about(direction, 1.5)))
    assert abs(q.internal_rotation[0]) > 0.02
