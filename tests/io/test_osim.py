"""OpenSim model import: a hand-written tiny model with hand-computed values, the JAM knee and
gait2354 models against their raw XML, the opensim package as a peer, and bad input."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.io.osim import read_marker_set, read_osim
from kneeexu.io.osim_joints import angles_xyz, rotation_xyz

TINY = Path(__file__).parent / "data" / "tiny.osim"


def rx(a):
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def ry(a):
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


def rz(a):
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


# tiny.osim's chain thigh → thigh_knee → thigh_knee_tilted → (knee) thigh_offset, in mm.
R_KNEE, T_KNEE = rz(0.1), np.array([0.0, -400.0, 0.0])
R_TILT, T_TILT = rx(0.2), np.array([10.0, 0.0, 0.0])
R_OFF, T_OFF = ry(0.3), np.array([0.0, 0.0, 5.0])
R_THIGH_OFFSET = R_KNEE @ R_TILT @ R_OFF
T_THIGH_OFFSET = T_KNEE + R_KNEE @ (T_TILT + R_TILT @ T_OFF)


@pytest.fixture(scope="module")
def tiny():
    return read_osim(TINY)


@pytest.fixture(scope="module")
def lenhart(jam_knee):
    return read_osim(jam_knee / "lenhart2015.osim")


@pytest.fixture(scope="module")
def smith(jam_knee):
    return read_osim(jam_knee / "smith2019.osim")


@pytest.fixture(scope="module")
def gait(shared_data):
    return read_osim(shared_data / "opensim_subject01" / "gait2354_simbody.osim")


def raw_ligaments(path):
    """(stiffness N, slack length m) per strand, read from the file text without ElementTree."""
    text = Path(path).read_text()
    pattern = (r'<Blankevoort1991Ligament name="([^"]+)">.*?<linear_stiffness>([^<]+)<.*?'
               r'<slack_length>([^<]+)<')
    return {n: (float(k), float(l0)) for n, k, l0 in re.findall(pattern, text, flags=re.S)}


# ----------------------------------------------------------------------------------------------
# Rotations
# ----------------------------------------------------------------------------------------------

def test_rotation_is_body_fixed_xyz():
    np.testing.assert_allclose(rotation_xyz([0.3, -0.2, 1.1]), rx(0.3) @ ry(-0.2) @ rz(1.1))


def test_angles_invert_rotation():
    rng = np.random.default_rng(1)
    for angles in rng.uniform([-3, -1.5, -3], [3, 1.5, 3], size=(20, 3)):
        np.testing.assert_allclose(angles_xyz(rotation_xyz(angles)), angles, atol=1e-12)


# ----------------------------------------------------------------------------------------------
# tiny.osim: every construct, hand-computed
# ----------------------------------------------------------------------------------------------

def test_tiny_bodies_in_internal_units(tiny):
    thigh = tiny.bodies["thigh"]
    assert thigh.mass == pytest.approx(7.5e-3)
    np.testing.assert_allclose(thigh.mass_center, [0, -200, 0])
    np.testing.assert_allclose(thigh.inertia, np.array([[0.1, 0.001, 0.002], [0.001, 0.02, 0.003],
                                                        [0.002, 0.003, 0.1]]) * 1e3)
    (mesh,) = thigh.meshes
    assert (mesh.mesh_file, mesh.frame) == ("thigh.stl", "/bodyset/thigh")
    np.testing.assert_allclose(mesh.scale_factors, [1, 1.1, 1])
    np.testing.assert_allclose(tiny.gravity, [0, -9810, 0])
    assert tiny.bodies["shank"].meshes == ()


def test_tiny_coordinates_convert_by_motion_type(tiny):
    flex, ty = tiny.joints["hip"].coordinates
    assert (flex.motion_type, flex.default_value, flex.range) == ("rotational", 0.1, (-1.0, 2.0))
    assert flex.clamped and not flex.locked
    assert ty.motion_type == "translational" and ty.locked
    assert ty.default_value == pytest.approx(900.0)
    assert ty.range == pytest.approx((-2000.0, 2000.0))
    assert tiny.coordinates["knee_angle"].default_value == -0.5


def test_tiny_spatial_transform_functions(tiny):
    axes = {a.name: a for a in tiny.joints["hip"].spatial_transform}
    assert axes["rotation1"].is_rotation and axes["rotation1"].coordinates == ("hip_flex",)
    assert axes["rotation1"].function.value(0.3) == pytest.approx(0.3)
    assert axes["translation1"].function.type == "MultiplierFunction(Constant)"
    assert axes["translation1"].function.value() == pytest.approx(100.0)  # 2 × 0.05 m
    assert axes["translation2"].function.value(900.0) == pytest.approx(900.0)
    np.testing.assert_allclose(axes["translation2"].axis, [0, 1, 0])
    spline = axes["translation3"].function
    assert (spline.type, spline.supported) == ("SimmSpline", False)
    np.testing.assert_allclose(spline.x, [-1, 0, 1])  # rad, unchanged
    np.testing.assert_allclose(spline.y, [0, 10, 20])  # m → mm
    with pytest.raises(InputError, match="SimmSpline"):
        spline.value(0.0)
    assert ("hip", "translation3", "SimmSpline") in [u[:3] for u in tiny.unsupported]


def test_tiny_joint_frames_resolve_nested_offsets(tiny):
    knee = tiny.joints["knee"]
    assert knee.type == "PinJoint" and knee.spatial_transform == ()
    assert (knee.parent.frame, knee.parent.body) == ("/jointset/knee/thigh_offset", "thigh")
    np.testing.assert_allclose(knee.parent.translation, T_THIGH_OFFSET, atol=1e-12)
    np.testing.assert_allclose(rotation_xyz(knee.parent.orientation), R_THIGH_OFFSET, atol=1e-12)
    assert knee.child.body == "shank"
    np.testing.assert_allclose(knee.child.translation, [0, 200, 0])
    hip = tiny.joints["hip"]
    assert (hip.parent.body, hip.child.body) == ("ground", "thigh")


def test_tiny_ligaments(tiny):
    lig1, lig2 = tiny.ligaments
    assert (lig1.linear_stiffness, lig1.slack_length) == (2000.0, pytest.approx(35.0))
    assert (lig1.transition_strain, lig1.eps1) == (0.05, pytest.approx(0.025))
    assert lig1.damping_coefficient == 0.004
    assert lig1.stiffness_per_length == pytest.approx(2000 / 35)
    assert lig1.damping_per_length == pytest.approx(0.004 / 35)
    assert lig1.path.wraps == ("shank_cyl",)
    p1, p2 = lig1.path.points
    assert (p1.body, p2.body) == ("thigh", "shank")
    np.testing.assert_allclose(p1.location, [10, -390, 20])
    np.testing.assert_allclose(p2.location, [0, -20, 10])
    # Absent properties take OpenSim's defaults.
    assert (lig2.transition_strain, lig2.damping_coefficient, lig2.slack_length) == (
        0.06, 0.003, pytest.approx(40.0))
    np.testing.assert_allclose(lig2.path.points[0].location,
                               T_THIGH_OFFSET + R_THIGH_OFFSET @ [1.0, 0, 0], atol=1e-12)
    assert lig2.path.points[0].body == "thigh"


def test_tiny_muscle_reports_conditional_and_moving_points(tiny):
    (mus,) = tiny.muscles
    assert mus.type == "Thelen2003Muscle"
    assert (mus.max_isometric_force, mus.pennation_angle_at_optimal) == (1500.0, 0.1)
    assert mus.optimal_fiber_length == pytest.approx(90.0)
    assert mus.tendon_slack_length == pytest.approx(300.0)
    assert [p.type for p in mus.path.points] == ["PathPoint", "ConditionalPathPoint",
                                                 "MovingPathPoint", "PathPoint"]
    assert not mus.path.fixed
    cond, moving = tiny.unsupported_path_points
    assert cond[:3] == ("mus1", "mus1-P2", "ConditionalPathPoint")
    np.testing.assert_allclose(cond.location, [30, -360, 0])
    assert "/jointset/knee/knee_angle" in cond.note
    assert moving[:3] == ("mus1", "mus1-P3", "MovingPathPoint") and moving.location is None


def test_tiny_markers_wraps_and_unimported_components(tiny):
    knee = tiny.markers["KNEE"]
    assert knee.body == "thigh" and knee.fixed
    np.testing.assert_allclose(knee.location, T_KNEE + R_KNEE @ [50.0, 0, 0])
    np.testing.assert_allclose(tiny.markers["SHANK"].location, [30, -200, 10])
    cyl = tiny.wrap_objects["shank_cyl"]
    assert (cyl.type, cyl.body, cyl.quadrant) == ("WrapCylinder", "shank", "-y")
    assert cyl.sizes == {"radius": pytest.approx(20.0), "length": pytest.approx(100.0)}
    np.testing.assert_allclose(cyl.translation, [0, 10, 0])
    np.testing.assert_allclose(cyl.orientation, [0, 0, 0.5])
    kinds = {(u.owner, u.name, u.type) for u in tiny.unsupported}
    assert ("ForceSet", "knee_spring", "SpringGeneralizedForce") in kinds
    assert ("ContactGeometrySet", "ball", "ContactSphere") in kinds


def test_tiny_helpers(tiny):
    assert [lig.name for lig in tiny.ligaments_by_prefix("LIG")] == ["LIG1", "LIG2"]
    assert tiny.ligaments_by_prefix("ACL") == ()
    assert tiny.ligament("LIG2").slack_length == pytest.approx(40.0)
    assert tiny.muscle("mus1").type == "Thelen2003Muscle"
    assert tiny.body_of_frame("/jointset/knee/thigh_offset") == "thigh"
    assert tiny.body_of_frame("shank") == "shank"
    assert tiny.body_of_frame("/ground") == "ground"
    body, rot, trans = tiny.frame_in_body("/jointset/knee/thigh_offset")
    np.testing.assert_allclose(rot, R_THIGH_OFFSET, atol=1e-12)
    np.testing.assert_allclose(trans, T_THIGH_OFFSET, atol=1e-12)
    with pytest.raises(InputError, match="no frame '/bodyset/femur'"):
        tiny.body_of_frame("/bodyset/femur")
    with pytest.raises(InputError, match="no ligament named 'ACL'"):
        tiny.ligament("ACL")


# ----------------------------------------------------------------------------------------------
# Real models
# ----------------------------------------------------------------------------------------------

@pytest.mark.shared_data
def test_lenhart_counts_and_names(lenhart):
    assert len(lenhart.ligaments) == 76
    assert len(lenhart.muscles) == 44
    assert {m.type for m in lenhart.muscles} == {"Millard2012EquilibriumMuscle"}
    assert {"femur_distal_r", "tibia_proximal_r", "patella_r"} <= set(lenhart.bodies)
    assert (len(lenhart.bodies), len(lenhart.joints), len(lenhart.markers)) == (25, 25, 39)
    assert lenhart.unsupported_path_points == ()
    counts = Counter(u.type for u in lenhart.unsupported)
    assert counts["SpringGeneralizedForce"] == 12  # knee and patellofemoral coordinate springs


@pytest.mark.shared_data
def test_lenhart_ligaments_match_raw_xml(lenhart, jam_knee):
    raw = raw_ligaments(jam_knee / "lenhart2015.osim")
    assert [lig.name for lig in lenhart.ligaments] == list(raw)
    for lig in lenhart.ligaments:
        k, l0 = raw[lig.name]
        assert lig.linear_stiffness == k
        assert lig.slack_length == pytest.approx(l0 * 1000.0, rel=1e-14)
    acl = lenhart.ligament("ACLam1")
    assert (acl.linear_stiffness, acl.slack_length) == (820.0, pytest.approx(34.171))
    assert [p.body for p in acl.path.points] == ["femur_distal_r", "tibia_proximal_r"]
    np.testing.assert_allclose(acl.path.points[1].location, [16.437, -20.666, -5.2185])
    assert len(lenhart.ligaments_by_prefix("ACL")) == 12
    assert lenhart.ligament("MCLd1").path.wraps == ("Med_Lig_r",)
    wrap = lenhart.wrap_objects["Med_Lig_r"]
    assert (wrap.type, wrap.body) == ("WrapEllipsoid", "tibia_proximal_r")
    np.testing.assert_allclose(wrap.sizes["dimensions"], [30, 18, 12])


@pytest.mark.shared_data
def test_lenhart_bodies_muscles_joints_in_internal_units(lenhart):
    assert lenhart.bodies["patella_r"].mass == pytest.approx(0.39811643835616428e-3, rel=1e-14)
    np.testing.assert_allclose(lenhart.bodies["femur_r"].mass_center, [0, -150.03526015, 0])
    assert "lenhart2015-R-tibia-cartilage.stl" in [
        m.mesh_file for m in lenhart.bodies["tibia_proximal_r"].meshes]
    vm = lenhart.muscle("vasmed_r")
    assert vm.max_isometric_force == 1443.7
    assert vm.optimal_fiber_length == pytest.approx(89.013721838503229)
    assert vm.tendon_slack_length == pytest.approx(116.41670645407551)
    assert vm.pennation_angle_at_optimal == pytest.approx(0.51679199151599997)
    knee = lenhart.joints["knee_r"]
    assert (knee.parent.body, knee.child.body) == ("femur_distal_r", "tibia_proximal_r")
    assert len(knee.coordinates) == 6
    assert knee.spatial_transform[0].function.slope == -1.0  # knee_flex_r enters negated
    assert lenhart.coordinates["knee_tx_r"].range == pytest.approx((-200.0, 200.0))
    assert lenhart.coordinates["pelvis_ty"].default_value == pytest.approx(969.0)
    # The femur_r_offset frame of the weld between femur_r and femur_distal_r.
    weld = lenhart.joints["femur_femur_distal_r"]
    assert weld.parent.frame == "/jointset/femur_femur_distal_r/femur_r_offset"
    assert weld.parent.body == "femur_r"


@pytest.mark.shared_data
def test_lenhart_contact_meshes_and_forces(lenhart):
    meshes = {m.name: m for m in lenhart.contact_meshes}
    assert set(meshes) == {"femur_cartilage", "tibia_cartilage", "patella_cartilage"}
    pat = meshes["patella_cartilage"]
    assert (pat.body, pat.mesh_file, pat.mesh_back_file) == (
        "patella_r", "lenhart2015-R-patella-cartilage.stl", "lenhart2015-R-patella-bone.stl")
    assert pat.elastic_modulus == pytest.approx(5.0)  # 5 MPa
    assert (pat.thickness, pat.min_thickness, pat.max_thickness) == pytest.approx((3.0, 1.0, 10.0))
    assert pat.poissons_ratio == 0.45 and pat.use_variable_thickness
    tf = {c.name: c for c in lenhart.contact_forces}["tf_contact"]
    assert (tf.casting_mesh, tf.target_mesh) == ("tibia_cartilage", "femur_cartilage")
    assert tf.max_proximity == pytest.approx(20.0)


@pytest.mark.shared_data
def test_smith_has_meniscal_strands_and_bodies(smith, jam_knee):
    assert len(smith.ligaments) == 91
    raw = raw_ligaments(jam_knee / "smith2019.osim")
    assert [lig.name for lig in smith.ligaments] == list(raw)
    for lig in smith.ligaments:
        assert lig.linear_stiffness == raw[lig.name][0]
        assert lig.slack_length == pytest.approx(raw[lig.name][1] * 1000.0, rel=1e-14)
    assert len(smith.ligaments_by_prefix("meniscus_")) == 15
    assert {"meniscus_medial_r", "meniscus_lateral_r"} <= set(smith.bodies)
    horn = smith.ligament("meniscus_medial_AHORN1")
    assert {p.body for p in horn.path.points} == {"tibia_proximal_r", "meniscus_medial_r"}
    assert len(smith.muscles) == 44 and len(smith.joints) == 27


@pytest.mark.shared_data
def test_gait2354_muscles_joints_and_unsupported_points(gait, shared_data):
    text = (shared_data / "opensim_subject01" / "gait2354_simbody.osim").read_text()
    assert len(gait.muscles) == text.count("<Thelen2003Muscle ") == 54
    assert (len(gait.bodies), len(gait.joints), len(gait.ligaments)) == (12, 12, 0)
    types = Counter(u.type for u in gait.unsupported_path_points)
    assert types == {"ConditionalPathPoint": text.count("<ConditionalPathPoint "),
                     "MovingPathPoint": text.count("<MovingPathPoint ")}
    assert types["ConditionalPathPoint"] == 12
    rf = gait.muscle("rect_fem_r")
    assert (rf.max_isometric_force, rf.optimal_fiber_length, rf.tendon_slack_length) == (
        1169.0, pytest.approx(114.0), pytest.approx(310.0))
    assert "MovingPathPoint" in [p.type for p in rf.path.points]
    knee = {a.name: a for a in gait.joints["knee_r"].spatial_transform}
    assert not knee["translation2"].function.supported
    assert knee["translation2"].function.y[0] == pytest.approx(-422.6)
    assert gait.coordinates["knee_angle_r"].motion_type == "rotational"


@pytest.mark.shared_data
def test_marker_sets(jam_knee, shared_data, lenhart):
    jam = read_marker_set(jam_knee / "lenhart2015_markers.xml")
    assert len(jam) == 39
    for name, marker in jam.items():
        assert marker.body == lenhart.markers[name].body
        np.testing.assert_allclose(marker.location, lenhart.markers[name].location)
    np.testing.assert_allclose(jam["S2"].location, [-202.3716690743935, 23.182225097571063,
                                                    -0.46261467062569395])
    old = read_marker_set(shared_data / "opensim_subject01" / "gait2354_Scale_MarkerSet.xml")
    assert len(old) == 39
    assert old["Sternum"].body == "torso"
    np.testing.assert_allclose(old["R.Acromium"].location, [-30, 440, 150])


# ----------------------------------------------------------------------------------------------
# Peer: the opensim package reading the same files
# ----------------------------------------------------------------------------------------------

MOTION = {1: "rotational", 2: "translational", 3: "coupled"}


def vec(v, n=3):
    return np.array([v.get(i) for i in range(n)])


def in_base_frame(frame, location):
    """(body name, location [mm] in the body) of a point given in an OpenSim frame."""
    t = frame.findTransformInBaseFrame()
    r = np.array([[t.R().get(i, k) for k in range(3)] for i in range(3)])
    return frame.findBaseFrame().getName(), (r @ vec(location) + vec(t.p())) * 1e3


def opensim_model(osim, src: Path, dst: Path):
    """The opensim package lacks the JAM plugin classes (Smith2018*): load a copy without them."""
    tree = ET.parse(src)
    for parent in tree.iter():
        for child in list(parent):
            if child.tag.startswith("Smith2018"):
                parent.remove(child)
    tree.write(dst)
    model = osim.Model(str(dst))
    model.finalizeConnections()
    return model


@pytest.fixture(scope="module")
def osim():
    return pytest.importorskip("opensim")


@pytest.fixture(scope="module")
def peers(osim, jam_knee, shared_data, tmp_path_factory, lenhart, gait, tiny):
    d = tmp_path_factory.mktemp("osim_peer")
    sources = {"lenhart": (jam_knee / "lenhart2015.osim", lenhart),
               "gait": (shared_data / "opensim_subject01" / "gait2354_simbody.osim", gait),
               "tiny": (TINY, tiny)}
    return {k: (opensim_model(osim, src, d / f"{k}.osim"), ours)
            for k, (src, ours) in sources.items()}


@pytest.mark.peer
@pytest.mark.parametrize("which", ["lenhart", "gait", "tiny"])
def test_peer_bodies(peers, which):
    theirs, ours = peers[which]
    assert theirs.getBodySet().getSize() == len(ours.bodies)
    for b in theirs.getBodySet():
        mine = ours.bodies[b.getName()]
        assert mine.mass == pytest.approx(b.getMass() * 1e-3, rel=1e-12)
        np.testing.assert_allclose(mine.mass_center, vec(b.getMassCenter()) * 1e3, rtol=1e-12)
        inertia = b.getInertia()
        np.testing.assert_allclose(np.diag(mine.inertia), vec(inertia.getMoments()) * 1e3,
                                   rtol=1e-12)
        np.testing.assert_allclose(mine.inertia[[0, 0, 1], [1, 2, 2]],
                                   vec(inertia.getProducts()) * 1e3, rtol=1e-12, atol=1e-15)


@pytest.mark.peer
@pytest.mark.parametrize("which", ["lenhart", "gait", "tiny"])
def test_peer_joint_frames_and_coordinates(peers, which):
    theirs, ours = peers[which]
    assert theirs.getJointSet().getSize() == len(ours.joints)
    for j in theirs.getJointSet():
        mine = ours.joints[j.getName()]
        for frame, my in ((j.getParentFrame(), mine.parent), (j.getChildFrame(), mine.child)):
            t = frame.findTransformInBaseFrame()
            r = np.array([[t.R().get(i, k) for k in range(3)] for i in range(3)])
            assert frame.findBaseFrame().getName() == my.body
            np.testing.assert_allclose(my.translation, vec(t.p()) * 1e3, atol=1e-9)
            np.testing.assert_allclose(rotation_xyz(my.orientation), r, atol=1e-12)
    coords = ours.coordinates
    assert theirs.getCoordinateSet().getSize() == len(coords)
    for c in theirs.getCoordinateSet():
        mine = coords[c.getName()]
        assert mine.motion_type == MOTION[c.getMotionType()]
        f = 1e3 if mine.motion_type == "translational" else 1.0
        assert mine.default_value == pytest.approx(c.getDefaultValue() * f, abs=1e-12)
        assert mine.range == pytest.approx((c.getRangeMin() * f, c.getRangeMax() * f))
        assert (mine.locked, mine.clamped) == (c.get_locked(), c.get_clamped())


@pytest.mark.peer
@pytest.mark.parametrize("which", ["lenhart", "tiny"])
def test_peer_ligaments(osim, peers, which):
    theirs, ours = peers[which]
    n = 0
    for force in theirs.getForceSet():
        lig = osim.Blankevoort1991Ligament.safeDownCast(force)
        if lig is None:
            continue
        n += 1
        mine = ours.ligament(lig.getName())
        assert mine.linear_stiffness == lig.get_linear_stiffness()
        assert mine.slack_length == pytest.approx(lig.get_slack_length() * 1e3, rel=1e-14)
        assert mine.transition_strain == lig.get_transition_strain()
        assert mine.damping_coefficient == lig.get_damping_coefficient()
        points = lig.getGeometryPath().getPathPointSet()
        assert points.getSize() == len(mine.path.points)
        for i, p in enumerate(mine.path.points):
            station = osim.PathPoint.safeDownCast(points.get(i))
            body, loc = in_base_frame(station.getParentFrame(), station.get_location())
            assert body == p.body
            np.testing.assert_allclose(p.location, loc, atol=1e-9)
    assert n == len(ours.ligaments)


@pytest.mark.peer
@pytest.mark.parametrize("which", ["lenhart", "gait", "tiny"])
def test_peer_muscles_and_path_point_types(osim, peers, which):
    theirs, ours = peers[which]
    n = 0
    for force in theirs.getForceSet():
        mus = osim.Muscle.safeDownCast(force)
        if mus is None:
            continue
        n += 1
        mine = ours.muscle(mus.getName())
        assert mine.type == mus.getConcreteClassName()
        assert mine.max_isometric_force == mus.getMaxIsometricForce()
        assert mine.optimal_fiber_length == pytest.approx(mus.getOptimalFiberLength() * 1e3)
        assert mine.tendon_slack_length == pytest.approx(mus.getTendonSlackLength() * 1e3)
        assert mine.pennation_angle_at_optimal == mus.getPennationAngleAtOptimalFiberLength()
        points = mus.getGeometryPath().getPathPointSet()
        assert [points.get(i).getConcreteClassName() for i in range(points.getSize())] == [
            p.type for p in mine.path.points]
    assert n == len(ours.muscles)


@pytest.mark.peer
@pytest.mark.parametrize("which", ["lenhart", "tiny"])
def test_peer_markers(peers, which):
    theirs, ours = peers[which]
    assert theirs.getMarkerSet().getSize() == len(ours.markers)
    for m in theirs.getMarkerSet():
        mine = ours.markers[m.getName()]
        body, loc = in_base_frame(m.getParentFrame(), m.get_location())
        assert body == mine.body
        np.testing.assert_allclose(mine.location, loc, atol=1e-9)


# ----------------------------------------------------------------------------------------------
# Bad input
# ----------------------------------------------------------------------------------------------

def tiny_variant(tmp_path, old, new, name="bad.osim"):
    text = TINY.read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="file not found") as exc:
        read_osim(tmp_path / "absent.osim")
    assert "absent.osim" in str(exc.value)


def test_not_xml_names_the_line(tmp_path):
    path = tmp_path / "broken.osim"
    path.write_text("<OpenSimDocument>\n<Model name='x'>\n<BodySet>\n</Model>\n"
                    "</OpenSimDocument>\n")
    with pytest.raises(InputError, match=r"not well-formed XML at line 4") as exc:
        read_osim(path)
    assert str(path) in str(exc.value)


def test_not_an_opensim_model(tmp_path):
    path = tmp_path / "markers.osim"
    path.write_text("<OpenSimDocument Version='40000'><MarkerSet/></OpenSimDocument>")
    with pytest.raises(InputError, match="no <Model> element") as exc:
        read_osim(path)
    assert str(path) in str(exc.value) and "expected <OpenSimDocument> containing" in str(exc.value)


LIG1 = "ForceSet/objects/Blankevoort1991Ligament[name=LIG1]"


@pytest.mark.parametrize("old, new, what, key, expected", [
    ("<linear_stiffness>2000</linear_stiffness>", "", "missing linear_stiffness",
     f"{LIG1}/linear_stiffness", "non-negative linear_stiffness in N"),
    ("<linear_stiffness>2000</linear_stiffness>", "<linear_stiffness>-5</linear_stiffness>",
     "negative linear_stiffness", f"{LIG1}/linear_stiffness", "got -5.0"),
    ("<slack_length>0.035000000000000003</slack_length>", "", "missing slack_length",
     f"{LIG1}/slack_length", "positive slack_length in m"),
    ("<slack_length>0.035000000000000003</slack_length>", "<slack_length>-0.01</slack_length>",
     "non-positive slack_length", f"{LIG1}/slack_length", "got -0.01"),
    ("<linear_stiffness>2000</linear_stiffness>", "<linear_stiffness>stiff</linear_stiffness>",
     "cannot read <linear_stiffness>", f"{LIG1}/linear_stiffness", "1 number"),
])
def test_bad_ligament_names_file_and_element(tmp_path, old, new, what, key, expected):
    path = tiny_variant(tmp_path, old, new)
    with pytest.raises(InputError) as exc:
        read_osim(path)
    msg = str(exc.value)
    assert str(path) in msg and what in msg and f"key '{key}'" in msg and expected in msg
    assert exc.value.key == key


def test_ligament_without_path(tmp_path):
    start = TINY.read_text().index('<Blankevoort1991Ligament name="LIG2">')
    block = TINY.read_text()[start:]
    block = block[block.index("<GeometryPath"):block.index("</GeometryPath>") + 15]
    path = tiny_variant(tmp_path, block, "")
    with pytest.raises(InputError, match="missing <GeometryPath>") as exc:
        read_osim(path)
    assert exc.value.key == "ForceSet/objects/Blankevoort1991Ligament[name=LIG2]/GeometryPath"


def test_unknown_frame_names_the_socket(tmp_path):
    path = tiny_variant(tmp_path, "<socket_parent_frame>/bodyset/thigh</socket_parent_frame>\n"
                                  "\t\t\t\t\t\t\t\t\t<location>0.01",
                        "<socket_parent_frame>/bodyset/femur</socket_parent_frame>\n"
                        "\t\t\t\t\t\t\t\t\t<location>0.01")
    with pytest.raises(InputError, match="names no single frame") as exc:
        read_osim(path)
    assert exc.value.key == (f"{LIG1}/GeometryPath[name=geometrypath]/PathPointSet/objects/"
                             "PathPoint[name=LIG1-P1]/socket_parent_frame")


def test_joint_without_sockets_asks_for_opensim4(tmp_path):
    path = tiny_variant(tmp_path, "<socket_parent_frame>/ground</socket_parent_frame>", "")
    with pytest.raises(InputError, match="missing <socket_parent_frame>.*OpenSim 4"):
        read_osim(path)


def test_length_units_other_than_metres(tmp_path):
    path = tiny_variant(tmp_path, "<length_units>meters</length_units>",
                        "<length_units>millimeters</length_units>")
    with pytest.raises(InputError, match="length_units 'millimeters' is not metres"):
        read_osim(path)


def test_bad_marker_sets(tmp_path):
    no_set = tmp_path / "none.xml"
    no_set.write_text("<OpenSimDocument><Model name='m'/></OpenSimDocument>")
    with pytest.raises(InputError, match="no <MarkerSet> element"):
        read_marker_set(no_set)
    no_loc = tmp_path / "noloc.xml"
    no_loc.write_text("<OpenSimDocument><MarkerSet name='s'><objects><Marker name='A'>"
                      "<socket_parent_frame>/bodyset/pelvis</socket_parent_frame>"
                      "<location>0 1</location></Marker></objects></MarkerSet></OpenSimDocument>")
    with pytest.raises(InputError, match=r"Marker\[name=A\].*3 numbers"):
        read_marker_set(no_loc)


def test_cyclic_offset_frames(tmp_path):
    path = tiny_variant(tmp_path, "<socket_parent>..</socket_parent>",
                        "<socket_parent>../thigh_knee_tilted</socket_parent>")
    with pytest.raises(InputError, match="offset frames form a cycle") as exc:
        read_osim(path)
    assert "/bodyset/thigh/thigh_knee" in exc.value.key
