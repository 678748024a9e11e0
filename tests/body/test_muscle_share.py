"""The muscle share: moment arms against finite differences of the path lengths, and the least
squared activation against its closed form."""

import numpy as np
import pytest

from kneeexu.body import describe_body
from kneeexu.body.inverse_dynamics import BodyMotion, generalised_forces, joint_coordinates
from kneeexu.body.kinematics import coordinates, segment_poses
from kneeexu.body.muscle_share import moment_arms, share
from kneeexu.body.muscles import MusclePath, path_lengths
from kneeexu.scenario.body_schema import Body, Knees


@pytest.fixture(scope="module")
def body():
    return describe_body(Body(knees=Knees(right="hinge", left="spherical")))


def _poses(model, angles):
    k = len(next(iter(angles.values())))
    return segment_poses(model, angles, np.broadcast_to(np.eye(3), (k, 3, 3)),
                         np.tile([0.0, 950.0, 0.0], (k, 1)))


def test_moment_arms_are_minus_the_length_change_per_radian(body):
    # A knee extensor over a via point on the thigh, a biarticular hamstring from the pelvis.
    ext = (("thigh_r", (40.0, -200.0, 0.0)), ("thigh_r", (45.0, -380.0, 5.0)),
           ("shank_r", (45.0, -60.0, 0.0)))
    ham = (("pelvis", (-60.0, -40.0, 70.0)), ("shank_r", (-35.0, -50.0, 10.0)))
    paths = (MusclePath("ext", ext, 1000.0, 100.0, 100.0),
             MusclePath("ham", ham, 800.0, 100.0, 100.0))
    names = [n for n, _ in coordinates(body)]
    rng = np.random.default_rng(5)
    base = {n: np.full(8, rng.uniform(-0.3, 0.3)) for n in names}
    poses = _poses(body, base)
    motions = {n: BodyMotion(s.mass, np.asarray(s.com), np.asarray(s.inertia), *poses[n],
                             np.zeros((8, 3)), np.zeros((8, 3))) for n, s in body.segments.items()}
    _, frames = generalised_forces(body, motions, {}, base, [], rate=100.0, cutoff=6.0,
                                   gravity=(0.0, 0.0, 0.0))
    coords = []
    for j in body.joints:
        if j.name in ("hip_r", "knee_r"):
            for k, (name, _) in enumerate(joint_coordinates(j)):
                coords.append((j.name, k, body.subtree(j.child), name))
    arms = moment_arms(paths, {n: p for n, p in poses.items()}, {}, frames,
                       [c[:3] for c in coords])
    h = 1e-6
    for c, (_, _, _, name) in enumerate(coords):
        up = path_lengths(paths, _poses(body, base | {name: base[name] + h}))
        down = path_lengths(paths, _poses(body, base | {name: base[name] - h}))
        for i, m in enumerate(paths):
            expected = -(up[m.name][0] - down[m.name][0]) / (2 * h)
            assert arms[0, c, i] == pytest.approx(expected, abs=1e-4), (m.name, name)
    knee = [c for c, x in enumerate(coords) if x[3] == "knee_r"][0]
    assert abs(arms[0, knee, 0]) > 20.0 and abs(arms[0, knee, 1]) > 10.0   # both cross it


def test_the_share_of_least_squared_activation_follows_the_squared_strengths():
    """Two muscles of arm r and strengths F1, F2 on one joint: least Σ (F/F_max)² with
    r (F1 + F2) = M gives F_i = M F_i,max² / (r Σ F_j,max²); an antagonist stays at 0."""
    arms = np.array([[[50.0, 50.0, -40.0]]])
    f_max = [1000.0, 2000.0, 1500.0]
    forces, unmet = share(arms, np.array([[30000.0]]), f_max)
    np.testing.assert_allclose(forces[0], [120.0, 480.0, 0.0], atol=1e-3)
    assert abs(unmet[0, 0]) < 1e-3


def test_a_moment_beyond_the_muscles_is_left_unmet_and_said():
    arms = np.array([[[50.0, 50.0]]])
    forces, unmet = share(arms, np.array([[200000.0]]), [1000.0, 1000.0])
    np.testing.assert_allclose(forces[0], [1000.0, 1000.0])
    assert unmet[0, 0] == pytest.approx(100000.0, rel=1e-6)
