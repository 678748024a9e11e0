"""Knee geometry description: the real MRI knee assembled from ../shared/data."""

import numpy as np
import pytest

from kneeexu.errors import GeometryError
from kneeexu.knee.geometry import lenhart2015, rotation_about


@pytest.fixture(scope="module")
def lenhart(jam_knee):
    return lenhart2015(femoral_cartilage_thickness=2.0, data_dir=jam_knee)


def test_rotation_about():
    r = rotation_about((0, 0, 1), np.pi / 2)
    assert np.allclose(r @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(r @ r.T, np.eye(3))


def test_lenhart_surfaces_poses_and_notes(lenhart):
    for role in ("femur_cartilage", "tibia_cartilage", "tibia_cartilage_medial",
                 "tibia_cartilage_lateral", "patella_cartilage", "meniscus_medial", "meniscus_lateral"):
        assert len(lenhart.surface(role).mesh.faces) > 1000
    med = lenhart.surface("tibia_cartilage_medial").mesh
    lat = lenhart.surface("tibia_cartilage_lateral").mesh
    assert med.vertices[:, 2].mean() < 0 < lat.vertices[:, 2].mean()  # z lateral, right knee
    assert len(med.faces) + len(lat.faces) == len(lenhart.surface("tibia_cartilage").mesh.faces)
    assert np.allclose(lenhart.reference_poses["patella"].translation, [53.0, 5.0, 4.0])
    tibia = lenhart.reference_poses["tibia"]  # smith2019's knee defaults
    assert np.allclose(tibia.translation, [2.0, -3.0, 0.0])
    assert np.isclose(np.degrees(np.arccos(tibia.rotation[1, 1])), 1.0)
    assert np.allclose(lenhart.reference_poses["meniscus_medial"].translation, tibia.translation)
    assert any("femoral cartilage is not in the data set" in n for n in lenhart.notes)
    with pytest.raises(GeometryError, match="no surface 'femur_bone'"):
        lenhart.surface("femur_bone")


def test_femoral_cartilage_is_the_bone_offset_by_its_thickness(lenhart, jam_knee):
    from kneeexu.io.mesh import load_mesh
    bone = load_mesh(jam_knee / "lenhart2015-R-femur-subchondral-bone.stl", units="m")
    cart = lenhart.surface("femur_cartilage").mesh
    d = np.linalg.norm(cart.vertices - bone.vertices, axis=1)
    assert np.allclose(d, 2.0)


def test_flexion_moves_the_distal_tibia_posteriorly(lenhart):
    p = lenhart.flexed_pose("tibia", np.radians(90))
    distal = p.apply([[0.0, -300.0, 0.0]])[0]
    assert distal[0] < -290 and abs(distal[1]) < 10
    assert lenhart.flexed_pose("patella", 1.0) is lenhart.reference_poses["patella"]
    m = lenhart.flexed_pose("meniscus_medial", np.radians(30))
    assert np.allclose(m.rotation, lenhart.flexed_pose("tibia", np.radians(30)).rotation)


def test_missing_data_folder_is_a_clear_error(tmp_path):
    with pytest.raises(GeometryError, match="real knee data folder not found"):
        lenhart2015(data_dir=tmp_path / "nope")
