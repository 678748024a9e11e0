"""The knee description on both knees: bodies, bundles, meniscus joints, contacts, quadriceps."""

import dataclasses
import math

import numpy as np
import pytest
import trimesh

from kneeexu import scenario
from kneeexu.anatomy.mass_properties import mass_properties
from kneeexu.anatomy.meniscus_wedges import section_meniscus
from kneeexu.errors import InputError
from kneeexu.knee import (SOURCE_BUNDLES, body_poses, describe_knee, ligament_lengths,
                          meniscus_joint_table)
from kneeexu.knee.bundles import (LENHART_LEFT_OUT, default_bundle_lines, lenhart_bundle_lines,
                                  lenhart_bundle_report, read_smith2019)
from kneeexu.knee.geometry import default_knee, lenhart2015
from kneeexu.knee.menisci import wedge_section
from kneeexu.paths import PROJECT_ROOT
from kneeexu.tissues import blankevoort1991 as bv
from kneeexu.tissues.meniscus_matrix import stiffness_matrix
from kneeexu.units import DENSITY_MENISCUS

SCENARIO = PROJECT_ROOT / "scenarios" / "knee_passive_flexion.yaml"
SCENARIO_LENHART = PROJECT_ROOT / "scenarios" / "knee_passive_flexion_lenhart.yaml"
SCENARIO_LENHART_LITERATURE = (PROJECT_ROOT / "scenarios"
                               / "knee_passive_flexion_lenhart_literature.yaml")
ZERO = (np.zeros(3), np.zeros(3))
FLEXION = np.radians(np.arange(0.0, 121.0, 5.0))


@pytest.fixture(scope="module")
def default_geometry():
    return default_knee()


@pytest.fixture(scope="module")
def default_model(default_geometry):
    return describe_knee(scenario.load(SCENARIO), default_geometry)


@pytest.fixture(scope="module")
def lenhart_geometry(jam_knee):
    return lenhart2015(data_dir=jam_knee)


@pytest.fixture(scope="module")
def lenhart_model(lenhart_geometry):
    return describe_knee(scenario.load(SCENARIO_LENHART), lenhart_geometry)


@pytest.fixture(params=["default", "lenhart"])
def knee(request):
    """(geometry, model) of each knee."""
    return (request.getfixturevalue(f"{request.param}_geometry"),
            request.getfixturevalue(f"{request.param}_model"))


# ------------------------------------------------------------------------------------- counts


def test_default_knee_counts(default_model):
    m = default_model
    assert {k: len(v) for k, v in m.wedges.items()} == {"medial": 19, "lateral": 25}
    assert len(m.parts.bodies) == 3 + 44
    assert len(m.parts.bushings) == 18 + 24
    assert len(m.parts.ligaments) == 26
    assert len(m.parts.contact_pairs) == 2 + 1 + 1 + 2 * 44  # + the tibial spines


def test_counts_are_consistent_on_both_knees(knee, sections):
    geometry, m = knee
    n = {side: len(sections[(m.source, side)]) for side in ("medial", "lateral")}
    assert {k: len(v) for k, v in m.wedges.items()} == n
    wedges = sum(n.values())
    assert [b.name for b in m.parts.bodies[:3]] == ["femur", "tibia", "patella"]
    assert m.parts.bodies[0].fixed and not any(b.fixed for b in m.parts.bodies[1:])
    assert len(m.parts.bodies) == 3 + wedges
    assert len(m.parts.bushings) == wedges - 2
    assert [s.name for s in m.parts.ligaments] == list(SOURCE_BUNDLES)
    assert dict(m.bundle_groups) == {b: (b,) for b in SOURCE_BUNDLES}
    assert all(len(v) == 2 for v in m.meniscal_contacts.values())
    spines = 1 if m.source == "default" else 0  # the Lenhart scenario turns its pair off
    assert len(m.parts.contact_pairs) == len(m.contacts) == 3 + spines + 2 * wedges
    assert m.tibiofemoral_contacts == ("tibiofemoral_medial", "tibiofemoral_lateral")
    assert m.patellofemoral_contact == "patellofemoral"


# ------------------------------------------------------------------------------------- bodies


def test_bone_bodies_keep_the_mesh_frame_and_carry_the_com(knee):
    geometry, m = knee
    for name in ("tibia", "patella"):
        spec = m.parts.body(name)
        mp = mass_properties(geometry.surface(f"{name}_bone").mesh, 1.08e-9)
        pose = geometry.reference_poses[name]
        assert np.allclose(spec.position, pose.translation)
        assert np.allclose(spec.rotation, pose.rotation)
        assert np.allclose(spec.com, mp.com) and np.isclose(spec.mass, mp.mass)
    assert any("proximal tibia only" in n for n in m.notes) == (m.source == "lenhart2015")


def test_wedge_masses_sum_to_the_meniscus_and_sit_at_their_com(knee):
    geometry, m = knee
    bodies = {b.name: b for b in m.parts.bodies}
    for side, names in m.wedges.items():
        mesh = geometry.surface(f"meniscus_{side}").mesh
        whole = mass_properties(mesh, DENSITY_MENISCUS)
        assert math.isclose(sum(bodies[n].mass for n in names), whole.mass, rel_tol=1e-9)
        # Mass-weighted wedge positions give the meniscus's centre of mass.
        pose = geometry.reference_poses[f"meniscus_{side}"]
        com = sum(bodies[n].mass * np.asarray(bodies[n].position) for n in names) / whole.mass
        assert np.allclose(com, pose.apply(whole.com[None])[0], atol=1e-6)
        assert all(bodies[n].com == (0.0, 0.0, 0.0) for n in names)


# ------------------------------------------------------------------------------------- ligaments


def test_bundle_lengths_positive_and_l0_is_the_imaging_length(knee):
    geometry, m = knee
    lengths = ligament_lengths(m)
    for lig in m.parts.ligaments:
        assert lengths[lig.name] > 0
        if lig.name in m.bundle_imaging_lengths:
            assert math.isclose(lengths[lig.name], m.bundle_imaging_lengths[lig.name],
                                rel_tol=1e-12)
    # The source's rule: the imaging pose, no reference strain.
    path = SCENARIO if m.source == "default" else SCENARIO_LENHART
    zero = {n: {"reference_strain": 0} for n in SOURCE_BUNDLES}
    source = describe_knee(scenario.load(path, overrides={"ligaments": {
        "l0_pose": "imaging", "l0_rule": "imaging", "bundles": zero}}), geometry)
    for lig in source.parts.ligaments:
        if lig.name in SOURCE_BUNDLES:
            assert math.isclose(lig.l0, lengths[lig.name], rel_tol=1e-12)
    sc = scenario.load(SCENARIO)
    assert {lig.name: lig.stiffness for lig in m.parts.ligaments
            if lig.name in SOURCE_BUNDLES} == {k: b.stiffness for k, b in sc.ligaments.bundles.items()}
    ligs = {lig.name: lig for lig in m.parts.ligaments}
    assert ligs["ACL_AM"].stiffness == 6200.0 and ligs["AIML"].stiffness == 200.0


@pytest.fixture(scope="module")
def default_sweep(default_model):
    return [ligament_lengths(default_model, body_poses(default_model, a)) for a in FLEXION]


def test_flexion_lengthens_the_pcl_and_shortens_the_acl_am(default_sweep):
    at = {round(math.degrees(a)): L for a, L in zip(FLEXION, default_sweep)}
    for pcl in ("PCL_AL", "PCL_PM"):
        assert at[90][pcl] > at[0][pcl] + 3.0
    # ACL_AM is the near-isometric bundle: it shortens only a little by 90 deg (Kato et al. 2012:
    # AM 37 -> 35 mm, about 5 %), so a relative criterion rather than a fixed 3 mm.
    assert at[90]["ACL_AM"] < 0.95 * at[0]["ACL_AM"]
    # Bodies not carried by the tibia keep their distances to the femur.
    assert at[90]["MPFL_1"] == pytest.approx(at[0]["MPFL_1"])
    assert at[90]["MA"] == pytest.approx(at[0]["MA"])  # horn: tibia to a wedge on the tibia


def test_l0_rules_and_a_slack_bundle_carries_no_force(default_geometry, default_sweep):
    longest = max(L["ACL_AM"] for L in default_sweep)
    overrides = {"ligaments": {"l0_pose": "imaging",
                               "bundles": {"ACL_AM": {"l0": f"{longest + 0.5} mm"},
                                           "PCL_AL": {"reference_strain": 0.05}}}}
    m = describe_knee(scenario.load(SCENARIO, overrides=overrides), default_geometry)
    ligs = {lig.name: lig for lig in m.parts.ligaments}
    imaging = m.bundle_imaging_lengths
    assert ligs["ACL_AM"].l0 == pytest.approx(longest + 0.5)
    assert ligs["PCL_AL"].l0 == pytest.approx(imaging["PCL_AL"] / 1.05)
    lengths = np.array([L["ACL_AM"] for L in default_sweep])
    acl = ligs["ACL_AM"]
    assert np.all(bv.force(lengths, 0.0, acl.l0, acl.stiffness, acl.eps1) == 0.0)
    # The same bundle at its imaging l0 is taut somewhere in the sweep (so the check can fail),
    # and PCL_AL, pre-strained by 5 %, already pulls at the imaging pose.
    assert bv.force(lengths, 0.0, imaging["ACL_AM"] * 0.95, acl.stiffness, acl.eps1).max() > 0
    pcl = ligs["PCL_AL"]
    assert bv.force(imaging["PCL_AL"], 0.0, pcl.l0, pcl.stiffness, pcl.eps1) > 0


def test_horns_attach_to_the_wedge_holding_their_meniscus_point(knee, sections):
    geometry, m = knee
    poses = body_poses(m)
    lines = (default_bundle_lines(geometry) if m.source == "default"
             else lenhart_bundle_lines(geometry)[0])
    ligs = {s.name: s for s in m.parts.ligaments}
    x_of = {}
    for name in ("MA", "MP", "LA", "LP", "AIML"):
        lig, line = ligs[name], lines[name]
        for att, body, point in ((line.origin, lig.body_a, lig.point_a),
                                 (line.insertion, lig.body_b, lig.point_b)):
            pos, rot = poses[body]
            world = pos + rot @ np.asarray(point)
            # Re-attached, the point has not moved.
            want = geometry.reference_poses[att.body].apply(att.point[None])[0]
            assert np.allclose(world, want, atol=1e-9)
            if not att.body.startswith("meniscus_"):
                assert body == att.body
                continue
            side = att.body.split("_")[1]
            assert body in m.wedges[side]
            # Nearest wedge by mesh distance agrees (within a millimetre) with the sector pick.
            wedges = sections[(m.source, side)]
            dist = [np.linalg.norm(w.mesh.vertices - att.point, axis=1).min() for w in wedges]
            assert dist[m.wedges[side].index(body)] <= min(dist) + 1.0
            x_of[name] = poses[body][0][0]
            if name != "AIML":  # horns sit at an end of the C
                k, n = m.wedges[side].index(body), len(m.wedges[side])
                assert k in (0, 1, n - 2, n - 1), (name, k, n)
    assert x_of["MA"] > x_of["MP"] and x_of["LA"] > x_of["LP"]  # anterior horns anterior


@pytest.fixture(scope="module")
def sections(request):
    """Wedges of each knee's menisci, (knee source, side) -> list, as describe_knee cuts them."""
    out = {}
    for name in ("default", "lenhart"):
        try:
            g = request.getfixturevalue(f"{name}_geometry")
        except pytest.skip.Exception:
            continue
        for side in ("medial", "lateral"):
            out[(g.source, side)] = section_meniscus(g.surface(f"meniscus_{side}").mesh)
    return out


# ------------------------------------------------------------------------------------- menisci


def test_meniscus_matrices_are_spd_with_proportional_damping(knee):
    _, m = knee
    sc = scenario.load(SCENARIO)
    for spec in m.parts.bushings:
        k, c = np.asarray(spec.stiffness), np.asarray(spec.damping)
        assert np.allclose(k, k.T) and np.linalg.eigvalsh(k).min() > 0
        side = spec.body_a.split("_")[1]
        assert np.allclose(c, sc.knee.menisci[side].damping_ratio * k)
        # The joint frame is one frame seen from both wedges (a proper rotation).
        ra, rb = np.asarray(spec.rotation_a), np.asarray(spec.rotation_b)
        assert np.isclose(np.linalg.det(ra), 1.0) and np.isclose(np.linalg.det(rb), 1.0)
    rows = meniscus_joint_table(m)
    assert len(rows) == len(m.parts.bushings)
    for r in rows:
        side = r["joint"].split("_")[1]
        e, g = (sc.knee.menisci[side].youngs_circumferential, sc.knee.menisci[side].shear_modulus)
        assert r["k_theta"] == pytest.approx(e * r["A"] / r["L"])
        assert r["k_r"] == pytest.approx(g * r["A"] / r["L"])
        assert r["tk_r"] == pytest.approx(e * r["I_r"] / r["L"])
        # Neighbouring 10° wedges: L is about the centroid arc of 10°.
        assert 1.0 < r["L"] < 6.0


def test_explicit_meniscus_matrix_replaces_the_derived_one(default_geometry):
    explicit = {"name": "explicit", "k_theta": "900 N/mm", "k_r": "300 N/mm", "k_z": "400 N/mm",
                "k_theta_r": "50 N/mm", "tk_theta": "2000 N*mm/rad", "tk_r": "1500 N*mm/rad",
                "tk_z": "2500 N*mm/rad"}
    sc = scenario.load(SCENARIO, overrides={"knee": {"menisci": {"medial": {"matrix": explicit}}}})
    m = describe_knee(sc, default_geometry)
    want = stiffness_matrix(sc.knee.menisci["medial"].matrix)
    med = [b for b in m.parts.bushings if b.body_a.startswith("meniscus_medial")]
    lat = [b for b in m.parts.bushings if b.body_a.startswith("meniscus_lateral")]
    assert med and all(np.allclose(b.stiffness, want) for b in med)
    assert not any(np.allclose(b.stiffness, want) for b in lat)


def test_wedge_section_of_a_rectangular_ring_matches_beam_theory():
    """4 mm (radial) x 3 mm (axial) ring at 30 mm: A = 12 mm², I_r = w h³/12 = 9 mm⁴,
    I_z = h w³/12 = 16 mm⁴, within the curvature bias (k/r)² the docstring states."""
    r0, r1, h = 28.0, 32.0, 3.0
    ring = trimesh.creation.annulus(r_min=r0, r_max=r1, height=h, sections=720)
    wedges = section_meniscus(ring, axis=(0, 0, 1), reference=(1, 0, 0))
    assert len(wedges) == 36
    s = wedge_section(wedges[5])
    w, bias = r1 - r0, (16.0 / 12.0) / 30.0 ** 2  # (k / r_c)²
    assert s.centroid_radius == pytest.approx(30.0, rel=2 * bias)
    assert s.area == pytest.approx(w * h, rel=2 * bias)
    assert s.i_r == pytest.approx(w * h ** 3 / 12, rel=2 * bias)
    assert s.i_z == pytest.approx(h * w ** 3 / 12, rel=4 * bias)
    assert s.arc_length == pytest.approx(30.0 * math.radians(10.0), rel=2 * bias)


# ------------------------------------------------------------------------------------- contacts


def test_every_contact_evaluates_at_the_reference_pose(knee):
    _, m = knee
    poses = body_poses(m)
    for pair in m.parts.contact_pairs:
        res = m.contacts[pair.contact].evaluate(poses[pair.body_a], poses[pair.body_b], ZERO, ZERO)
        for v in (res.force_a, res.torque_a, res.force_b, res.torque_b, res.pressure):
            assert np.all(np.isfinite(v)), pair.name
        assert np.allclose(res.force_a, -res.force_b)
    # The model reports whether the meshes overlap before any motion (the default knee is built
    # with a 0.1 mm tibiofemoral gap; the Lenhart menisci overlap the offset femoral cartilage).
    note = next(n for n in m.notes if n.startswith("contact at the reference pose: "))
    assert ("none carries force" in note) == (m.source == "default")


def test_contact_sides_points_and_patellar_grid(knee, sections):
    geometry, m = knee
    pairs = {p.name: p for p in m.parts.contact_pairs}
    med, lat = (m.contacts[n].points for n in m.tibiofemoral_contacts)
    assert med[:, 2].max() < 0 < lat[:, 2].min()  # z lateral, tibia frame
    for n in m.tibiofemoral_contacts:
        assert (pairs[n].body_a, pairs[n].body_b) == ("femur", "tibia")
        assert m.contacts[n].mode == "patch" and m.contacts[n].n_regions == 1
    pf = m.contacts[m.patellofemoral_contact]
    assert pf.mode == "element" and np.array_equal(pf.areas, m.patellar_element_areas)
    assert 60 <= len(pf.points) <= 200  # 3 mm cells on a ~1000-1500 mm² facet
    assert np.all(pf.normals[:, 0] < 0)  # the patellar elements face the femur (posterior)
    bodies = {b.name: b for b in m.parts.bodies}
    for wedge, (to_femur, to_tibia) in m.meniscal_contacts.items():
        assert (pairs[to_femur].body_a, pairs[to_tibia].body_a) == ("femur", "tibia")
        rot = np.asarray(bodies[wedge].rotation)
        axial = rot[:, 2]  # wedge z axis = meniscus axial (superior)
        up = m.contacts[to_femur].normals @ rot.T @ axial
        down = m.contacts[to_tibia].normals @ rot.T @ axial
        assert up.min() > 0.3 and down.max() < -0.3
        # The points are the wedge mesh's own vertices, carried by the wedge body.
        side = wedge.split("_")[1]
        mesh = sections[(m.source, side)][m.wedges[side].index(wedge)].mesh
        pose = geometry.reference_poses[f"meniscus_{side}"]
        for name in (to_femur, to_tibia):
            world = m.contacts[name].points @ rot.T + np.asarray(bodies[wedge].position)
            local = (world - pose.translation) @ pose.rotation
            d = np.linalg.norm(local[:, None, :] - mesh.vertices[None, :, :], axis=2).min(axis=1)
            assert d.max() < 1e-9


# ------------------------------------------------------------------------------------- quadriceps


def test_quadriceps_lines_pull_the_patella_proximally(knee):
    _, m = knee
    assert [q.name for q in m.quadriceps] == ["rectus_femoris", "vastus_medialis",
                                               "vastus_lateralis", "vastus_intermedius"]
    pos, rot = body_poses(m)["patella"]
    for q in m.quadriceps:
        assert q.force == 7.5
        d = np.asarray(q.origin) - (pos + rot @ np.asarray(q.point))
        d /= np.linalg.norm(d)
        assert d[1] > 0.9, q.name  # mostly superior
    by = {q.name: q for q in m.quadriceps}
    assert by["vastus_medialis"].origin[2] < by["vastus_lateralis"].origin[2]


# ------------------------------------------------------------------------------------- mapping


def test_lenhart_mapping_report_lists_merged_and_left_out_strands(jam_knee, lenhart_geometry,
                                                                  lenhart_model):
    smith = read_smith2019(jam_knee)
    rows = lenhart_bundle_report(smith, lenhart_geometry)
    seen = [s for r in rows for s in r.strands]
    assert sorted(seen) == sorted(lig.name for lig in smith.ligaments)  # each strand once
    merged = {r.bundle: r.strands for r in rows if r.bundle}
    assert list(merged) == list(SOURCE_BUNDLES)
    assert merged["ACL_AM"] == tuple(f"ACLam{i}" for i in range(1, 7))
    assert merged["AIML"] == ("meniscus_TRANSVLIG1",)
    assert sorted(merged["sMCL_A"] + merged["sMCL_I"] + merged["sMCL_P"]) == sorted(
        f"MCLs{i}" for i in range(1, 7))
    assert len(merged["LCL_A"] + merged["LCL_I"] + merged["LCL_P"]) == 4
    left = {s for r in rows if r.bundle is None for s in r.strands}
    assert {"MCLp1", "PFL1", "pCAP1", "ITB1", "meniscus_medial_COR1",
            "meniscus_lateral_COR3"} <= left
    assert all(any(s.startswith(p) for p in LENHART_LEFT_OUT) for s in left)
    # The anterior sMCL group is anterior of the posterior one (split by femoral x).
    ligs = {s.name: s for s in lenhart_model.parts.ligaments}
    assert ligs["sMCL_A"].point_a[0] > ligs["sMCL_I"].point_a[0] > ligs["sMCL_P"].point_a[0]
    # The model says it too.
    notes = "\n".join(lenhart_model.notes)
    assert "ACL_AM <- ACLam1" in notes and "left out MCLp1" in notes and "TRANSVLIG" in notes
    assert lenhart_model.bundle_report == rows


# ------------------------------------------------------------------------------------- errors


def test_a_moved_insertion_moves_the_line_and_its_l0(default_geometry, default_model):
    shift = np.array([4.0, 0.0, -1.5])
    sc = scenario.load(SCENARIO, overrides={"ligaments": {"l0_pose": "imaging", "bundles": {
        "ACL_AM": {"insertion_shift": [f"{x} mm" for x in shift]}}}})
    m = describe_knee(sc, default_geometry)
    line = default_bundle_lines(default_geometry)["ACL_AM"]
    poses = default_geometry.reference_poses
    a = poses[line.origin.body].apply(line.origin.point[None])[0]
    b = poses[line.insertion.body].apply((line.insertion.point + shift)[None])[0]
    assert m.bundle_imaging_lengths["ACL_AM"] == pytest.approx(np.linalg.norm(b - a), rel=1e-12)
    ligs = {lig.name: lig for lig in m.parts.ligaments}
    strain = sc.ligaments.bundles["ACL_AM"].reference_strain
    assert ligs["ACL_AM"].l0 == pytest.approx(np.linalg.norm(b - a) / (1 + strain), rel=1e-12)
    # The other bundles are untouched.
    assert m.bundle_imaging_lengths["ACL_PL"] == default_model.bundle_imaging_lengths["ACL_PL"]
    bad = scenario.load(SCENARIO, overrides={"ligaments": {"bundles": {
        "ACL_AM": {"insertion_shift": ["1 mm", "2 mm"]}}}})
    with pytest.raises(InputError, match=r"ACL_AM\.insertion_shift"):
        describe_knee(bad, default_geometry)


def test_a_moved_origin_moves_the_line_and_its_l0(default_geometry, default_model):
    shift = np.array([2.0, -3.0, 0.0])
    sc = scenario.load(SCENARIO, overrides={"ligaments": {"l0_pose": "imaging", "bundles": {
        "PCL_AL": {"origin_shift": [f"{x} mm" for x in shift]}}}})
    m = describe_knee(sc, default_geometry)
    line = default_bundle_lines(default_geometry)["PCL_AL"]
    poses = default_geometry.reference_poses
    a = poses[line.origin.body].apply((line.origin.point + shift)[None])[0]
    b = poses[line.insertion.body].apply(line.insertion.point[None])[0]
    assert m.bundle_imaging_lengths["PCL_AL"] == pytest.approx(np.linalg.norm(b - a), rel=1e-12)
    ligs = {lig.name: lig for lig in m.parts.ligaments}
    strain = sc.ligaments.bundles["PCL_AL"].reference_strain
    assert ligs["PCL_AL"].l0 == pytest.approx(np.linalg.norm(b - a) / (1 + strain), rel=1e-12)
    # The femoral end moved, the tibial one did not.
    assert np.allclose(ligs["PCL_AL"].point_b, default_model.parts.ligaments[
        [lig.name for lig in default_model.parts.ligaments].index("PCL_AL")].point_b)
    assert m.bundle_imaging_lengths["PCL_PM"] == default_model.bundle_imaging_lengths["PCL_PM"]
    bad = scenario.load(SCENARIO, overrides={"ligaments": {"bundles": {
        "PCL_AL": {"origin_shift": ["1 mm"]}}}})
    with pytest.raises(InputError, match=r"PCL_AL\.origin_shift"):
        describe_knee(bad, default_geometry)


def test_unknown_bundle_and_quadriceps_line_are_named(default_geometry):
    sc = scenario.load(SCENARIO, overrides={"ligaments": {"bundles": {"ALL": {"stiffness": 1}}}})
    with pytest.raises(InputError, match=r"ligaments\.bundles\.ALL"):
        describe_knee(sc, default_geometry)
    sc = scenario.load(SCENARIO, overrides={"knee": {"quadriceps": {"lines": ["sartorius"]}}})
    with pytest.raises(InputError, match=r"knee\.quadriceps\.lines\[0\].*sartorius"):
        describe_knee(sc, default_geometry)


def test_default_knee_geometry(default_geometry):
    g = default_geometry
    assert all(np.allclose(p.rotation, np.eye(3)) and np.allclose(p.translation, 0)
               for p in g.reference_poses.values())
    tib = g.surface("tibia_cartilage").mesh
    assert len(tib.faces) == (len(g.surface("tibia_cartilage_medial").mesh.faces)
                              + len(g.surface("tibia_cartilage_lateral").mesh.faces))
    distal = g.flexed_pose("tibia", math.radians(90)).apply([[0.0, -300.0, 0.0]])[0]
    assert distal[0] < -250
    assert "ACL_AM" in g.landmarks and "quad_VI" in g.landmarks


def test_smith2019_l0_rule_applies_the_strands_reference_strain(jam_knee, lenhart_geometry):
    smith = read_smith2019(jam_knee)
    lines, _ = lenhart_bundle_lines(lenhart_geometry, smith)
    imaging = {"ligaments": {"l0_rule": "smith2019", "l0_pose": "imaging"}}
    sc = scenario.load(SCENARIO_LENHART, overrides=imaging)
    model = describe_knee(sc, lenhart_geometry)
    ligs = {g.name: g for g in model.parts.ligaments}
    for name in ("LCL_I", "sMCL_A", "PT_2", "ACL_AM"):
        strands = [s for s in smith.ligaments if s.name in lines[name].strands]
        assert lines[name].smith_imaging_strain is not None
        length = model.bundle_imaging_lengths[name]
        assert ligs[name].l0 == pytest.approx(length / (1 + lines[name].smith_imaging_strain))
        if len(strands) == 1:  # one strand: its own slack length, scaled to the merged line
            assert ligs[name].l0 == pytest.approx(strands[0].slack_length, rel=1e-6)
    # At the contact pose the strains are those of smith2019's calibration pose (its knee at
    # zero coordinates), where every LCL strand was set at exactly 6 %; at the imaging pose,
    # 3 mm distracted, they measure more.
    for name in ("LCL_A", "LCL_I", "LCL_P"):
        assert lines[name].smith_reference_strain == pytest.approx(0.06, abs=1e-4)
        assert lines[name].smith_imaging_strain > 0.08
    # The horns keep the imaging rule (smith2019's menisci are not where ours are).
    assert ligs["LA"].l0 == pytest.approx(model.bundle_imaging_lengths["LA"])
    # A pre-strain effect composes with it.
    sc2 = scenario.load(SCENARIO_LENHART, overrides={"ligaments": {
        "l0_rule": "smith2019", "l0_pose": "imaging",
        "bundles": {"LCL_I": {"reference_strain": 0.02}}}})
    l0 = {g.name: g.l0 for g in describe_knee(sc2, lenhart_geometry).parts.ligaments}
    assert l0["LCL_I"] == pytest.approx(ligs["LCL_I"].l0 / 1.02)


def test_extra_strands_add_the_left_out_capsule_and_corners(lenhart_geometry):
    sc = scenario.load(SCENARIO_LENHART_LITERATURE, overrides={
        "ligaments": {"extra_strands": {"stiffness_scale": 0.5}}})
    model = describe_knee(sc, lenhart_geometry)
    extra = [g for g in model.parts.ligaments if g.name.startswith(("pCAP", "MCLp", "PFL"))]
    assert len(extra) == 8 + 5 + 5
    smith = {s.name: s for s in read_smith2019().ligaments}
    # l0 = length at the contact pose / (1 + the strand's strain at smith2019's calibration
    # pose); the seated tibia is near that pose (it keeps the imaged 2 mm anterior offset).
    seated = next(n for n in model.notes if n.startswith("contact pose"))
    assert "along its long axis" in seated
    for g in extra:
        assert g.l0 == pytest.approx(smith[g.name].slack_length, rel=0.05), g.name
        assert g.stiffness == pytest.approx(0.5 * smith[g.name].linear_stiffness)
        assert {g.body_a, g.body_b} == {"femur", "tibia"}
    assert any("extra strands" in n for n in model.notes)
    with pytest.raises(InputError, match="no extra strand family") as e:
        describe_knee(scenario.load(SCENARIO, overrides={
            "ligaments": {"extra_strands": {"stiffness_scale": 1.0, "families": ["ITB"]}}}))
    assert e.value.key == "ligaments.extra_strands.families"


def test_a_knee_described_again_reuses_what_its_meshes_give(default_geometry, default_model):
    # The module's model was described on this geometry already: describing it again takes
    # the articular sheets, wedges and fields from the geometry and gives the same knee.
    again = describe_knee(scenario.load(SCENARIO), default_geometry)
    sheet = default_geometry.contact_surface("femur_cartilage")
    assert default_geometry.contact_surface("femur_cartilage") is sheet
    assert len(sheet.faces) < len(default_geometry.surface("femur_cartilage").mesh.faces)
    for a, b in zip(default_model.parts.bodies, again.parts.bodies, strict=True):
        assert a.name == b.name and a.mass == b.mass
        np.testing.assert_array_equal(a.position, b.position)
    assert default_model.contacts.keys() == again.contacts.keys()
    for name, c in default_model.contacts.items():
        np.testing.assert_array_equal(c.points, again.contacts[name].points)
        np.testing.assert_array_equal(c.areas, again.contacts[name].areas)
    # Another wedge angle is other wedges; a copy of the geometry derives its own.
    coarse = describe_knee(scenario.load(SCENARIO, overrides={"knee": {"menisci": {
        "medial": {"wedge_angle": "20 deg"}}}}), default_geometry)
    n = sum(b.name.startswith("meniscus_medial_w") for b in coarse.parts.bodies)
    assert n < sum(b.name.startswith("meniscus_medial_w") for b in default_model.parts.bodies)
    assert dataclasses.replace(default_geometry)._derived == {}
