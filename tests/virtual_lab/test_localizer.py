import numpy as np
import pytest
from scipy.spatial.distance import pdist

from kneeexu.errors import InputError
from kneeexu.virtual_lab import localizer_cluster, misplaced


def test_cluster_layout():
    n = np.array([1.0, 2.0, 2.0]) / 3.0
    loc = localizer_cluster("T", "tibia", (10, 20, 30), n, size=40.0, height=10.0)
    assert loc.names == ["T1", "T2", "T3", "T4"] and loc.body == "tibia"
    p = loc.local()
    heights = (p - [10, 20, 30]) @ n
    assert np.allclose(heights, [0, 0, 0, 10])  # only marker 4 is raised: not coplanar
    assert np.allclose(np.sort(pdist(p[:3])), [40, 40, 40 * np.sqrt(2)])
    assert np.allclose((p[0] + p[2]) / 2, [10, 20, 30])  # the plate is centred at centre
    with pytest.raises(ValueError):  # frozen: stored positions are read-only
        loc.markers["T1"][0] = 1.0


def test_misplaced_is_rigid_and_moves_as_asked():
    loc = localizer_cluster("F", "femur", (0, 50, 0), (1, 0, 0))
    moved = misplaced(loc, translation=(5, -3, 2), rotation_deg=(0, 0, 90))
    assert np.allclose(pdist(moved.local()), pdist(loc.local()))
    assert np.allclose(moved.centroid(), loc.centroid() + [5, -3, 2])
    d0 = loc.local() - loc.centroid()
    d1 = moved.local() - moved.centroid()
    assert np.allclose(d1, d0 @ np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]]).T)  # 90 deg about z
    assert moved.names == loc.names and moved.body == "femur"


def test_bad_normal_raises():
    with pytest.raises(InputError, match="normal"):
        localizer_cluster("F", "femur", (0, 0, 0), (0, 0, 0))
