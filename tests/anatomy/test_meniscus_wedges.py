"""Meniscus wedges: count per arc, exact mass conservation, frames; real Smith 2019 menisci."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from kneeexu.anatomy.mass_properties import mass_properties, volume_integrals
from kneeexu.anatomy.meniscus_wedges import MeniscusWedge, fit_centre, section_meniscus
from kneeexu.anatomy.topology import topology
from kneeexu.errors import GeometryError
from kneeexu.io.mesh import load_mesh
from kneeexu.units import DENSITY_MENISCUS

CENTRE = np.array([3.0, -20.0, 5.0])


def c_torus(arc_deg=270.0, start_deg=40.0, R=20.0, r=4.0, n_arc=100, n_tube=16, centre=CENTRE):
    """Closed torus segment in the plane ⟂ y (a C-shaped 'meniscus'), θ measured about +y from
    +x (towards −z), end faces capped by fans."""
    theta = np.radians(start_deg + np.linspace(0.0, arc_deg, n_arc + 1))
    phi = np.linspace(0.0, 2 * math.pi, n_tube, endpoint=False)
    e1, e2, ax = np.array([1.0, 0, 0]), np.array([0, 0, -1.0]), np.array([0, 1.0, 0])
    T, P = np.meshgrid(theta, phi, indexing="ij")
    rho = R + r * np.cos(P)
    v = (rho[..., None] * (np.cos(T)[..., None] * e1 + np.sin(T)[..., None] * e2)
         + (r * np.sin(P))[..., None] * ax).reshape(-1, 3)
    idx = np.arange(v.shape[0]).reshape(n_arc + 1, n_tube)
    a, b = idx[:-1], idx[1:]
    a1, b1 = np.roll(a, -1, axis=1), np.roll(b, -1, axis=1)
    faces = [np.column_stack([a.ravel(), b.ravel(), b1.ravel()]),
             np.column_stack([a.ravel(), b1.ravel(), a1.ravel()])]
    ends = []
    for k, th in ((0, theta[0]), (n_arc, theta[-1])):
        ends.append(R * (math.cos(th) * e1 + math.sin(th) * e2))
        c_id = len(v) + len(ends) - 1
        ring = idx[k]
        fan = np.column_stack([np.full(n_tube, c_id), ring, np.roll(ring, -1)])
        # Each cap runs round its ring opposite to the tube faces that share the ring's edges.
        faces.append(fan if k == 0 else fan[:, ::-1])
    mesh = trimesh.Trimesh(np.vstack([v, ends]) + centre, np.vstack(faces), process=False)
    if volume_integrals(mesh.vertices, mesh.faces)[0] < 0:
        mesh.invert()
    return mesh


def test_torus_segment_is_closed_and_centre_is_found():
    mesh = c_torus()
    assert topology(mesh).is_closed and mesh.volume > 0
    centre, radius = fit_centre(mesh)
    np.testing.assert_allclose(centre, CENTRE, atol=1e-6)
    assert radius == pytest.approx(20.0, abs=0.05)


@pytest.mark.parametrize("arc", [270.0, 190.0, 95.0])
def test_wedge_count_is_arc_over_10_and_mass_is_conserved(arc):
    mesh = c_torus(arc_deg=arc, n_arc=int(arc / 2.7))
    wedges = section_meniscus(mesh, name="synthetic")
    assert len(wedges) == math.ceil(arc / 10 - 1e-9)
    assert all(isinstance(w, MeniscusWedge) for w in wedges)
    whole = mass_properties(mesh, DENSITY_MENISCUS)
    masses = np.array([w.mass_properties.mass for w in wedges])
    assert masses.sum() == pytest.approx(whole.mass, rel=1e-9)
    assert all(topology(w.mesh).is_closed for w in wedges)
    spans = np.degrees([w.span for w in wedges])
    np.testing.assert_allclose(spans[:-1], 10.0, atol=1e-9)
    assert spans.sum() == pytest.approx(arc, abs=1e-4)  # angles about the fitted centre (±1e-7 mm)
    # Full interior wedges of a uniform tube weigh the same, up to the tube's faceting.
    full = masses[1:-1] if arc % 10 else masses
    assert np.ptp(full) < 0.01 * full.mean()
    # Sector centres of mass reassemble the whole one.
    com = (masses[:, None] * np.array([w.mass_properties.com for w in wedges])).sum(0) / masses.sum()
    np.testing.assert_allclose(com, whole.com, atol=1e-8)


def test_wedge_frames_point_along_the_arc():
    wedges = section_meniscus(c_torus())
    for w in wedges:
        R = w.rotation()
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(w.axial, [0, 1, 0])
        to_com = w.mass_properties.com - w.centre
        to_com -= (to_com @ w.axial) * w.axial
        # The radial unit vector points from the centre to the wedge (its mid-angle).
        assert to_com @ w.radial / np.linalg.norm(to_com) > math.cos(math.radians(0.5))
        assert abs(to_com @ w.circumferential) < 0.01 * np.linalg.norm(to_com)
    # θ increases along the C: each wedge follows its predecessor by +10°.
    mids = np.array([w.mid_angle for w in wedges])
    np.testing.assert_allclose(np.diff(mids), math.radians(10.0), atol=1e-9)
    cross = np.cross(wedges[0].radial, wedges[1].radial)
    assert cross @ wedges[0].axial > 0


def test_explicit_centre_and_axis_on_a_tilted_meniscus():
    mesh = c_torus(arc_deg=200.0, n_arc=74)
    rot = Rotation.from_euler("xz", [25, -10], degrees=True).as_matrix()
    tilted = mesh.copy()
    tilted.vertices = (mesh.vertices - CENTRE) @ rot.T + [10.0, 0.0, 0.0]
    axis = rot @ [0.0, 1.0, 0.0]
    upright = section_meniscus(mesh, centre=CENTRE)
    tilt = section_meniscus(tilted, axis=axis, centre=[10.0, 0.0, 0.0], reference=rot @ [1, 0, 0])
    assert len(tilt) == len(upright) == 20
    np.testing.assert_allclose([w.mass_properties.mass for w in tilt],
                               [w.mass_properties.mass for w in upright], rtol=1e-9)
    np.testing.assert_allclose(tilt[3].axial, axis, atol=1e-12)


def test_end_sliver_joins_its_neighbour_unless_asked_not_to():
    mesh = c_torus(arc_deg=270.5, n_arc=100)
    merged = section_meniscus(mesh)
    split = section_meniscus(mesh, min_end_deg=0.0)
    assert len(merged) == 27 and len(split) == 28
    assert math.degrees(merged[-1].span) == pytest.approx(10.5)
    total = sum(w.mass_properties.mass for w in merged)
    assert total == pytest.approx(sum(w.mass_properties.mass for w in split), rel=1e-9)


def test_start_angle_with_empty_sectors_skipped():
    mesh = c_torus(arc_deg=90.0, start_deg=40.0, n_arc=40)
    # Sectors on a fixed 10° grid from θ = 0: 40°..130° fills nine of them, the rest are empty.
    wedges = section_meniscus(mesh, start_angle=0.0)
    assert len(wedges) == 9
    np.testing.assert_allclose(np.degrees(wedges[0].angle_start), 40.0, atol=1e-4)
    assert sum(w.mass_properties.mass for w in wedges) == pytest.approx(
        mass_properties(mesh, DENSITY_MENISCUS).mass, rel=1e-9)


def test_open_meniscus_is_refused():
    mesh = c_torus()
    holed = trimesh.Trimesh(mesh.vertices, mesh.faces[1:], process=False)
    with pytest.raises(GeometryError, match="lateral meniscus cannot be cut.*open: 3 boundary edges in 1 loop"):
        section_meniscus(holed, name="lateral meniscus")


@pytest.mark.parametrize("side, expected", [("medial", 23), ("lateral", 29)])
def test_real_smith2019_menisci(jam_knee, side, expected):
    mesh = load_mesh(jam_knee / f"smith2019-R-{side}-meniscus.stl", units="m")
    assert topology(mesh).is_closed
    wedges = section_meniscus(mesh, name=f"{side} meniscus")
    whole = mass_properties(mesh, DENSITY_MENISCUS)
    masses = np.array([w.mass_properties.mass for w in wedges])
    arc = math.degrees(wedges[-1].angle_end - wedges[0].angle_start)
    centre, radius = fit_centre(mesh)
    print(f"\nsmith2019 {side} meniscus: {len(wedges)} wedges (source subject: "
          f"{19 if side == 'medial' else 25}), arc {arc:.1f}°, centre {np.round(centre, 2)} mm, "
          f"radius {radius:.1f} mm, mass {whole.mass * 1e6:.3f} g")
    assert masses.sum() == pytest.approx(whole.mass, rel=1e-9)
    assert all(topology(w.mesh).is_closed for w in wedges) and (masses > 0).all()
    assert len(wedges) == expected  # this implementation on this data; the source had 19/25
    # The lateral meniscus sits on the +z (lateral) side of a right knee, the medial on −z.
    assert (centre[2] > 0) == (side == "lateral")
