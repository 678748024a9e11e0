"""Mesh files: unit conversion at the boundary, clear errors, stable content hash."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from kneeexu.errors import GeometryError, InputError
from kneeexu.io.mesh import load_mesh, mesh_hash, save_mesh


def _box_mm():
    box = trimesh.creation.box(extents=(40.0, 30.0, 20.0))
    box.apply_translation((12.5, -7.25, 3.0))
    return box


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj"])
def test_round_trip_m_mm_m(tmp_path, suffix):
    box = _box_mm()
    path = save_mesh(box, tmp_path / f"box{suffix}", units="m")
    raw = trimesh.load(str(path), force="mesh")
    # The file holds metres: a 40 mm edge is 0.04 there.
    np.testing.assert_allclose(np.ptp(raw.vertices, axis=0), [0.04, 0.03, 0.02], rtol=1e-6)
    back = load_mesh(path, units="m")
    assert len(back.faces) == 12 and len(back.vertices) == 8  # corners merged again
    np.testing.assert_allclose(np.sort(back.vertices, axis=0), np.sort(box.vertices, axis=0),
                               rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(back.volume, box.volume, rtol=1e-5)
    again = save_mesh(back, tmp_path / f"again{suffix}", units="m")
    np.testing.assert_allclose(np.ptp(trimesh.load(str(again), force="mesh").vertices, axis=0),
                               [0.04, 0.03, 0.02], rtol=1e-6)


def test_declared_unit_scales(tmp_path):
    path = save_mesh(_box_mm(), tmp_path / "box.stl", units="mm")
    np.testing.assert_allclose(load_mesh(path, units="mm").extents, [40, 30, 20], rtol=1e-6)
    np.testing.assert_allclose(load_mesh(path, units="cm").extents, [400, 300, 200], rtol=1e-6)
    with pytest.raises(InputError, match="not a length unit"):
        load_mesh(path, units="kg")


def test_missing_file_names_it(tmp_path):
    missing = tmp_path / "nowhere" / "femur.stl"
    with pytest.raises(InputError) as err:
        load_mesh(missing)
    assert str(missing) in str(err.value) and "not found" in str(err.value)


def test_unknown_format_names_file_and_formats(tmp_path):
    path = tmp_path / "femur.vtk"
    path.write_text("# vtk DataFile Version 2.0\n")
    with pytest.raises(InputError) as err:
        load_mesh(path)
    msg = str(err.value)
    assert str(path) in msg and "unknown mesh format" in msg and ".stl" in msg


def test_empty_stl_is_a_geometry_error(tmp_path):
    path = tmp_path / "empty.stl"
    path.write_bytes(b"\0" * 80 + (0).to_bytes(4, "little"))  # binary STL with zero triangles
    with pytest.raises(GeometryError) as err:
        load_mesh(path)
    assert str(path) in str(err.value) and "empty" in str(err.value)


def test_obj_without_faces_is_empty(tmp_path):
    path = tmp_path / "points.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(GeometryError, match="empty"):
        load_mesh(path)


def test_corrupt_file_is_an_input_error(tmp_path):
    path = tmp_path / "broken.ply"
    path.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99\n\x01\x02")
    with pytest.raises(InputError) as err:
        load_mesh(path)
    assert str(path) in str(err.value)


def test_mesh_hash_is_stable_and_sensitive():
    box = _box_mm()
    h = mesh_hash(box)
    assert h == mesh_hash(box.copy()) and len(h) == 64
    # Pinned: caches on disk stay valid only while the hash function does not change.
    tri = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces=[[0, 1, 2]],
                          process=False)
    assert mesh_hash(tri) == "6c0fa85d7a5a0397b09e4a2b8f78b19709b00c1f557d995e72d4fb0635d624c0"
    moved = box.copy()
    moved.vertices[0, 0] += 1e-12
    assert mesh_hash(moved) != h
    reordered = trimesh.Trimesh(vertices=box.vertices, faces=box.faces[::-1], process=False)
    assert mesh_hash(reordered) != h


def test_real_femur_is_read_in_mm(jam_knee):
    femur = load_mesh(jam_knee / "lenhart2015-R-femur-subchondral-bone.stl", units="m")
    # A distal femur is several centimetres across: tens of millimetres, not hundredths.
    assert 30 < femur.extents.max() < 100 and femur.extents.min() > 10
    assert len(femur.vertices) < 0.6 * 3 * len(femur.faces)  # STL soup merged into a surface
