"""Contact kernel: closed-form sphere cases, compiled vs numpy, Jacobians vs finite differences,
action = −reaction."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from kneeexu.contact import MeshContact, build_sdf
from kneeexu.contact import kernel
from kneeexu.errors import InputError
from kneeexu.tissues import elastic_foundation, hertz_contact
from kneeexu.tissues.elastic_foundation import ElasticFoundationParams
from kneeexu.tissues.hertz_contact import HertzParams

from .shapes import exact_sphere_sdf, plane_mesh, plane_points, rot, spherical_cap, wrench

R = 20.0  # mm, sphere radius
I3, Z3 = np.eye(3), np.zeros(3)
STILL = (Z3, Z3)
HERTZ = hertz_contact.CARTILAGE  # k = 327 N/mm^2.07, B_max = 5 N·s/mm, d_max = 0.1 mm


@pytest.fixture(scope="module")
def sphere_sdf():
    return exact_sphere_sdf(R, spacing=0.5, band=2.0)


@pytest.fixture(scope="module")
def sphere_mesh_sdf():
    mesh = trimesh.creation.icosphere(subdivisions=4, radius=R)
    return build_sdf(mesh, spacing=0.5, margin=2.0, band=2.0, cache=False)


def _sphere_above_plane(depth):
    """Pose of the sphere (body A) whose lowest point is ``depth`` below the plane z = 0."""
    return (np.array([0.0, 0.0, R - depth]), I3)


# --- closed-form cases -----------------------------------------------------------------------

def test_patch_sphere_on_plane_is_hertz_at_the_deepest_point(sphere_sdf):
    pts, nrm, area = plane_points(6.0, 0.25)
    mc = MeshContact(sphere_sdf, pts, nrm, area, HERTZ, mode="patch")
    depth = 0.4
    res = mc.evaluate(_sphere_above_plane(depth), (Z3, I3), STILL, STILL)
    deepest = res.penetration.max()
    assert deepest == pytest.approx(depth, abs=0.005)  # trilinear error of a R = 20 mm sphere
    f = float(hertz_contact.force(deepest, 0.0, HERTZ))
    # The patch depth is a soft maximum (kernel.PATCH_SOFTNESS τ): a little below the deepest δ,
    # by up to a few τ where many points lie within τ of it, as near a sphere's apex.
    f_low = float(hertz_contact.force(deepest - 3 * kernel.PATCH_SOFTNESS, 0.0, HERTZ))
    assert f_low <= np.linalg.norm(res.force_b) <= f * (1 + 1e-12)
    # Closed form with the geometric depth: F = kδⁿ, error n·Δδ/δ from the interpolation.
    assert f == pytest.approx(HERTZ.stiffness * depth ** HERTZ.exponent, rel=0.03)
    # Direction −z up to the trilinear gradient's error, O(h/R) = 0.025 at worst per point: the
    # points on grid planes take the one-sided gradient of the cell above, a bias the δ-weighted
    # mean does not cancel (measured 0.009 rad).
    assert np.arccos(-res.force_b[2] / np.linalg.norm(res.force_b)) < 0.02
    assert res.region_centre[0] == pytest.approx([0.0, 0.0, 0.0], abs=0.02)
    assert res.force_a == pytest.approx(-res.force_b, abs=0.0)

    # Approaching at 2 mm/s adds B_max·δ̇ (δ > d_max, so the damping is fully ramped in).
    res_v = mc.evaluate(_sphere_above_plane(depth), (Z3, I3), STILL, (np.array([0, 0, 2.0]), Z3))
    damping = -res_v.force_b[2] - np.linalg.norm(res.force_b)
    assert damping == pytest.approx(HERTZ.damping_max * 2.0, rel=1e-3)  # |∇d| = 1 ± 1e-3
    # Separating fast enough, the clamp leaves no pulling force.
    res_s = mc.evaluate(_sphere_above_plane(depth), (Z3, I3), STILL, (np.array([0, 0, -1e4]), Z3))
    assert np.all(res_s.force_b == 0.0) and np.all(np.isnan(res_s.region_centre))


def test_element_mode_sums_per_point_hertz_forces(sphere_sdf):
    pts, nrm, area = plane_points(6.0, 0.25)
    mc = MeshContact(sphere_sdf, pts, nrm, area, HERTZ, mode="element")
    depth = 0.4
    res = mc.evaluate(_sphere_above_plane(depth), (Z3, I3), STILL, STILL)
    rho2 = pts[:, 0] ** 2 + pts[:, 1] ** 2
    dist = np.sqrt(rho2 + (R - depth) ** 2)
    delta = np.maximum(R - dist, 0.0)  # exact penetration of each point (along the radius)
    assert np.abs(res.penetration - delta).max() < 0.005
    # Each point pushes along its radius: vertical share (R − depth)/dist.
    expected_fz = np.sum(HERTZ.stiffness * delta ** HERTZ.exponent * (R - depth) / dist)
    print(f"\nelement mode: {np.count_nonzero(res.penetration)} points, "
          f"F = {-res.force_b[2]:.1f} N "
          f"(closed form {expected_fz:.1f} N); patch law at the same depth "
          f"{HERTZ.stiffness * depth ** HERTZ.exponent:.1f} N")
    # The per-point depths carry the ≤ 0.005 mm interpolation error; most force comes from
    # points 0.2–0.4 mm deep, so n·0.005/0.2 ≈ 5 % bounds the relative force error.
    assert -res.force_b[2] == pytest.approx(expected_fz, rel=0.05)
    law = hertz_contact.force(res.penetration, 0.0, HERTZ)
    assert np.linalg.norm(res.point_force, axis=1) == pytest.approx(law, rel=1e-12, abs=1e-12)
    assert res.pressure == pytest.approx(law / area, rel=1e-12, abs=1e-12)


def test_elastic_foundation_sphere_indentation_matches_pi_k_r_delta2_over_h():
    """Rigid sphere (R = 100 mm, an OPEN cap mesh) indenting a bed of springs by δ = 0.2 mm:
    penetration δ − ρ²/2R at radius ρ, F = ∫ (M/h)(δ − ρ²/2R) 2πρ dρ = π M R δ² / h."""
    radius, depth = 100.0, 0.2
    params = ElasticFoundationParams(youngs_modulus=5.0, poissons_ratio=0.45, thickness=3.0)
    cap = spherical_cap(radius, 9.0, 0.5)
    mc = MeshContact.from_meshes(cap, plane_mesh(9.0, 0.25), params, mode="elastic_foundation",
                                 sdf_kwargs=dict(spacing=0.5, margin=2.0, band=2.0, cache=False))
    res = mc.evaluate((np.array([0.0, 0.0, -depth]), I3), (Z3, I3), STILL, STILL)
    modulus = elastic_foundation.foundation_modulus(params)
    closed = np.pi * modulus * radius * depth ** 2 / params.thickness
    print(f"\nelastic foundation: F = {-res.force_b[2]:.2f} N, closed form {closed:.2f} N, "
          f"contact area {mc.contact_area(res):.1f} mm² (π·2Rδ = {np.pi * 2 * radius * depth:.1f})")
    # Paraboloid vs sphere and radial vs vertical depth: O(δ/R, a²/R²) ≈ 0.4 %; midpoint
    # sampling of the pressure cone on a 0.25 mm grid and the cap's faceting: < 0.5 %.
    assert -res.force_b[2] == pytest.approx(closed, rel=0.01)
    assert res.pressure == pytest.approx(
        elastic_foundation.pressure(res.penetration, params), rel=1e-12, abs=1e-12)
    thick = MeshContact.from_meshes(cap, plane_mesh(9.0, 0.25), params, mode="elastic_foundation",
                                    thickness=2.0 * params.thickness,
                                    sdf_kwargs=dict(spacing=0.5, margin=2.0, band=2.0, cache=False))
    res2 = thick.evaluate((np.array([0.0, 0.0, -depth]), I3), (Z3, I3), STILL, STILL)
    assert res2.force_b == pytest.approx(0.5 * res.force_b, rel=1e-12)


# --- general configuration: compiled = numpy, Jacobians, balance ------------------------------

MODES = {
    "patch": HERTZ,
    "element": HertzParams(stiffness=327.0, exponent=2.07, damping_max=5.0),
    "elastic_foundation": ElasticFoundationParams(),
}


def _general_case(sdf, mode):
    """Sphere A and a tilted 2-region plane B, both moving and rotated; ~0.3 mm overlap."""
    pts, nrm, area = plane_points(6.0, 0.3)
    labels = (pts[:, 0] > 0.7).astype(np.int64)
    Ra, Rb = rot([0.1, 0.05, -0.2]), rot([-0.02, 0.03, 0.1])
    pb = np.array([3.0, -2.0, 5.0])
    bottom = pb + Rb @ np.array([0.4, -0.3, 0.0])  # a point of B's plane
    # Put A's centre R − 0.3 mm above that point along B's normal, then move A's reference
    # point 7 mm off its centre so that torques about p_A are not trivial.
    centre = bottom + (R - 0.3) * (Rb @ np.array([0.0, 0.0, 1.0]))
    offset = np.array([2.0, -7.0, 1.0])
    pose_a = (centre - Ra @ offset, Ra)
    mc_a = MeshContact(_shifted(sdf, offset), pts, nrm, area, MODES[mode], mode=mode,
                       labels=labels, foundation_damping=0.2)
    vel_a = (np.array([1.0, 2.0, -30.0]), np.array([0.1, 0.2, 0.3]))
    vel_b = (np.array([0.5, -1.0, 2.0]), np.array([-0.1, 0.2, 0.05]))
    return mc_a, pose_a, (pb, Rb), vel_a, vel_b


def _shifted(sdf, offset):
    """The same field with A's reference point moved to −offset from the sphere centre."""
    from kneeexu.contact.sdf import SignedDistanceField
    return SignedDistanceField(origin=sdf.origin + offset, spacing=sdf.spacing,
                               values=sdf.values, band=sdf.band)


def _perturbed(pose, du, dtheta):
    p, r = pose
    return (p + du, rot(dtheta) @ r)


@pytest.mark.parametrize("mode", list(MODES))
def test_compiled_equals_numpy_reference(sphere_mesh_sdf, mode):
    mc, pa, pb, va, vb = _general_case(sphere_mesh_sdf, mode)
    fast = mc.evaluate(pa, pb, va, vb, want_jacobian=True)
    ref = mc.evaluate_numpy(pa, pb, va, vb, want_jacobian=True)
    assert np.count_nonzero(fast.pressure) > 50
    assert np.all(np.isfinite(fast.region_centre))
    for name in ("force_a", "torque_a", "force_b", "torque_b", "penetration", "pressure",
                 "point_force", "region_force", "region_centre", "jacobian", "jacobian_velocity"):
        a, b = getattr(fast, name), getattr(ref, name)
        scale = max(np.abs(b).max(), 1e-300)
        assert np.abs(a - b).max() <= 1e-9 * scale, name


@pytest.mark.parametrize("mode", list(MODES))
def test_jacobians_match_central_differences(sphere_mesh_sdf, mode):
    """Analytic 12×12 pose and velocity Jacobians vs central differences.

    The analytic Jacobian differentiates the computed forces with the field's direction (the
    interpolated nodal gradient, continuous) standing in for the trilinear value's gradient in
    ∂δ/∂x, and the direction's symmetrised derivative for the Hessian: on this 0.5 mm grid
    around a 6 mm sphere that costs 0.1–0.9 % of the largest entry (measured). 2 % leaves room
    for that and still catches any missing term: the normal's rotation contributes 7–30 % of
    the largest entry. The velocity Jacobian has no field derivatives and stays exact (1e-6).
    """
    mc, pa, pb, va, vb = _general_case(sphere_mesh_sdf, mode)
    res = mc.evaluate(pa, pb, va, vb, want_jacobian=True)
    h = 1e-6

    def w_pose(q):
        return wrench(mc.evaluate(_perturbed(pa, q[0:3], q[3:6]), _perturbed(pb, q[6:9], q[9:12]),
                                  va, vb))

    def w_vel(q):
        return wrench(mc.evaluate(pa, pb, (va[0] + q[0:3], va[1] + q[3:6]),
                                  (vb[0] + q[6:9], vb[1] + q[9:12])))

    for fn, analytic, tol in ((w_pose, res.jacobian, 2e-2), (w_vel, res.jacobian_velocity, 1e-6)):
        fd = np.stack([(fn(h * e) - fn(-h * e)) / (2 * h) for e in np.eye(12)], axis=1)
        err = np.abs(fd - analytic).max()
        assert err <= tol * np.abs(fd).max(), (mode, err, np.abs(fd).max())
    assert np.array_equal(res.jacobian_a_wrt_b, res.jacobian[0:6, 6:12])


@pytest.mark.parametrize("mode", list(MODES))
def test_action_equals_reaction_and_point_forces_add_up(sphere_mesh_sdf, mode):
    mc, (pa, Ra), (pb, Rb), va, vb = _general_case(sphere_mesh_sdf, mode)
    res = mc.evaluate((pa, Ra), (pb, Rb), va, vb)
    scale = np.abs(res.force_b).max()
    assert scale > 1.0
    assert res.force_a == pytest.approx(-res.force_b, abs=1e-12 * scale)
    lever = np.abs(pb - pa).max() + 10.0
    assert res.torque_a + res.torque_b + np.cross(pb - pa, res.force_b) == pytest.approx(
        np.zeros(3), abs=1e-12 * scale * lever)
    x = pb + mc.points @ Rb.T
    assert res.point_force.sum(axis=0) == pytest.approx(res.force_b, rel=1e-12, abs=1e-12 * scale)
    assert res.region_force.sum(axis=0) == pytest.approx(res.force_b, rel=1e-12,
                                                          abs=1e-12 * scale)
    # In patch mode too: the δ-shares of F_r have the moment of F_r at the centre of pressure.
    assert np.cross(x - pb, res.point_force).sum(axis=0) == pytest.approx(
        res.torque_b, rel=1e-9, abs=1e-9 * scale * lever)


def test_back_facing_and_distant_points_carry_no_force(sphere_sdf):
    pts, nrm, area = plane_points(6.0, 0.25)
    flipped = MeshContact(sphere_sdf, pts, -nrm, area, HERTZ, mode="element")
    res = flipped.evaluate(_sphere_above_plane(0.4), (Z3, I3), STILL, STILL, want_jacobian=True)
    assert np.all(res.force_b == 0.0) and np.all(res.penetration == 0.0)
    far = MeshContact(sphere_sdf, pts, nrm, area, HERTZ, mode="patch")
    res = far.evaluate((np.array([0, 0, 500.0]), I3), (Z3, I3), STILL, STILL, want_jacobian=True)
    assert np.all(res.force_b == 0.0) and np.all(res.jacobian == 0.0)
    assert np.all(np.isnan(res.region_centre))


def test_bad_inputs_are_input_errors(sphere_sdf):
    pts, nrm, area = plane_points(1.0, 0.5)
    with pytest.raises(InputError, match="mode"):
        MeshContact(sphere_sdf, pts, nrm, area, HERTZ, mode="lumped")
    with pytest.raises(InputError, match="areas"):
        MeshContact(sphere_sdf, pts, nrm, 0.0 * area, HERTZ)
    with pytest.raises(InputError, match="labels"):
        MeshContact(sphere_sdf, pts, nrm, area, HERTZ, labels=-np.ones(len(pts), dtype=int))
    with pytest.raises(InputError, match="lack a field"):
        MeshContact(sphere_sdf, pts, nrm, area, ElasticFoundationParams(), mode="patch")
    mc = MeshContact(sphere_sdf, pts, nrm, area, HERTZ)
    with pytest.raises(InputError, match="pose_b"):
        mc.evaluate((Z3, I3), (Z3, np.eye(4)), STILL, STILL)


# --- batched evaluation: several pairs per call, fixed bodies, reused buffers ------------------

def _state_arrays(*bodies):
    """pos, rot, vel, omega (n, ...) of bodies given as ((p, R), (v, ω))."""
    pos = np.array([p for (p, _), _ in bodies])
    rot = np.array([r for (_, r), _ in bodies])
    vel = np.array([v for _, (v, _) in bodies])
    omega = np.array([w for _, (_, w) in bodies])
    return pos, rot, vel, omega


def _pairs_outputs(n_points, n_regions, n_pairs):
    """Output arrays for kernel.evaluate_pairs, filled with garbage that must be overwritten."""
    return (np.full((n_pairs, 12), 7.0), np.full(n_points, 7.0), np.full(n_points, 7.0),
            np.full((n_points, 3), 7.0), np.full((n_regions, 3), 7.0),
            np.full((n_regions, 3), 7.0), np.full((n_pairs, 12, 12), 7.0),
            np.full((n_pairs, 12, 12), 7.0))


@pytest.mark.parametrize("mode", list(MODES))
def test_a_fixed_body_leaves_the_other_bodys_jacobian_block_unchanged(sphere_mesh_sdf, mode):
    """With body A or B marked fixed the kernel skips that body's rows and columns: they are
    zero, and the moving body's block equals the full Jacobian's exactly (same sums); forces are
    unchanged."""
    mc, pa, pb, va, vb = _general_case(sphere_mesh_sdf, mode)
    full = mc.evaluate(pa, pb, va, vb, want_jacobian=True)
    args = mc.kernel_args(pa, pb, va, vb, True)
    state = _state_arrays((pa, va), (pb, vb))
    n, r = len(mc.points), mc.n_regions
    for moving_a, moving_b in ((True, False), (False, True), (False, False)):
        tables = kernel.pair_tables([args], [0], [1], [moving_a], [moving_b])
        out = _pairs_outputs(n, r, 1)
        kernel.evaluate_pairs(*tables, *state, True, kernel.make_workspace(n, r), *out)
        assert np.array_equal(out[0][0], wrench(full))
        assert np.array_equal(out[2], full.pressure) and np.array_equal(out[3], full.point_force)
        keep = [i for i in range(12) if (moving_a if i < 6 else moving_b)]
        drop = [i for i in range(12) if i not in keep]
        for got, want in ((out[6][0], full.jacobian), (out[7][0], full.jacobian_velocity)):
            assert np.array_equal(got[np.ix_(keep, keep)], want[np.ix_(keep, keep)])
            assert np.all(got[drop, :] == 0.0) and np.all(got[:, drop] == 0.0)
            if keep:  # the kept block is not trivially zero
                assert np.abs(got[np.ix_(keep, keep)]).max() > 1e-3 * np.abs(want).max()


def test_pairs_in_one_call_equal_single_evaluations(sphere_mesh_sdf, sphere_sdf):
    """Three pairs (two sharing A's grid, one with another grid; all three modes; two regions
    each) over three bodies in one evaluate_pairs call give each pair's own results, bit for bit,
    including its slice of the concatenated point and region outputs."""
    cases = [_general_case(sphere_mesh_sdf, m) for m in MODES]
    contacts = [c[0] for c in cases]
    # The third pair uses the other (exact-sphere) grid: same geometry, different values.
    c2 = contacts[2]
    contacts[2] = MeshContact(_shifted(sphere_sdf, np.array([2.0, -7.0, 1.0])), c2.points,
                              c2.normals, c2.areas, MODES["elastic_foundation"],
                              mode="elastic_foundation", labels=c2.labels, foundation_damping=0.2)
    _, pa, pb, va, vb = cases[0]  # all cases share the poses of _general_case
    shared_b = (pb, vb)
    third = ((pa[0] + 0.05, pa[1]), (va[0], -va[1]))  # another A for the third pair
    state = _state_arrays((pa, va), shared_b, third)
    args = [c.kernel_args(pa, pb, va, vb, True) for c in contacts]
    tables = kernel.pair_tables(args, [0, 0, 2], [1, 1, 1], [True] * 3, [True] * 3)
    assert tables[0].size == sphere_mesh_sdf.values.size + sphere_sdf.values.size  # stored once
    n = sum(len(c.points) for c in contacts)
    r = sum(c.n_regions for c in contacts)
    out = _pairs_outputs(n, r, 3)
    kernel.evaluate_pairs(*tables, *state, True, kernel.make_workspace(n, 2), *out)
    s = ro = 0
    for i, (c, (pose_a, vel_a)) in enumerate(zip(contacts, [(pa, va), (pa, va), third])):
        one = c.evaluate(pose_a, pb, vel_a, vb, want_jacobian=True)
        e, re = s + len(c.points), ro + c.n_regions
        assert np.count_nonzero(one.pressure) > 50
        assert np.array_equal(out[0][i], wrench(one))
        for got, want in ((out[1][s:e], one.penetration), (out[2][s:e], one.pressure),
                          (out[3][s:e], one.point_force), (out[4][ro:re], one.region_force),
                          (out[5][ro:re], one.region_centre), (out[6][i], one.jacobian),
                          (out[7][i], one.jacobian_velocity)):
            assert np.array_equal(got, want, equal_nan=True)
        s, ro = e, re


@pytest.mark.parametrize("mode", list(MODES))
def test_reused_work_buffers_keep_no_state_between_evaluations(sphere_mesh_sdf, mode):
    """A contact reuses its work buffers: an evaluation after others (in contact, with and
    without Jacobian, out of contact) equals the same evaluation on a fresh object."""
    mc, pa, pb, va, vb = _general_case(sphere_mesh_sdf, mode)
    deeper = (pa[0] - 0.1 * (pb[1] @ np.array([0.0, 0.0, 1.0])), pa[1])
    mc.evaluate(deeper, pb, va, vb, want_jacobian=True)
    mc.evaluate((pa[0] + 500.0, pa[1]), pb, va, vb, want_jacobian=True)
    again = mc.evaluate(pa, pb, va, vb, want_jacobian=True)
    fresh, *_ = _general_case(sphere_mesh_sdf, mode)
    ref = fresh.evaluate(pa, pb, va, vb, want_jacobian=True)
    for name in ("force_a", "torque_a", "force_b", "torque_b", "penetration", "pressure",
                 "point_force", "region_force", "region_centre", "jacobian",
                 "jacobian_velocity"):
        assert np.array_equal(getattr(again, name), getattr(ref, name), equal_nan=True), name
