"""Mass properties against closed forms, and refusal of meshes that bound no volume."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from kneeexu.anatomy.mass_properties import MassProperties, mass_properties
from kneeexu.anatomy.topology import topology
from kneeexu.errors import GeometryError, InputError
from kneeexu.io.mesh import load_mesh
from kneeexu.units import DENSITY_BONE

RHO = DENSITY_BONE  # t/mm³


def _box(a, b, c, rot=None, shift=(0.0, 0.0, 0.0)):
    box = trimesh.creation.box(extents=(a, b, c))
    T = np.eye(4)
    if rot is not None:
        T[:3, :3] = rot
    T[:3, 3] = shift
    box.apply_transform(T)
    return box


def test_box_exact_rotated_and_far_from_origin():
    a, b, c = 40.0, 25.0, 10.0
    R = Rotation.from_euler("xyz", [20, -35, 70], degrees=True).as_matrix()
    shift = np.array([300.0, -120.0, 45.0])
    mp = mass_properties(_box(a, b, c, R, shift), RHO, name="box")
    m = RHO * a * b * c
    I_local = m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    assert isinstance(mp, MassProperties) and mp.name == "box"
    assert mp.volume == pytest.approx(a * b * c, rel=1e-12)
    assert mp.mass == pytest.approx(m, rel=1e-12)
    np.testing.assert_allclose(mp.com, shift, rtol=0, atol=1e-10)
    np.testing.assert_allclose(mp.inertia, R @ I_local @ R.T, rtol=0, atol=1e-12 * I_local.max())
    w, axes = mp.principal()
    np.testing.assert_allclose(w, np.sort(np.diag(I_local)), rtol=1e-10)
    assert np.linalg.det(axes) == pytest.approx(1.0)
    assert mp.density == pytest.approx(RHO)


def test_inertia_about_a_point_is_parallel_axis():
    mp = mass_properties(_box(10, 20, 30), 1.0)
    d = np.array([5.0, 0.0, 0.0])
    expected = mp.inertia + mp.mass * (d @ d * np.eye(3) - np.outer(d, d))
    np.testing.assert_allclose(mp.inertia_about(-d), expected)


def test_inside_out_box_gives_the_same_solid():
    box = _box(10, 20, 30, shift=(1, 2, 3))
    inverted = box.copy()
    inverted.invert()
    a, b = mass_properties(box, RHO), mass_properties(inverted, RHO)
    assert b.mass == pytest.approx(a.mass) and b.volume > 0
    np.testing.assert_allclose(b.com, a.com)
    np.testing.assert_allclose(b.inertia, a.inertia)


@pytest.mark.parametrize("subdivisions", [2, 3, 4])
def test_icosphere_within_its_discretisation_bounds(subdivisions):
    R = 20.0
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=R)
    mp = mass_properties(sphere, RHO)
    # The polyhedron contains the ball touching its nearest face plane and lies inside the
    # circumscribed ball; volume and polar moment are monotone under inclusion.
    n = sphere.face_normals
    r_in = np.abs(np.einsum("ij,ij->i", n, sphere.vertices[sphere.faces[:, 0]])).min()
    r_out = np.linalg.norm(sphere.vertices, axis=1).max()
    assert r_out == pytest.approx(R)
    V = lambda r: 4 / 3 * math.pi * r ** 3  # noqa: E731
    I = lambda r: 8 / 15 * math.pi * RHO * r ** 5  # noqa: E731  (each axis of a ball)
    assert V(r_in) <= mp.volume <= V(r_out)
    for k in range(3):
        assert I(r_in) <= mp.inertia[k, k] <= I(r_out)
    np.testing.assert_allclose(mp.com, 0.0, atol=1e-9 * R)
    off_diag = mp.inertia - np.diag(np.diag(mp.inertia))
    assert np.abs(off_diag).max() < 1e-9 * mp.inertia[0, 0]


def test_icosphere_error_falls_with_edge_length_squared():
    # Each subdivision halves the edges, so an inscribed polyhedron's error drops about 4×.
    R = 20.0
    err = [1 - mass_properties(trimesh.creation.icosphere(subdivisions=s, radius=R), RHO).volume
           / (4 / 3 * math.pi * R ** 3) for s in (2, 3, 4, 5)]
    ratios = np.array(err[:-1]) / np.array(err[1:])
    assert err[-1] > 0 and np.all((ratios > 3.5) & (ratios < 4.5)), (err, ratios)


def test_open_mesh_error_names_mesh_and_boundary():
    box = _box(10, 10, 10)
    open_box = trimesh.Trimesh(vertices=box.vertices, faces=box.faces[1:], process=False)
    with pytest.raises(GeometryError) as err:
        mass_properties(open_box, RHO, name="femoral cartilage")
    msg = str(err.value)
    assert "femoral cartilage" in msg and "open: 3 boundary edges in 1 loop" in msg


def test_non_manifold_and_flipped_faces_are_named():
    box = _box(10, 10, 10)
    # A fin on an existing edge: that edge now has three faces (and the fin adds two open edges).
    e = box.edges_unique[0]
    fin_v = np.vstack([box.vertices, box.vertices[e].mean(axis=0) + [0.0, 0.0, 50.0]])
    fin_f = np.vstack([box.faces, [[e[0], e[1], len(box.vertices)]]])
    with pytest.raises(GeometryError, match="non-manifold: 1 edge shared by more than two faces"):
        mass_properties(trimesh.Trimesh(fin_v, fin_f, process=False), RHO, name="fin")
    flipped = box.faces.copy()
    flipped[0] = flipped[0, ::-1]
    with pytest.raises(GeometryError, match="inconsistent winding: 3 edges"):
        mass_properties(trimesh.Trimesh(box.vertices, flipped, process=False), RHO)


def test_flat_or_empty_mesh_and_bad_density():
    flat = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                           faces=[[0, 1, 2], [0, 2, 1]], process=False)
    with pytest.raises(GeometryError, match="encloses no volume"):
        mass_properties(flat, RHO, name="flat")
    with pytest.raises(GeometryError, match="empty"):
        mass_properties(trimesh.Trimesh(np.zeros((0, 3)), np.zeros((0, 3), int)), RHO)
    with pytest.raises(InputError, match="density"):
        mass_properties(_box(1, 1, 1), -1.0)


def test_real_patella_bone_matches_trimesh(jam_knee):
    bone = load_mesh(jam_knee / "lenhart2015-R-patella-bone.stl")
    assert topology(bone).is_closed
    mp = mass_properties(bone, RHO, name="patella")
    ref = trimesh.triangles.mass_properties(bone.triangles, density=RHO)
    assert mp.volume == pytest.approx(ref["volume"], rel=1e-9)
    np.testing.assert_allclose(mp.com, ref["center_mass"], atol=1e-9)
    np.testing.assert_allclose(mp.inertia, ref["inertia"], rtol=1e-8, atol=1e-12 * mp.inertia.max())
    # A patella of ~13.5 cm³ and 1.08 g/cm³ weighs ~15 g.
    assert 10e-6 < mp.mass < 20e-6
