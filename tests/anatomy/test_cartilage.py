"""Cartilage by offsetting subchondral bone, and the closed shell between the two."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from kneeexu.anatomy.cartilage import (articular_surface, cartilage_volume_mesh, cone_region,
                                       face_normals, offset_surface, region_faces)
from kneeexu.contact.sdf import build_sdf
from kneeexu.anatomy.mass_properties import mass_properties
from kneeexu.anatomy.topology import topology
from kneeexu.errors import GeometryError, InputError
from kneeexu.io.mesh import load_mesh
from kneeexu.units import DENSITY_BONE


def _plate(nx=30, ny=24, h=1.0):
    """Flat open grid in z = 0, normals +z, nx × ny squares of h mm."""
    x, y = np.meshgrid(np.arange(nx + 1) * h, np.arange(ny + 1) * h, indexing="ij")
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    idx = np.arange(v.shape[0]).reshape(nx + 1, ny + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return trimesh.Trimesh(v, f, process=False)


@pytest.mark.parametrize("inside_out", [False, True])
def test_sphere_offset_by_t_has_radius_R_plus_t(inside_out):
    R, t = 20.0, 2.0
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=R)
    if inside_out:
        sphere.invert()  # outward is still outward: it comes from the closed solid
    r = np.linalg.norm(offset_surface(sphere, t).vertices, axis=1)
    # Angle-weighted vertex normals of an icosphere are radial to within a small angle δ,
    # and R + t·cos δ ≥ R + t(1 − δ²/2).
    np.testing.assert_allclose(r, R + t, atol=1e-4)


def test_per_vertex_thickness_on_a_plate():
    plate = _plate()
    t = 1.0 + 0.05 * plate.vertices[:, 0]
    top = offset_surface(plate, t)
    np.testing.assert_allclose(top.vertices[:, :2], plate.vertices[:, :2], atol=1e-12)
    np.testing.assert_allclose(top.vertices[:, 2], t, atol=1e-12)
    solid = cartilage_volume_mesh(plate, t)
    assert topology(solid).is_closed
    # Thickness linear in x: the shell's volume is the plate area times the mean thickness.
    assert mass_properties(solid, 1.0).volume == pytest.approx(30 * 24 * (1.0 + 0.05 * 15), rel=1e-12)


def test_closed_surface_gives_nested_shells():
    R, t = 20.0, 2.0
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=R)
    solid = cartilage_volume_mesh(sphere, t)
    topo = topology(solid)
    assert topo.is_closed and topo.components == 2
    expected = mass_properties(offset_surface(sphere, t), 1.0).volume - mass_properties(sphere, 1.0).volume
    assert mass_properties(solid, 1.0).volume == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(4 / 3 * math.pi * ((R + t) ** 3 - R ** 3), rel=0.01)


def test_cone_region_and_vertex_mask():
    R, t = 20.0, 2.0
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=R)
    faces = cone_region(sphere, (0, -1, 0), 60.0)
    assert 0 < faces.sum() < len(sphere.faces)
    cap = cartilage_volume_mesh(sphere, t, region=faces)
    assert topology(cap).is_closed and topology(cap).components == 1
    shell_cap = 2 * math.pi / 3 * (1 - math.cos(math.radians(60))) * ((R + t) ** 3 - R ** 3)
    assert mass_properties(cap, 1.0).volume == pytest.approx(shell_cap, rel=0.02)
    # A vertex mask selects the faces whose three corners are in it.
    vmask = np.zeros(len(sphere.vertices), dtype=bool)
    vmask[np.unique(sphere.faces[faces])] = True
    sel = region_faces(sphere, vmask)
    assert sel[faces].all() and vmask[sphere.faces[sel]].all()
    assert sel.sum() < faces.sum() + 0.1 * len(sphere.faces)
    patch = offset_surface(sphere, t, region=faces)
    assert len(patch.faces) == faces.sum()


def test_bad_inputs_are_reported():
    plate = _plate(4, 4)
    with pytest.raises(InputError, match="non-negative"):
        offset_surface(plate, -1.0)
    with pytest.raises(InputError, match="one value per vertex"):
        offset_surface(plate, np.ones(3))
    with pytest.raises(GeometryError, match="selects no faces"):
        offset_surface(plate, 1.0, region=np.zeros(len(plate.faces), dtype=bool))
    with pytest.raises(InputError, match="boolean mask"):
        offset_surface(plate, 1.0, region=np.zeros(7, dtype=bool))
    bad = plate.faces.copy()
    bad[0] = bad[0, ::-1]
    with pytest.raises(GeometryError, match="inconsistent winding"):
        cartilage_volume_mesh(trimesh.Trimesh(plate.vertices, bad, process=False), 1.0, name="femur")


def test_real_femur_subchondral_bone_is_an_open_patch_offset_by_2mm(jam_knee):
    bone = load_mesh(jam_knee / "lenhart2015-R-femur-subchondral-bone.stl", units="m")
    topo = topology(bone)
    print(f"\nlenhart2015 femur subchondral bone: {len(bone.faces)} faces, "
          f"area {bone.area:.0f} mm², {topo.describe()}")
    assert not topo.is_closed and topo.boundary_loops == 1 and topo.components == 1
    assert topo.nonmanifold_edges == 0 and topo.misoriented_edges == 0

    t = 2.0
    art = offset_surface(bone, t)
    # Its normals point out of the bone: moving along them enlarges the convex condyles.
    assert art.area > 1.1 * bone.area
    rng = np.random.default_rng(0)
    sample = art.vertices[rng.choice(len(art.vertices), 1500, replace=False)]
    _, dist, _ = trimesh.proximity.closest_point(bone, sample)
    # Clearance from the bone is t except in a few concave spots (the notch) where the offset
    # comes closer to a neighbouring part of the bone.
    assert np.median(dist) == pytest.approx(t, abs=1e-3)
    assert np.mean(dist > 0.99 * t) > 0.98 and dist.max() <= t + 1e-9
    folded = (np.einsum("ij,ij->i", face_normals(bone), face_normals(art)) < 0).sum()
    assert folded < 1e-3 * len(bone.faces)

    solid = cartilage_volume_mesh(bone, t, name="femoral cartilage")
    assert topology(solid).is_closed
    mp = mass_properties(solid, DENSITY_BONE, name="femoral cartilage")
    # Between area×t of the bone side and of the larger articulating side.
    assert t * bone.area < mp.volume < t * art.area
    print(f"femoral cartilage (built, {t} mm): {mp.volume:.0f} mm³, {mp.mass * 1e6:.1f} g, "
          f"articulating area {art.area:.0f} mm², {folded} folded faces")


def test_articular_surface_is_the_top_sheet_and_its_depth_keeps_growing():
    plate = _plate()
    solid = cartilage_volume_mesh(plate, 2.0)
    sheet = articular_surface(solid, plate)
    assert not topology(sheet).is_closed
    np.testing.assert_allclose(sheet.vertices[:, 2], 2.0, atol=1e-12)
    np.testing.assert_allclose(face_normals(sheet), np.tile([0.0, 0.0, 1.0], (len(sheet.faces), 1)),
                               atol=1e-12)
    assert sheet.area == pytest.approx(30 * 24, rel=1e-12)
    # Depth below the articular surface at the plate's centre: the closed shell's field turns
    # back at mid-thickness (1 mm), the sheet's keeps growing into the bone.
    z = np.linspace(1.9, -0.5, 13)
    probe = np.column_stack([np.full_like(z, 15.2), np.full_like(z, 12.3), z])
    d_sheet, _ = build_sdf(sheet, spacing=0.25, cache=False).query(probe)
    d_shell, _ = build_sdf(solid, spacing=0.25, cache=False).query(probe)
    np.testing.assert_allclose(d_sheet, z - 2.0, atol=1e-9)
    assert d_shell.min() == pytest.approx(-0.9, abs=1e-9)  # at z = 1.1 and 0.9
    assert d_shell[-1] == pytest.approx(0.5, abs=1e-9)  # below the plate: outside the shell


def test_articular_surface_needs_a_closed_solid():
    with pytest.raises(GeometryError, match="closed cartilage solid"):
        articular_surface(offset_surface(_plate(), 2.0), _plate(), source="plate.stl")
