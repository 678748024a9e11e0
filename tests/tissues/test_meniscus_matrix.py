"""Meniscus wedge-to-wedge 6×6 stiffness."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from kneeexu.errors import InputError
from kneeexu.tissues import meniscus_matrix as mm
from kneeexu.tissues.meniscus_matrix import MeniscusMatrixParams


def coupled(**over):
    values = dict(k_theta=300.0, k_r=120.0, k_z=80.0, k_theta_r=40.0, k_theta_z=-25.0,
                  k_r_z=15.0, tk_theta=900.0, tk_r=1500.0, tk_z=1100.0, damping_ratio=0.01,
                  name="medial")
    values.update(over)
    return MeniscusMatrixParams(**values)


def test_layout_symmetric_positive_definite():
    k = mm.stiffness_matrix(coupled())
    assert k.shape == (6, 6)
    np.testing.assert_array_equal(k, k.T)
    assert np.all(np.linalg.eigvalsh(k) > 0.0)
    assert (k[0, 0], k[1, 1], k[2, 2]) == (300.0, 120.0, 80.0)
    assert (k[0, 1], k[0, 2], k[1, 2]) == (40.0, -25.0, 15.0)
    np.testing.assert_array_equal(np.diag(k)[3:], [900.0, 1500.0, 1100.0])
    np.testing.assert_array_equal(k[:3, 3:], 0.0)


def test_damping_matrix_is_ratio_times_stiffness():
    p = coupled()
    np.testing.assert_allclose(mm.damping_matrix(p), 0.01 * mm.stiffness_matrix(p))


def test_rotation_preserves_eigenvalues_and_maps_forces():
    k = mm.stiffness_matrix(coupled())
    r = Rotation.from_euler("xyz", [0.3, -1.1, 2.0]).as_matrix()
    k2 = mm.rotate_to_frame(k, r)
    np.testing.assert_allclose(k2, k2.T, atol=1e-10)
    np.testing.assert_allclose(np.linalg.eigvalsh(k2[:3, :3]), np.linalg.eigvalsh(k[:3, :3]),
                               rtol=1e-12)
    np.testing.assert_allclose(np.linalg.eigvalsh(k2[3:, 3:]), [900.0, 1100.0, 1500.0],
                               rtol=1e-12)
    u_local = np.array([0.1, -0.2, 0.05, 0.01, 0.02, -0.03])
    t = np.kron(np.eye(2), r)
    np.testing.assert_allclose(k2 @ (t @ u_local), t @ (k @ u_local), rtol=1e-12)
    np.testing.assert_allclose(mm.rotate_to_frame(k2, r.T), k, atol=1e-10)


def test_rotation_broadcasts_over_wedges():
    k = mm.stiffness_matrix(coupled())
    rs = Rotation.from_euler("z", np.linspace(0, np.pi, 5)[:, None]).as_matrix()
    out = mm.rotate_to_frame(k, rs)
    assert out.shape == (5, 6, 6)
    np.testing.assert_allclose(out[2], mm.rotate_to_frame(k, rs[2]))


@pytest.mark.parametrize("bad", [np.diag([1.0, 1.0, -1.0]), 2.0 * np.eye(3), np.ones((3, 3))])
def test_rotation_rejects_non_rotations(bad):
    with pytest.raises(InputError, match="rotation"):
        mm.rotate_to_frame(np.eye(6), bad)


def test_non_pd_pair_coupling_rejected_with_message():
    with pytest.raises(InputError) as info:
        coupled(k_theta_r=200.0)  # 200² > 300·120
    msg = str(info.value)
    assert info.value.key == "k_theta_r"
    assert "'medial'" in msg and "not positive definite" in msg and "k_theta_r=200" in msg


def test_non_pd_triple_coupling_rejected_although_every_pair_passes():
    with pytest.raises(InputError, match="three couplings") as info:
        MeniscusMatrixParams(k_theta=1.0, k_r=1.0, k_z=1.0, k_theta_r=0.8, k_theta_z=0.8,
                             k_r_z=-0.8, tk_theta=1.0, tk_r=1.0, tk_z=1.0, name="lateral")
    assert "'lateral'" in str(info.value)


@pytest.mark.parametrize("field, value", [("k_r", 0.0), ("tk_z", -5.0), ("damping_ratio", -0.1)])
def test_nonpositive_diagonal_rejected(field, value):
    with pytest.raises(InputError) as info:
        coupled(**{field: value})
    assert info.value.key == field


def test_from_tissue_moduli_hand_values():
    p = mm.from_tissue_moduli(cross_section_area=40.0, second_moments=(200.0, 100.0),
                              length=4.0, E_circ=120.0, G=50.0, name="medial")
    assert p.k_theta == pytest.approx(120.0 * 40.0 / 4.0)  # 1200 N/mm
    assert p.k_r == pytest.approx(50.0 * 40.0 / 4.0)  # 500 N/mm
    assert p.k_z == pytest.approx(500.0)
    assert p.tk_theta == pytest.approx(50.0 * 300.0 / 4.0)  # J = I_r + I_z
    assert p.tk_r == pytest.approx(120.0 * 200.0 / 4.0)
    assert p.tk_z == pytest.approx(120.0 * 100.0 / 4.0)
    assert (p.k_theta_r, p.k_theta_z, p.k_r_z) == (0.0, 0.0, 0.0)
    assert p.name == "medial"
    q = mm.from_tissue_moduli(cross_section_area=40.0, second_moments=(200.0, 100.0), length=4.0,
                              torsion_constant=120.0)
    assert q.tk_theta == pytest.approx(mm.TYPICAL_SHEAR_MODULUS * 30.0)
    assert q.k_theta == pytest.approx(mm.TYPICAL_E_CIRCUMFERENTIAL * 10.0)


@pytest.mark.parametrize("kwargs, key", [
    ({"length": 0.0}, "length"),
    ({"cross_section_area": -1.0}, "cross_section_area"),
    ({"second_moments": (1.0, -2.0)}, "second_moments[1]"),
    ({"G": float("nan")}, "G"),
])
def test_from_tissue_moduli_rejects_bad_inputs(kwargs, key):
    args = dict(cross_section_area=40.0, second_moments=(200.0, 100.0), length=4.0)
    args.update(kwargs)
    with pytest.raises(InputError) as info:
        mm.from_tissue_moduli(**args)
    assert info.value.key == key


def test_wedge_frame_is_right_handed_theta_r_z():
    r = mm.wedge_frame(radial=[1.0, 0.0, 0.2], axial=[0.0, 0.0, 2.0])
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-14)
    assert np.linalg.det(r) == pytest.approx(1.0)
    np.testing.assert_allclose(r[:, 1], [1.0, 0.0, 0.0], atol=1e-14)  # e_r, axial part removed
    np.testing.assert_allclose(r[:, 2], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(r[:, 0], np.cross(r[:, 1], r[:, 2]))
    with pytest.raises(InputError):
        mm.wedge_frame(radial=[0.0, 0.0, 1.0], axial=[0.0, 0.0, 1.0])
