"""Mesh-contact user-function loads, exercised with a sphere–plane Hertz contact."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from exudyn.rigidBodyUtilities import RotationMatrixX, RotationMatrixY, RotationMatrixZ

from kneeexu.mbs import build, run_dynamic, solver_settings
from kneeexu.mbs.contact_loads import euler_parameter_state
from kneeexu.errors import InputError
from kneeexu.parts import BushingSpec, Parts, MeshContactPairSpec, RigidBodySpec
from kneeexu.tissues import hertz_contact
from kneeexu.units import GRAVITY
from .sphere_plane import SpherePlaneContact

G = -GRAVITY
RADIUS = 10.0  # mm
BALL_MASS = 1e-3  # t (1 kg)
# The ball's reference point sits 20 mm beside its centre (= COM): a contact force applied at
# the reference point without the matching torque would spin the ball.
BALL_CENTRE = np.array([-20.0, 0.0, 0.0])


def _ball(x=0.0, gap=0.1):
    return RigidBodySpec("ball", BALL_MASS, com=tuple(BALL_CENTRE),
                         inertia=np.eye(3) * 0.4 * BALL_MASS * RADIUS ** 2,
                         position=(x + 20.0, RADIUS + gap, 0.0))


class LoggingContact(SpherePlaneContact):
    """Records every evaluated (time-free) state so that repeats can be counted."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.states = []

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        self.states.append(b"".join(np.ascontiguousarray(x).tobytes()
                                    for x in (*pose_a, *pose_b, *vel_a, *vel_b)))
        return super().evaluate(pose_a, pose_b, vel_a, vel_b, want_jacobian)


def test_euler_parameter_state_matches_exudyn_node_output():
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    rot = RotationMatrixZ(0.7) @ RotationMatrixX(-0.4) @ RotationMatrixY(1.2)
    parts = Parts(bodies=(RigidBodySpec("b", 1e-3, inertia=np.diag([1.0, 2.0, 2.5]),
                                            position=(3.0, -2.0, 7.0), rotation=rot,
                                            velocity=(1.0, 2.0, -3.0),
                                            angular_velocity=(4.0, -1.0, 2.5)),))
    h = build(mbs, parts, gravity=(0.0, 0.0, 0.0))
    run_dynamic(mbs, solver_settings(0.05, 1e-3), h)  # move it somewhere non-trivial
    node = h["b"].node
    idx = list(h["b"].coordinates)
    ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
    q = mbs.systemData.GetODE2Coordinates()[idx]
    q_t = mbs.systemData.GetODE2Coordinates_t()[idx]
    p, r, v, w = euler_parameter_state(ref, q, q_t)
    ovt = exu.OutputVariableType
    np.testing.assert_allclose(p, mbs.GetNodeOutput(node, ovt.Position), atol=1e-12)
    np.testing.assert_allclose(r, mbs.GetNodeOutput(node, ovt.RotationMatrix).reshape(3, 3),
                               atol=1e-12)
    np.testing.assert_allclose(v, mbs.GetNodeOutput(node, ovt.Velocity), atol=1e-12)
    np.testing.assert_allclose(w, mbs.GetNodeOutput(node, ovt.AngularVelocity), atol=1e-10)
    assert np.linalg.norm(w) > 1.0


def test_sphere_resting_on_ground_plane_carries_its_weight():
    contact = SpherePlaneContact((0, 0, 0), (0, 1, 0), BALL_CENTRE, RADIUS)
    parts = Parts(bodies=(RigidBodySpec("ground", 0.0, fixed=True), _ball()),
                      contact_pairs=(MeshContactPairSpec("floor", "sphere", "ground", "ball"),))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts={"sphere": contact})
    assert set(h["floor"].loads) == {"force_b", "torque_b"}  # nothing on the fixed ground
    data = run_dynamic(mbs, solver_settings(1.0, 1e-3), h).sensor_data
    weight = BALL_MASS * G
    force = data["floor/force_b"][-1, 1:]
    assert force[1] == pytest.approx(weight, rel=0.02)
    assert force[1] == pytest.approx(weight, rel=1e-4)  # in fact much closer than 2 %
    # Penetration where k·δⁿ = m·g: the centre rests at R − δ.
    p = hertz_contact.CARTILAGE
    delta = (weight / p.stiffness) ** (1.0 / p.exponent)
    centre_y = data["ball/position"][-1, 2] + BALL_CENTRE[1]
    assert centre_y == pytest.approx(RADIUS - delta, abs=1e-4)
    # Torque about the offset reference point is r × F with r = 20 mm sideways: the ball does
    # not spin, so force and torque were applied consistently.
    # r = (−20, −R, 0) mm to the contact point, F = (0, m·g, 0): τ_z = −20·m·g.
    assert data["floor/torque_b"][-1, 3] == pytest.approx(-20.0 * weight, rel=1e-4)
    assert np.abs(data["ball/angular_velocity"][:, 1:]).max() < 1e-9
    assert np.abs(data["ball/rotation"][-1, 1:] - np.eye(3).ravel()).max() < 1e-9


def _plate_and_ball():
    """A plate held by a stiff bushing to the ground, a ball resting on it 30 mm off-centre:
    contact loads act on two moving bodies."""
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    plate = RigidBodySpec("plate", 2e-3, inertia=np.diag([1.0, 2.0, 1.0]) * 2e-3 * 400 / 12)
    k = np.diag([500.0, 500.0, 500.0, 5e7, 5e7, 5e7])
    mount = BushingSpec.at_global_frame("mount", ground, plate, (0, 0, 0), stiffness=k,
                                        damping=0.01 * k)
    parts = Parts(bodies=(ground, plate, _ball(x=30.0)), bushings=(mount,),
                      contact_pairs=(MeshContactPairSpec("top", "sphere", "plate", "ball"),))
    return parts, LoggingContact((0, 0, 0), (0, 1, 0), BALL_CENTRE, RADIUS)


def test_contact_between_two_moving_bodies_balances_on_the_mount():
    parts, contact = _plate_and_ball()
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts={"sphere": contact})
    data = run_dynamic(mbs, solver_settings(1.0, 1e-3), h).sensor_data
    total_weight = (2e-3 + BALL_MASS) * G
    assert data["mount/force"][-1, 2] == pytest.approx(-total_weight, rel=1e-3)
    fa, ta = data["top/force_a"][-1, 1:], data["top/torque_a"][-1, 1:]
    fb = data["top/force_b"][-1, 1:]
    np.testing.assert_allclose(fa, -fb, atol=1e-12)
    assert fb[1] == pytest.approx(BALL_MASS * G, rel=1e-3)
    # The plate's torque about its reference point (the mount) is the ball's weight times the
    # contact point's lever arm, and the bushing holds exactly that.
    contact_x = data["ball/position"][-1, 1] + BALL_CENTRE[0]
    assert ta[2] == pytest.approx(-contact_x * BALL_MASS * G, rel=1e-3)
    assert data["mount/torque"][-1, 3] == pytest.approx(ta[2], rel=1e-3)


def test_each_state_is_evaluated_once_and_shared_by_the_four_loads():
    parts, contact = _plate_and_ball()
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts={"sphere": contact})
    coupling = h["top"].coupling
    # At one state, all four load functions (and the sensors) share a single evaluation.
    t = mbs.systemData.GetTime()
    out = [coupling.load_function(i)(mbs, t, [0.0, 0.0, 0.0]) for i in range(4)]
    assert contact.calls == 1 and coupling.requests == 4
    np.testing.assert_allclose(out[0], -out[2])

    run_dynamic(mbs, solver_settings(0.2, 1e-3), h)
    assert contact.calls == coupling.evaluations
    # Exudyn asks for the loads far more often than there are distinct states...
    assert coupling.requests > 3 * coupling.evaluations
    # ...and no state was evaluated twice within a time step (a repeat across steps is a new
    # time, hence a legitimately new evaluation; allow those few).
    repeats = len(contact.states) - len(set(contact.states))
    assert repeats <= 0.01 * len(contact.states)


def test_loads_depend_on_both_bodies_coordinates(monkeypatch):
    """The declared dependencies reach Exudyn: without them the plate–ball system needs more
    Newton iterations and Jacobian updates (the contact's cross-coupling is missing)."""
    from kneeexu.mbs import model

    def run():
        parts, contact = _plate_and_ball()
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        h = build(mbs, parts, contacts={"sphere": contact})
        report = run_dynamic(mbs, solver_settings(0.04, 1e-3), h)
        return report.newton_iterations, report.jacobians

    declared = run()
    monkeypatch.setattr(model, "finalize_contact_pair",
                        lambda mbs, handle: handle.coupling.finalize(mbs))
    undeclared = run()
    # Measured over 0.3 s: 2124 iterations / 6 Jacobians declared, 5656 / 3871 undeclared.
    assert declared[0] < undeclared[0] and 5 * declared[1] < undeclared[1]


def test_missing_contact_object_is_an_input_error():
    parts = Parts(bodies=(RigidBodySpec("ground", 0.0, fixed=True), _ball()),
                      contact_pairs=(MeshContactPairSpec("floor", "sphere", "ground", "ball"),))
    sc = exu.SystemContainer()
    with pytest.raises(InputError, match="sphere"):
        build(sc.AddSystem(), parts, contacts={})


def test_real_mesh_contact_kernel_through_the_builder():
    """The project's MeshContact (SDF of a slab vs a sphere mesh's vertices, patch mode) plugs
    into the same loads: the ball comes to rest on its weight without spinning."""
    import trimesh

    from kneeexu.contact import MeshContact, build_sdf, vertex_points

    slab = trimesh.creation.box(extents=(60.0, 6.0, 60.0))
    slab.apply_translation((0.0, -3.0, 0.0))  # top face at y = 0
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=RADIUS)
    sdf = build_sdf(slab, spacing=0.5, margin=2.0, band=1.5, cache=False)
    pts, nrm, area, _ = vertex_points(sphere)
    contact = MeshContact(sdf, pts + BALL_CENTRE, nrm, area, hertz_contact.CARTILAGE,
                          mode="patch")
    parts = Parts(bodies=(RigidBodySpec("ground", 0.0, fixed=True), _ball(gap=0.05)),
                      contact_pairs=(MeshContactPairSpec("floor", "mesh", "ground", "ball"),))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts={"mesh": contact})
    data = run_dynamic(mbs, solver_settings(0.5, 1e-3), h).sensor_data
    weight = BALL_MASS * G
    assert data["floor/force_b"][-1, 2] == pytest.approx(weight, rel=0.02)
    assert data["floor/torque_b"][-1, 3] == pytest.approx(-20.0 * weight, rel=0.02)
    assert np.abs(data["ball/angular_velocity"][:, 1:]).max() < 1e-6
