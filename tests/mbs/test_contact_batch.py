"""The batched contact coupling (one ObjectGenericODE2 for all pairs) against the loads
coupling, Exudyn's own loads, finite differences and static equilibrium."""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
import pytest
import trimesh

from kneeexu.mbs import build, run_dynamic, solver_settings
from kneeexu.mbs.contact_batch import numerical_wrench_jacobians
from kneeexu.contact import MeshContact, build_sdf, vertex_points
from kneeexu.errors import InputError
from kneeexu.parts import BushingSpec, Parts, MeshContactPairSpec, RigidBodySpec
from kneeexu.tissues import hertz_contact
from kneeexu.units import GRAVITY
from .sphere_plane import SpherePlaneContact

G = -GRAVITY
RADIUS = 10.0  # mm
BALL_MASS = 1e-3  # t (1 kg)
BALL_CENTRE = np.array([-20.0, 0.0, 0.0])  # COM 20 mm beside the reference point
CHANNELS = ("force_a", "torque_a", "force_b", "torque_b")


def _ball(x=0.0, gap=0.1, **kwargs):
    return RigidBodySpec("ball", BALL_MASS, com=tuple(BALL_CENTRE),
                         inertia=np.eye(3) * 0.4 * BALL_MASS * RADIUS ** 2,
                         position=(x + 20.0, RADIUS + gap, 0.0), **kwargs)


def _plate_and_ball(**ball):
    """A plate on a stiff bushing to the ground and a ball landing on it 30 mm off-centre:
    contact between two moving bodies."""
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    plate = RigidBodySpec("plate", 2e-3, inertia=np.diag([1.0, 2.0, 1.0]) * 2e-3 * 400 / 12)
    k = np.diag([500.0, 500.0, 500.0, 5e7, 5e7, 5e7])
    mount = BushingSpec.at_global_frame("mount", ground, plate, (0, 0, 0), stiffness=k,
                                        damping=0.01 * k)
    return Parts(bodies=(ground, plate, _ball(x=30.0, **ball)), bushings=(mount,),
                     contact_pairs=(MeshContactPairSpec("top", "c", "plate", "ball"),))


@pytest.fixture(scope="module")
def slab_sdf():
    slab = trimesh.creation.box(extents=(100.0, 6.0, 60.0))
    slab.apply_translation((10.0, -3.0, 0.0))  # top face at y = 0
    return build_sdf(slab, spacing=0.5, margin=2.0, band=1.5, cache=False)


def _mesh_ball(sdf, mode="patch", subdivisions=2):
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=RADIUS)
    pts, nrm, area, _ = vertex_points(sphere)
    return MeshContact(sdf, pts + BALL_CENTRE, nrm, area, hertz_contact.CARTILAGE, mode=mode)


def _run(parts, contacts, coupling, end=0.3, step=1e-3, **settings):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts=contacts, contact_coupling=coupling)
    ss = solver_settings(end, step, **settings)
    report = run_dynamic(mbs, ss, h)
    return report, h, mbs


# --- mapping conventions ---------------------------------------------------------------------

@dataclass
class _Wrench:
    force_a: np.ndarray
    torque_a: np.ndarray
    force_b: np.ndarray
    torque_b: np.ndarray
    jacobian: np.ndarray | None = None
    jacobian_velocity: np.ndarray | None = None


class ConstantWrench:
    """A 'contact' that pushes body b with a constant global force at its reference point and a
    constant global torque (and −both on a). Its Jacobian is exactly zero."""

    def __init__(self, force, torque):
        self.force, self.torque = np.asarray(force, float), np.asarray(torque, float)

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        z = np.zeros((12, 12)) if want_jacobian else None
        return _Wrench(-self.force, -self.torque, self.force.copy(), self.torque.copy(), z, z)


def test_force_and_torque_map_like_exudyns_force_and_torque_loads():
    """A free spinning body under a constant force and torque: the batched object's
    generalized forces (F, 2·G(e)ᵀ·T) give the trajectory of LoadForceVector +
    LoadTorqueVector (the loads coupling), and the force pushes the body the right way."""
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    body = RigidBodySpec("b", 1e-3, com=(5.0, 1.0, 0.0), inertia=np.diag([1.0, 2.0, 3.0]) * 1e-2,
                         position=(1.0, 2.0, 3.0), angular_velocity=(1.0, 2.0, 0.5))
    parts = Parts(bodies=(ground, body),
                      contact_pairs=(MeshContactPairSpec("push", "c", "ground", "b"),))
    force, torque = np.array([1.0, -2.0, 0.5]), np.array([30.0, -10.0, 20.0])
    runs = {c: _run(parts, {"c": ConstantWrench(force, torque)}, c, end=0.2, step=2.5e-4,
                    newton_rel_tol=1e-10)[0].sensor_data for c in ("loads", "batched")}
    a, b = runs["loads"], runs["batched"]
    rot = b["b/rotation"][:, 1:]
    assert np.abs(rot - rot[0]).max() > 0.5  # it really turns
    for key in ("b/position", "b/rotation", "b/angular_velocity"):
        scale = np.abs(a[key][:, 1:]).max()
        assert np.abs(a[key][:, 1:] - b[key][:, 1:]).max() < 1e-8 * max(scale, 1.0), key
    # The reference point is not the COM, so only the COM follows the force exactly: p_com(t)
    # = p_com(0) + v_com(0)·t + ½(F/m + g)t², the COM offset rotated by the recorded rotation.
    t = b["b/position"][-1, 0]
    com = b["b/position"][-1, 1:] + rot[-1].reshape(3, 3) @ np.array([5.0, 1.0, 0.0])
    com0 = np.array([1.0, 2.0, 3.0]) + np.array([5.0, 1.0, 0.0])
    # The initial spin moves the COM too: v_com(0) = ω × r_com.
    v0 = np.cross([1.0, 2.0, 0.5], [5.0, 1.0, 0.0])
    accel = force / 1e-3 + np.array([0.0, GRAVITY, 0.0])
    # The rotation's integration error enters through R·r_com: measured 0.06 / 0.018 /
    # 0.005 mm at h = 1 / 0.5 / 0.25 ms (second order). A wrong sign of F would be 20 mm off.
    np.testing.assert_allclose(com, com0 + v0 * t + 0.5 * accel * t * t, rtol=0, atol=0.01)
    # Channels: same keys as the loads coupling (b moves, the ground does not).
    assert np.allclose(b["push/force_b"][:, 1:], force) and np.allclose(
        b["push/torque_b"][:, 1:], torque)
    assert "push/force_a" not in b and "push/force_a" not in a


def _state_in_contact(batch, rng):
    """Object coordinates of the start pose (the ball 0.5 mm into the plate), both bodies
    slightly rotated (the ball's reference point is 20 mm from its centre: 0.003 rad move the
    ball by ~0.06 mm) and moving slowly enough (≲ 1 mm/s at the contact) that the damping
    does not clamp the force of separating points to zero (unit Euler parameters)."""
    from scipy.spatial.transform import Rotation
    q = np.zeros(batch.n)
    q_t = rng.normal(0.0, 0.3, batch.n)
    for j, o in enumerate(batch._offset):
        if o < 0:
            continue
        ref = batch._ref[j]
        quat = Rotation.from_rotvec(rng.normal(0.0, 0.003, 3)).as_quat()  # x, y, z, w
        e_rot = np.r_[quat[3], quat[:3]]
        # Exudyn e0 first; compose the small rotation with the reference orientation.
        w1, v1 = e_rot[0], e_rot[1:]
        w2, v2 = ref[3], ref[4:7]
        e = np.r_[w1 * w2 - v1 @ v2, w1 * v2 + w2 * v1 + np.cross(v1, v2)]
        q[o + 3:o + 7] = e - ref[3:7]
        # ė tangent to the unit sphere, as Exudyn's constraint keeps it; |ω| ~ 0.01 rad/s.
        q_t[o + 3:o + 7] = rng.normal(0.0, 0.003, 4)
        q_t[o + 3:o + 7] -= e * (e @ q_t[o + 3:o + 7])
    return q, q_t


def _dense(trip, n):
    out = np.zeros((n, n))
    np.add.at(out, (trip[:, 0].astype(int), trip[:, 1].astype(int)), trip[:, 2])
    return out


@pytest.mark.parametrize("mode", ["element", "elastic_foundation"])
def test_analytic_jacobian_matches_finite_differences_of_the_generalized_force(slab_sdf, mode):
    """Two moving bodies in contact plus the ball against the fixed ground (mesh pairs) and a
    sphere–plane pair without a Jacobian of its own (the coupling differentiates it) in the
    same batch: the object Jacobian equals −∂f/∂q and −∂f/∂q̇ by central differences (columns
    of Euler parameters tangent to the unit sphere: a radial Δe is no rotation, and the
    constraint of each node removes it)."""
    from kneeexu.tissues import elastic_foundation
    params = hertz_contact.CARTILAGE if mode == "element" else elastic_foundation.CARTILAGE
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=RADIUS)
    pts, nrm, area, _ = vertex_points(sphere)
    ball = MeshContact(slab_sdf, pts + BALL_CENTRE, nrm, area, params, mode=mode,
                       foundation_damping=0.5 if mode != "element" else 0.0)
    parts = _plate_and_ball(gap=-0.5)
    parts = Parts(bodies=parts.bodies, bushings=parts.bushings,
                      contact_pairs=parts.contact_pairs + (
                          MeshContactPairSpec("floor", "c", "ground", "ball"),
                          MeshContactPairSpec("analytic_floor", "sp", "ground", "ball")))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    sphere_plane = SpherePlaneContact((0, 0, 0), (0, 1, 0), BALL_CENTRE, RADIUS)
    h = build(mbs, parts, contacts={"c": ball, "sp": sphere_plane},
              contact_coupling="batched")
    batch = h["top"].coupling.batch
    q, q_t = _state_in_contact(batch, np.random.default_rng(3))
    f0 = batch.generalized_force(q, q_t)
    assert np.abs(f0).max() > 10.0  # in contact
    assert np.count_nonzero(batch.pressure(0)) >= 5
    assert np.abs(batch.last_wrench[2]).max() > 10.0  # the sphere–plane pair pushes too
    n = batch.n
    jq = -_dense(batch.jacobian_triplets(q, q_t, 1.0, 0.0), n)
    jv = -_dense(batch.jacobian_triplets(q, q_t, 0.0, 1.0), n)
    np.testing.assert_allclose(_dense(batch.jacobian_triplets(q, q_t, 0.3, 0.7), n),
                               -(0.3 * jq + 0.7 * jv), rtol=1e-12, atol=1e-9)
    fd_q, fd_v = np.zeros((n, n)), np.zeros((n, n))
    for c in range(n):
        dq = np.zeros(n)
        dq[c] = 1e-6
        fd_q[:, c] = (batch.generalized_force(q + dq, q_t)
                      - batch.generalized_force(q - dq, q_t)) / 2e-6
        dv = np.zeros(n)
        dv[c] = 1e-3
        fd_v[:, c] = (batch.generalized_force(q, q_t + dv)
                      - batch.generalized_force(q, q_t - dv)) / 2e-3
    tangent = np.eye(n)
    for j, o in enumerate(batch._offset):
        if o >= 0:
            e = batch._ref[j, 3:7] + q[o + 3:o + 7]
            e = e / np.linalg.norm(e)
            tangent[o + 3:o + 7, o + 3:o + 7] -= np.outer(e, e)
    scale_q = np.abs(fd_q @ tangent).max()
    assert np.abs(jq @ tangent - fd_q @ tangent).max() < 1e-4 * scale_q
    assert np.abs(jv - fd_v).max() < 1e-6 * np.abs(fd_v).max()
    # The plate–ball coupling blocks are there (not just each body's own block).
    assert np.abs(jq[0:7, 7:14]).max() > 1e-3 * scale_q


def test_floor_pairs_in_one_compiled_call_give_each_floor_contacts_own_numbers():
    """Two feet's floor contacts and a sphere–plane pair in one batch: every floor pair's
    wrench and Jacobians are its own FloorContact.evaluate's (to round-off), including a pair
    whose spheres hold anchors from a commit and a pair ramped in at half scale."""
    from kneeexu.contact.floor import FloorContact
    from kneeexu.tissues.hertz_contact import FOOT_GROUND
    corners = np.array([[x, -RADIUS + 0.4 * (x > 0), z] for x in (-30.0, 30.0)
                        for z in (-15.0, 15.0)])
    floors = {"heel": FloorContact(corners, 2.0, FOOT_GROUND),
              "ball": FloorContact(corners[:3] * 0.5, [2.0, 3.0, 2.5],
                                   [FOOT_GROUND, FOOT_GROUND, hertz_contact.CARTILAGE])}
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    bodies = (ground, _ball(gap=-1.0), RigidBodySpec("foot", 1e-3, inertia=np.eye(3) * 0.1,
                                                     position=(5.0, 5.0, 2.0)))
    parts = Parts(bodies=bodies, contact_pairs=(
        MeshContactPairSpec("heel", "heel", "ground", "ball"),
        MeshContactPairSpec("sp", "sp", "ground", "ball"),
        MeshContactPairSpec("ball_of_foot", "ball", "ground", "foot")))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    sphere_plane = SpherePlaneContact((0, 0, 0), (0, 1, 0), BALL_CENTRE, RADIUS)
    h = build(mbs, parts, contacts={**floors, "sp": sphere_plane}, contact_coupling="batched")
    batch = h["heel"].coupling.batch
    q, q_t = _state_in_contact(batch, np.random.default_rng(5))
    batch.evaluate(q, q_t)   # the body states, for the commit below
    b = batch._pair_b[0]
    floors["heel"].commit((batch._pos[b].copy(), batch._rot[b].copy()),
                          (batch._vel[b].copy(), batch._omega[b].copy()))
    assert np.isfinite(floors["heel"].anchors).any()
    floors["ball"].scale = 0.5
    wrench, jac, jacv = batch.evaluate(q, q_t, True)
    for row, name in ((0, "heel"), (2, "ball")):
        a, b = batch._pair_a[row], batch._pair_b[row]
        r = floors[name].evaluate((batch._pos[a], batch._rot[a]), (batch._pos[b], batch._rot[b]),
                                  (batch._vel[a], batch._omega[a]),
                                  (batch._vel[b], batch._omega[b]), want_jacobian=True)
        assert np.abs(r.force_b).max() > 1.0   # in contact
        # The same law; only the floor torque's sum is associated differently (round-off).
        np.testing.assert_allclose(wrench[row], np.concatenate(
            [r.force_a, r.torque_a, r.force_b, r.torque_b]), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(jac[row], r.jacobian, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(jacv[row], r.jacobian_velocity, rtol=1e-9, atol=1e-6)
    assert np.abs(wrench[1]).max() > 10.0   # the sphere–plane pair, still in its own loop
    np.testing.assert_array_equal(batch.evaluate(q, q_t), wrench)


def test_numerical_fallback_jacobian_of_a_contact_without_one():
    """Central differences in global increments reproduce the mesh kernel's analytic
    Jacobians (the fallback used for contact objects that give none, e.g. sphere–plane)."""
    sdf = build_sdf(trimesh.creation.box(extents=(60.0, 6.0, 60.0)), spacing=0.5, margin=2.0,
                    band=1.5, cache=False)
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=RADIUS)
    pts, nrm, area, _ = vertex_points(sphere)
    mc = MeshContact(sdf, pts, nrm, area, hertz_contact.CARTILAGE, mode="element")
    pa, ra = np.array([0.3, -0.2, 0.1]), np.eye(3)
    pb, rb = np.array([0.0, 3.0 + RADIUS - 0.25, 0.0]), np.eye(3)
    va, wa = np.array([0.1, 0.0, -0.2]), np.array([0.01, 0.0, 0.02])
    vb, wb = np.array([0.5, -3.0, 0.2]), np.array([0.1, -0.2, 0.05])
    res = mc.evaluate((pa, ra), (pb, rb), (va, wa), (vb, wb), True)
    jac, jacv = numerical_wrench_jacobians(mc, pa, ra, pb, rb, va, wa, vb, wb)
    assert np.abs(jac - res.jacobian).max() < 1e-4 * np.abs(res.jacobian).max()
    assert np.abs(jacv - res.jacobian_velocity).max() < 1e-6 * np.abs(
        res.jacobian_velocity).max()


# --- same trajectories as the loads coupling -------------------------------------------------

def _compare(parts, make_contact, end=0.3, keys=("ball/position", "ball/rotation",
                                                   "plate/position")):
    """Run both couplings with a tight Newton tolerance and compare the recorded channels.

    The two couplings solve the same equations with different Newton Jacobians (numerical
    load Jacobian vs analytic), so their iterates differ within the Newton tolerance, and a
    contact (in patch mode a change of the deepest point) can amplify that over a run. For the
    mesh ball in patch mode the largest position difference over 0.25 s was 1e-3 / 1.5e-5 /
    7.8e-7 mm at relative tolerance 1e-6 / 1e-8 / 1e-10: it scales with the tolerance, so it
    is convergence, not a different model. At 1e-10, 1e-6 of the motion bounds it.
    """
    runs = {}
    for coupling in ("loads", "batched"):
        report, h, _ = _run(parts, {"c": make_contact()}, coupling, end=end,
                            newton_rel_tol=1e-10)
        runs[coupling] = report.sensor_data
    a, b = runs["loads"], runs["batched"]
    assert set(a) == set(b)  # same channels
    for key in keys:
        assert a[key].shape == b[key].shape
        worst = np.abs(a[key][:, 1:] - b[key][:, 1:]).max()
        motion = np.abs(a[key][:, 1:] - a[key][0, 1:]).max()
        assert motion > 0.0
        assert worst <= 1e-6 * max(motion, 1.0), (key, worst, motion)
    return a, b


def test_sphere_plane_between_moving_bodies_same_trajectory_as_loads():
    a, b = _compare(_plate_and_ball(velocity=(20.0, -5.0, 10.0),
                                    angular_velocity=(0.0, 1.0, 2.0)),
                    lambda: SpherePlaneContact((0, 0, 0), (0, 1, 0), BALL_CENTRE, RADIUS))
    fb = b["top/force_b"][:, 1:]
    assert np.abs(fb - a["top/force_b"][:, 1:]).max() < 1e-5 * np.abs(fb).max()
    assert np.abs(fb[:, 1]).max() > 5.0  # the ball landed


def test_real_mesh_pair_between_moving_bodies_same_trajectory_as_loads(slab_sdf):
    """A 162-vertex icosphere's points against the slab's SDF (patch mode)."""
    a, b = _compare(_plate_and_ball(gap=0.05, velocity=(5.0, 0.0, -3.0),
                                    angular_velocity=(0.5, 0.0, 1.0)),
                    lambda: _mesh_ball(slab_sdf, "patch"), end=0.25)
    for key in ("top/force_a", "top/torque_a", "top/force_b", "top/torque_b"):
        scale = np.abs(a[key][:, 1:]).max()
        assert scale > 0.0
        assert np.abs(a[key][:, 1:] - b[key][:, 1:]).max() < 1e-4 * scale, key


# --- statics ---------------------------------------------------------------------------------

def test_mesh_ball_at_rest_on_the_mount_balances_every_load(slab_sdf):
    # 642 points: the 162-point ball touches on 2 vertices and keeps rocking on them.
    report, h, mbs = _run(_plate_and_ball(gap=0.05),
                          {"c": _mesh_ball(slab_sdf, "element", subdivisions=3)},
                          "batched", end=0.6)
    d = report.sensor_data
    weight = BALL_MASS * G
    assert d["top/force_b"][-1, 2] == pytest.approx(weight, rel=1e-3)
    np.testing.assert_allclose(d["top/force_a"][-1, 1:], -d["top/force_b"][-1, 1:], atol=1e-12)
    assert d["mount/force"][-1, 2] == pytest.approx(-(2e-3 + BALL_MASS) * G, rel=1e-3)
    # The plate's contact torque about its reference point = the bushing's reaction torque.
    assert d["mount/torque"][-1, 3] == pytest.approx(d["top/torque_a"][-1, 3], rel=2e-3)
    # The ball's torque about its offset reference point: its weight's moment, so no spin.
    assert d["top/torque_b"][-1, 3] == pytest.approx(-20.0 * weight, rel=2e-3)
    assert np.abs(d["ball/angular_velocity"][-100:, 1:]).max() < 1e-3
    batch = h["top"].coupling.batch
    # The analytic Jacobian replaced Exudyn's numerical one: one force evaluation per Newton
    # iteration (+ the initial record and accelerations), not n = 14 more per Jacobian.
    assert batch.jacobian_evaluations == report.jacobians
    assert batch.evaluations <= report.newton_iterations + 2 * report.steps_taken + 5
    assert batch.sensor_misses <= 1  # every record reused the step's last residual


def test_analytic_and_exudyn_numerical_object_jacobian_agree(slab_sdf):
    """Same trajectory and Newton convergence with Exudyn differentiating the object itself,
    which costs ≥ n extra force evaluations per Jacobian."""
    parts = _plate_and_ball(gap=0.05, velocity=(5.0, 0.0, -3.0))
    out = {}
    for coupling in ("batched", "batched_numerical"):
        report, h, _ = _run(parts, {"c": _mesh_ball(slab_sdf, "element")}, coupling, end=0.1)
        out[coupling] = (report, h["top"].coupling.batch)
    (ra, ba), (rn, bn) = out["batched"], out["batched_numerical"]
    pa, pn = ra.sensor_data["ball/position"][:, 1:], rn.sensor_data["ball/position"][:, 1:]
    assert np.abs(pa - pn).max() < 1e-5
    assert bn.jacobian_evaluations == 0 and ba.jacobian_evaluations == ra.jacobians
    assert bn.evaluations - rn.newton_iterations >= 14 * rn.jacobians
    # Exudyn's sign convention for jacobianUserFunction (−∂f/∂q of a right-hand-side force):
    # right, Newton converges as with Exudyn's own Jacobian (582 iterations, 5 Jacobians here);
    # with the sign flipped it took 33,101 iterations and 8,625 Jacobians.
    assert ra.newton_iterations <= 1.05 * rn.newton_iterations
    assert ra.jacobians <= rn.jacobians + 1


def test_unknown_coupling_is_an_input_error():
    with pytest.raises(InputError, match="coupling"):
        build(exu.SystemContainer().AddSystem(), _plate_and_ball(),
              contacts={"c": ConstantWrench(np.zeros(3), np.zeros(3))},
              contact_coupling="fast")
