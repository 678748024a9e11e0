"""Signed-distance field: accuracy against trimesh's exact distance, sign rules, cache."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from kneeexu.contact.sdf import SignedDistanceField, build_sdf, cache_key
from kneeexu.errors import InputError
from kneeexu.io.mesh import load_mesh

from .shapes import plane_mesh


def _near_surface_samples(mesh, n, reach, seed):
    """Points at signed offsets in [−reach, reach] along face normals from random face centres."""
    rng = np.random.default_rng(seed)
    f = rng.integers(0, len(mesh.faces), n)
    return mesh.triangles_center[f] + mesh.face_normals[f] * rng.uniform(-reach, reach, (n, 1))


def _exact_signed(mesh, p):
    """trimesh's exact distance, signed by (p − closest)·(normal of the closest face)."""
    closest, dist, tri = trimesh.proximity.closest_point(mesh, p)
    sign = np.sign(np.einsum("ij,ij->i", p - closest, mesh.face_normals[tri]))
    return sign * dist, closest


def test_closed_sphere_matches_exact_distance_and_is_negative_inside():
    mesh = trimesh.creation.icosphere(subdivisions=4, radius=10.0)
    sdf = build_sdf(mesh, spacing=0.5, margin=2.0, band=2.0, cache=False)
    # Exact nodes cover |d| ≤ band; a cell is wholly inside that for |d| < band − √3·spacing.
    reach = 2.0 - np.sqrt(3.0) * 0.5
    p = _near_surface_samples(mesh, 3000, reach, seed=1)
    exact, _ = _exact_signed(mesh, p)
    d, g = sdf.query(p)
    err = np.abs(d - exact)
    print(f"\nicosphere R=10, 5120 faces, 0.5 mm grid: |error| max {err.max():.4f} mm, "
          f"RMS {np.sqrt(np.mean(err ** 2)):.4f} mm over |d| < {reach:.2f} mm")
    # Trilinear error of a sphere's field: ≤ h²/(8R)·3 ≈ 0.01 mm for h = 0.5, R = 10.
    assert err.max() < 0.01
    assert sdf.query([[0.0, 0.0, 9.0]])[0][0] < -0.9  # 1 mm inside
    assert sdf.query([[0.0, 0.0, 11.0]])[0][0] > 0.9
    # Far inside the band the field is clamped to −band (sign of the nearest band node).
    assert sdf.query([[0.0, 0.0, 0.0]])[0][0] == pytest.approx(-2.0)


@pytest.mark.shared_data
def test_real_open_cartilage_surface_matches_trimesh(jam_knee):
    """Lenhart tibial cartilage (an open articulating surface, 8602 faces)."""
    mesh = load_mesh(jam_knee / "lenhart2015-R-tibia-cartilage.stl", units="m")
    sdf = build_sdf(mesh, cache=False)
    print(f"\ntibial cartilage SDF {sdf.shape} built in {sdf.build_seconds:.2f} s")
    p = _near_surface_samples(mesh, 6000, 2.5, seed=2)
    exact, closest = _exact_signed(mesh, p)
    d, _ = sdf.query(p)
    # Distance of each closest point to the open rim: within a cell or so of the rim the field
    # changes sign across the rim's normal plane by design (nothing to penetrate beyond it).
    edges = mesh.edges_sorted[trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)]
    t = np.linspace(0.0, 1.0, 9)[:, None, None]
    rim = (mesh.vertices[edges[:, 0]] * (1 - t) + mesh.vertices[edges[:, 1]] * t).reshape(-1, 3)
    off_rim = cKDTree(rim).query(closest)[0] > 1.0
    err = np.abs(d - exact)
    contact_zone = off_rim & (np.abs(exact) < 1.5)
    accurate = off_rim & (np.abs(exact) < sdf.band - np.sqrt(3.0) * sdf.spacing)
    rms = np.sqrt(np.mean(err[contact_zone] ** 2))
    print(f"  |error| within 1.5 mm of the surface, > 1 mm from the rim ({contact_zone.sum()} pts):"
          f" max {err[contact_zone].max():.4f} mm, RMS {rms:.4f} mm; |d| < band − √3·h off the rim: max {err[accurate].max():.4f}, "
          f"RMS {np.sqrt(np.mean(err[accurate] ** 2)):.4f} mm")
    # 0.05 mm: 10 % of the grid spacing, 2-5 % of typical cartilage penetrations (measured
    # 0.039 mm max, 0.004 mm RMS; the excess over a smooth surface comes from the segmented
    # mesh's creases, where the exact field has kinks that a trilinear cell smooths).
    assert err[contact_zone].max() < 0.05
    assert rms < 0.01
    clear = off_rim & (np.abs(exact) > 0.05)
    assert np.all(np.sign(d[clear]) == np.sign(exact[clear]))


def test_open_surface_sign_rule_at_the_rim():
    patch = plane_mesh(5.0, 1.0)  # z = 0, |x|, |y| ≤ 5, normals +z
    sdf = build_sdf(patch, spacing=0.25, margin=2.0, band=2.0, cache=False)
    d, g = sdf.query([[0.0, 0.0, 0.5], [0.0, 0.0, -0.5], [6.0, 0.0, -0.5], [1.0, 2.0, -1.2]])
    assert d == pytest.approx([0.5, -0.5, np.hypot(1.0, 0.5), -1.2], abs=1e-6)
    assert g[0] == pytest.approx([0.0, 0.0, 1.0], abs=1e-6)
    assert g[1] == pytest.approx([0.0, 0.0, 1.0], abs=1e-6)


def test_direction_is_continuous_close_to_the_gradient_and_outside_is_clamped():
    sdf = build_sdf(trimesh.creation.icosphere(subdivisions=3, radius=6.0), spacing=0.5,
                    margin=2.0, band=2.0, cache=False)
    rng = np.random.default_rng(3)
    # Within 1 mm of the surface, where contacts look (the band clamp is 2 mm away).
    p = rng.normal(size=(400, 3))
    p *= (6.0 + rng.uniform(-1.0, 1.0, (400, 1))) / np.linalg.norm(p, axis=1, keepdims=True)
    _, g = sdf.query(p)
    h = 1e-6
    fd = np.stack([(sdf.query(p + h * e)[0] - sdf.query(p - h * e)[0]) / (2 * h)
                   for e in np.eye(3)], axis=1)
    # The interpolated nodal gradient differs from the trilinear value's own gradient by
    # O(spacing x curvature) = 0.5 mm / 6 mm here.
    assert np.abs(fd - g).max() < 0.15
    np.testing.assert_allclose(np.linalg.norm(g, axis=1), 1.0, atol=0.05)
    # Continuous across a grid plane x = const, where the trilinear gradient jumps.
    on_plane = p.copy()
    on_plane[:, 0] = sdf.origin[0] + 0.5 * np.round((p[:, 0] - sdf.origin[0]) / 0.5)
    eps = np.array([1e-9, 0.0, 0.0])
    (d_lo, g_lo), (d_hi, g_hi) = sdf.query(on_plane - eps), sdf.query(on_plane + eps)
    assert np.abs(g_hi - g_lo).max() < 1e-6 and np.abs(d_hi - d_lo).max() < 1e-6
    fd_lo = (sdf.query(on_plane - eps)[0] - sdf.query(on_plane - 2 * eps * 1e3)[0]) / (2e-6 - 1e-9)
    fd_hi = (sdf.query(on_plane + 2 * eps * 1e3)[0] - sdf.query(on_plane + eps)[0]) / (2e-6 - 1e-9)
    assert np.abs(fd_hi - fd_lo).max() > 1e-3  # the value's own slope does jump there
    d, g = sdf.query([[100.0, 0.0, 0.0]])
    assert d[0] == 2.0 and np.all(g == 0.0)


def test_cache_hit_loads_the_same_field_faster(tmp_path, monkeypatch):
    monkeypatch.setenv("KNEEEXU_CACHE", str(tmp_path))
    mesh = trimesh.creation.icosphere(subdivisions=4, radius=10.0)
    cold = build_sdf(mesh, spacing=0.5, margin=2.0, band=2.0)
    path = tmp_path / "sdf" / f"{cache_key(mesh, 0.5, 2.0, 2.0)}.npz"
    assert not cold.from_cache and path.is_file()
    warm = build_sdf(mesh, spacing=0.5, margin=2.0, band=2.0)
    print(f"\nSDF {cold.shape}: build {cold.build_seconds * 1e3:.0f} ms, "
          f"cache load {warm.build_seconds * 1e3:.0f} ms")
    assert warm.from_cache
    assert np.array_equal(warm.values, cold.values) and np.array_equal(warm.origin, cold.origin)
    assert warm.build_seconds < cold.build_seconds
    assert SignedDistanceField.load(path).key == cold.key
    assert cache_key(mesh, 0.25, 2.0, 2.0) != cold.key
    moved = mesh.copy()
    moved.vertices[0, 0] += 1e-9
    assert cache_key(moved, 0.5, 2.0, 2.0) != cold.key


def test_bad_grid_parameters_are_input_errors():
    mesh = trimesh.creation.icosphere(subdivisions=1)
    with pytest.raises(InputError, match="margin"):
        build_sdf(mesh, margin=1.0, band=2.0, cache=False)
    with pytest.raises(InputError, match="spacing"):
        build_sdf(mesh, spacing=0.0, cache=False)
