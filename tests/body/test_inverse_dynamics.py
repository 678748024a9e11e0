"""Inverse dynamics against closed forms: a swinging pendulum's torque, and a posed body's
static joint torques against the virtual work of gravity and a ground force (which checks the
Cardan chains' axes through the forward kinematics)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kneeexu.body import describe_body
from kneeexu.body.ellipsoid import Ellipsoid
from kneeexu.body.inverse_dynamics import (BodyMotion, PointLoad, generalised_forces, lowpass,
                                           root_residual)
from kneeexu.body.kinematics import coordinates, point_positions, segment_poses
from kneeexu.body.model import BodyModel, Joint, Segment
from kneeexu.errors import InputError
from kneeexu.scenario.body_schema import Body, Knees
from kneeexu.units import GRAVITY

G = np.array([0.0, GRAVITY, 0.0])   # mm/s², down


def _pendulum_model(mass, arm, inertia):
    seg = dict(ellipsoid=Ellipsoid((10.0, 10.0, 10.0)))
    base = Segment("base", (0.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), np.eye(3), **seg)
    rod = Segment("rod", (0.0, 0.0, 0.0), mass, (0.0, -arm, 0.0), np.diag([1.0, 1.0, inertia]),
                  **seg)
    return BodyModel("pendulum", "base", {"base": base, "rod": rod},
                     (Joint("hinge", "revolute", "base", "rod", (0.0, 0.0, 0.0),
                            axes=((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))),))


def test_a_swinging_pendulum_needs_its_inertia_and_gravity_torque():
    mass, arm, inertia = 2e-3, 250.0, 40.0      # 2 kg at 250 mm, 40 t·mm² about its CoM
    model = _pendulum_model(mass, arm, inertia)
    rate = 1000.0
    t = np.arange(0.0, 2.0, 1.0 / rate)
    amp, w = 0.6, 2 * np.pi * 1.2
    q, qd, qdd = amp * np.sin(w * t), amp * w * np.cos(w * t), -amp * w * w * np.sin(w * t)
    k = len(t)
    still = BodyMotion(1.0, np.zeros(3), np.eye(3), np.broadcast_to(np.eye(3), (k, 3, 3)),
                       np.zeros((k, 3)), np.zeros((k, 3)), np.zeros((k, 3)))
    rod = BodyMotion(mass, np.array([0.0, -arm, 0.0]), np.diag([1.0, 1.0, inertia]),
                     Rotation.from_rotvec(np.outer(q, [0, 0, 1])).as_matrix(), np.zeros((k, 3)),
                     np.zeros((k, 3)), np.outer(qd, [0, 0, 1]))
    tau, frames = generalised_forces(model, {"base": still, "rod": rod}, {}, {"hinge": q}, [],
                                     rate=rate, cutoff=20.0, gravity=G)
    expected = (inertia + mass * arm ** 2) * qdd - mass * GRAVITY * arm * np.sin(q)
    inner = slice(300, -300)   # away from the filter's ends
    np.testing.assert_allclose(tau["hinge"][inner], expected[inner],
                               atol=2e-3 * np.abs(expected).max())
    np.testing.assert_allclose(frames["hinge"][1][0], np.tile([0, 0, 1.0], (k, 1)))


def test_a_foot_lifting_off_leaves_no_moment_where_its_centre_of_pressure_is_undefined():
    """A force straight below a joint 2 m from the lab origin has no moment about it; when the
    foot lifts off, the plates' centre of pressure becomes NaN while the filtered force still
    runs down. Filtering the force and its moment alike, the joint feels nothing then either
    (a point taken as 0 would give the force a 2 m lever)."""
    model = _pendulum_model(1e-12, 0.0, 1e-12)
    rate, k = 1000.0, 2000
    t = np.arange(k) / rate
    still = BodyMotion(1.0, np.zeros(3), np.eye(3), np.broadcast_to(np.eye(3), (k, 3, 3)),
                       np.tile([2000.0, 0.0, 0.0], (k, 1)), np.zeros((k, 3)), np.zeros((k, 3)))
    rod = BodyMotion(1e-12, np.zeros(3), np.eye(3) * 1e-12, still.rotation, still.position,
                     np.zeros((k, 3)), np.zeros((k, 3)))
    on = t < 1.0
    force = np.where(on[:, None], [0.0, 700.0, 0.0], 0.0)
    point = np.where(on[:, None], [2000.0, -500.0, 0.0], np.nan)   # NaN once unloaded
    tau, _ = generalised_forces(model, {"base": still, "rod": rod}, {}, {"hinge": np.zeros(k)},
                                [PointLoad("rod", force, point)], rate=rate, cutoff=6.0,
                                gravity=G)
    assert np.abs(tau["hinge"]).max() < 1e-3   # N·mm


@pytest.fixture(scope="module")
def body():
    return describe_body(Body(knees=Knees(right="hinge", left="spherical")))


def _static_motions(model, poses, k):
    return {name: BodyMotion(seg.mass, np.asarray(seg.com), np.asarray(seg.inertia),
                             poses[name][0], poses[name][1], np.zeros((k, 3)), np.zeros((k, 3)))
            for name, seg in model.segments.items()}


def _poses(model, angles, k):
    root_r = np.broadcast_to(Rotation.from_rotvec([0.05, 0.3, -0.1]).as_matrix(), (k, 3, 3))
    root_t = np.tile([10.0, 950.0, 5.0], (k, 1))
    return segment_poses(model, {n: np.full(k, v) for n, v in angles.items()}, root_r, root_t)


def test_static_torques_are_the_virtual_work_of_gravity_and_a_ground_force(body):
    """At rest, each coordinate's torque τ_k balances the generalised forces of gravity and of
    a ground force F at a point r on the foot: τ_k = −Σ m g·∂c/∂q_k − F·∂r/∂q_k, the
    derivatives by finite differences of the forward kinematics."""
    rng = np.random.default_rng(3)
    names = [n for n, _ in coordinates(body)]
    angles = {n: float(rng.uniform(-0.4, 0.4)) for n in names}
    k = 64
    foot = "rear_foot_r"
    point = np.array([30.0, -40.0, 5.0])   # on the foot, its frame
    force = np.array([40.0, 500.0, -15.0])
    poses = _poses(body, angles, k)
    at = point_positions(poses, foot, point)
    load = PointLoad(foot, np.tile(force, (k, 1)), at)
    tau, _ = generalised_forces(body, _static_motions(body, poses, k), {}, {
        n: np.full(k, v) for n, v in angles.items()}, [load], rate=100.0, cutoff=6.0, gravity=G)

    def work(q):   # Σ m g·c + F·r: its derivative is the applied generalised force
        p = _poses(body, q, 1)
        w = sum(seg.mass * G @ point_positions(p, n, seg.com)[0]
                for n, seg in body.segments.items())
        return w + force @ point_positions(p, foot, point)[0]

    h = 1e-6
    checked = 0
    for n in names:
        applied = (work(angles | {n: angles[n] + h}) - work(angles | {n: angles[n] - h})) / (2 * h)
        assert tau[n][k // 2] == pytest.approx(-applied, abs=1e-3 * (abs(applied) + 1e3)), n
        checked += abs(applied) > 1e3
    assert checked > 10   # most coordinates carry a torque here


def test_a_coordinate_whose_subtree_holds_no_load_only_carries_its_subtrees_weight(body):
    names = [n for n, _ in coordinates(body)]
    poses = _poses(body, {n: 0.0 for n in names}, 8)
    tau, frames = generalised_forces(body, _static_motions(body, poses, 8), {}, {}, [],
                                     rate=100.0, cutoff=6.0, gravity=G)
    # Standing straight, the left hip's flexion carries the moment of the whole leg's weight
    # about the hip centre, about the hip's flexion axis.
    leg = body.subtree("thigh_l")
    centre, axes = frames["hip_l"]
    m = sum(np.cross(point_positions(poses, s, body.segments[s].com) - centre,
                     body.segments[s].mass * -G) for s in leg)
    assert tau["hip_l_flexion"] == pytest.approx(np.einsum("ki,ki->k", axes[0], m), rel=1e-9)


def test_a_cutoff_above_half_the_rate_is_refused():
    with pytest.raises(InputError, match="half the record rate"):
        lowpass(np.zeros((20, 3)), 100.0, 60.0)


def test_a_body_at_rest_on_its_weight_under_its_centre_of_mass_leaves_no_residual(body):
    names = [n for n, _ in coordinates(body)]
    k = 16
    poses = _poses(body, {n: 0.1 for n in names}, k)
    motions = _static_motions(body, poses, k)
    mass = sum(s.mass for s in body.segments.values())
    com = sum(s.mass * point_positions(poses, n, s.com) for n, s in body.segments.items()) / mass
    floor = com.copy()
    floor[:, 1] = 0.0
    load = PointLoad("rear_foot_r", np.tile([0.0, -mass * GRAVITY, 0.0], (k, 1)), floor)
    force, moment = root_residual(body, motions, [load], rate=100.0, cutoff=6.0, gravity=G)
    assert np.abs(force).max() < 1e-6
    assert np.abs(moment).max() < 1e-6
    # Without the floor the root needs the whole weight, up, and its moment about the root.
    force, moment = root_residual(body, motions, [], rate=100.0, cutoff=6.0, gravity=G)
    np.testing.assert_allclose(force, np.tile([0.0, -mass * GRAVITY, 0.0], (k, 1)), atol=1e-9)
    np.testing.assert_allclose(moment, np.cross(com - poses["pelvis"][1], force), atol=1e-6)
