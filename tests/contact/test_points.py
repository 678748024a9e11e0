"""Contact points from a mesh: vertex areas, normals, region labels."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from kneeexu.contact import vertex_points

from .shapes import plane_mesh


def test_vertex_areas_sum_to_the_mesh_area_and_normals_follow_the_winding():
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=5.0)
    pts, nrm, area, labels = vertex_points(sphere)
    assert area.sum() == pytest.approx(sphere.area, rel=1e-12)
    assert np.einsum("ij,ij->i", nrm, pts / np.linalg.norm(pts, axis=1)[:, None]).min() > 0.99
    assert np.all(labels == 0)


def test_disjoint_pieces_get_separate_labels_largest_first():
    big = plane_mesh(4.0, 1.0)
    small = plane_mesh(1.0, 1.0)
    small.vertices[:, 0] += 20.0
    both = trimesh.util.concatenate([small, big])
    pts, nrm, area, labels = vertex_points(both)
    assert set(labels) == {0, 1}
    assert np.all(labels[pts[:, 0] > 10] == 1) and np.all(labels[pts[:, 0] < 10] == 0)
    assert nrm == pytest.approx(np.tile([0, 0, 1.0], (len(pts), 1)))
