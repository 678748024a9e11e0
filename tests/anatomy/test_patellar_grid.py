"""Patellar contact grid: true element areas, centres and normals; the real patellar cartilage."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from kneeexu.anatomy.patellar_grid import PatellarGrid, articulating_faces, patellar_grid
from kneeexu.errors import GeometryError, InputError
from kneeexu.io.mesh import load_mesh


def _plate_yz(ny=24, nz=30, h=1.0, shift=(0.0, 0.0, 0.0)):
    """Flat grid in x = 0 spanning y ∈ [0, ny·h], z ∈ [0, nz·h], normals −x (posterior)."""
    y, z = np.meshgrid(np.arange(ny + 1) * h, np.arange(nz + 1) * h, indexing="ij")
    v = np.column_stack([np.zeros(y.size), y.ravel(), z.ravel()]) + shift
    idx = np.arange(y.size).reshape(ny + 1, nz + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    mesh = trimesh.Trimesh(v, f, process=False)
    if mesh.face_normals[0, 0] > 0:
        mesh.invert()
    return mesh


def test_flat_plate_aligned_cells_are_exactly_9mm2():
    plate = _plate_yz()
    grid = patellar_grid(plate)
    assert isinstance(grid, PatellarGrid)
    np.testing.assert_allclose(grid.plane_normal, [-1, 0, 0], atol=1e-12)
    # The 30 mm side is the principal direction; the centroid (a grid corner) sits mid-plate.
    np.testing.assert_allclose(np.abs(grid.axes[0]), [0, 0, 1], atol=1e-12)
    assert len(grid) == 10 * 8
    np.testing.assert_allclose(grid.areas, 9.0, rtol=1e-12)
    assert grid.total_area == pytest.approx(720.0, rel=1e-12)
    np.testing.assert_allclose(grid.normals, np.tile([-1.0, 0, 0], (80, 1)), atol=1e-12)
    # Centres are the cell centres: 1.5 mm from the cell's corner along both axes.
    local = (grid.centres - grid.origin) @ grid.axes.T / grid.cell
    np.testing.assert_allclose(local, grid.cells + 0.5, atol=1e-12)
    assert len(np.unique(grid.cells, axis=0)) == len(grid)


def test_flat_plate_unaligned_grid_keeps_interior_cells_and_total_area():
    plate = _plate_yz(h=0.5, ny=48, nz=60)
    grid = patellar_grid(plate, axes=[[0, 0, 1], [0, 1, 0]], origin=[0.0, 1.0, 0.0])
    interior = np.isclose(grid.areas, 9.0, rtol=1e-12)
    # y from 1.0: rows [1, 4), ..., [22, 25) → 7 full rows; z from 0: 10 full columns.
    assert interior.sum() == 7 * 10
    assert grid.total_area == pytest.approx(plate.area, rel=1e-12)
    faces = np.concatenate(grid.face_indices)
    assert len(faces) == len(plate.faces) and len(np.unique(faces)) == len(faces)


def test_only_faces_towards_the_femur_count():
    box = trimesh.creation.box(extents=(6.0, 24.0, 30.0))
    grid = patellar_grid(box)
    facing = articulating_faces(box)
    assert box.area_faces[facing].sum() == pytest.approx(24 * 30)
    assert grid.total_area == pytest.approx(24 * 30, rel=1e-12)
    assert all((box.face_normals[f, 0] < -0.99).all() for f in grid.face_indices)


def test_curved_surface_areas_sum_to_surface_area():
    # A spherical cap (R 25 mm, 55° half angle) around −x, like a patellar ridge seen from behind.
    R = 25.0
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=R)
    keep = sphere.face_normals[:, 0] < -math.cos(math.radians(55))
    cap = trimesh.Trimesh(sphere.vertices, sphere.faces[keep], process=True)
    grid = patellar_grid(cap)
    assert grid.total_area == pytest.approx(cap.area, rel=1e-12)
    assert grid.total_area == pytest.approx(2 * math.pi * R * R * (1 - math.cos(math.radians(55))),
                                            rel=0.01)
    # Curved cells carry more than their 9 mm² projection, never less (full interior cells).
    full = grid.areas > 9.0 - 1e-9
    assert full.sum() > 0.5 * len(grid) and grid.areas.max() > 9.5
    np.testing.assert_allclose(np.linalg.norm(grid.normals, axis=1), 1.0)
    # Normals are radial on a sphere: centre·normal ≈ R·(cos of half a cell's angle spread).
    assert (np.einsum("ij,ij->i", grid.centres, grid.normals) > 0.99 * R).all()
    faces = np.concatenate(grid.face_indices)
    assert np.array_equal(np.sort(faces), np.arange(len(cap.faces)))
    for area, f in zip(grid.areas, grid.face_indices):
        assert area == pytest.approx(cap.area_faces[f].sum())


def test_bad_inputs():
    plate = _plate_yz(4, 4)
    with pytest.raises(InputError, match="cell size"):
        patellar_grid(plate, cell=0.0)
    with pytest.raises(GeometryError, match="faces the femur"):
        patellar_grid(plate, facing=(1.0, 0.0, 0.0))


def test_real_patellar_cartilage(jam_knee):
    surface = load_mesh(jam_knee / "lenhart2015-R-patella-cartilage.stl", units="m")
    grid = patellar_grid(surface)
    facing = articulating_faces(surface)
    print(f"\nlenhart2015 patellar cartilage: {len(grid)} elements of 3 mm (source: 100), "
          f"articulating area {grid.total_area:.0f} of {surface.area:.0f} mm², element area "
          f"median {np.median(grid.areas):.1f} mm², {np.sum(grid.areas < 4.5)} under half a cell")
    assert grid.total_area == pytest.approx(surface.area_faces[facing].sum(), rel=1e-12)
    # The cartilage's articulating face looks posterior (−x in the patella frame).
    assert grid.plane_normal[0] < -0.99
    assert len(grid) == 140  # this implementation on this data; the source subject had 100
