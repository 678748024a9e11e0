"""Linear elastic foundation (JAM / Bei & Fregly 2003)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.tissues import elastic_foundation as ef
from kneeexu.tissues.elastic_foundation import ElasticFoundationParams


def test_hand_value():
    p = ElasticFoundationParams(youngs_modulus=5.0, poissons_ratio=0.45, thickness=3.0)
    m = 5.0 * 0.55 / (1.45 * 0.1)  # 18.9655 MPa
    assert ef.foundation_modulus(p) == pytest.approx(m, rel=1e-12)
    assert ef.pressure(0.3, p) == pytest.approx(m * 0.3 / 3.0, rel=1e-12)
    assert ef.force(0.3, 2.0, p) == pytest.approx(2.0 * m * 0.1, rel=1e-12)
    assert ef.pressure_derivative(0.3, p) == pytest.approx(m / 3.0, rel=1e-12)


def test_zero_poisson_ratio_gives_youngs_modulus():
    p = ElasticFoundationParams(youngs_modulus=7.0, poissons_ratio=0.0, thickness=2.0)
    assert ef.pressure(0.5, p) == pytest.approx(7.0 * 0.25)


@pytest.mark.parametrize("nu", [0.5, 0.6, -0.1])
def test_poisson_ratio_outside_0_to_half_rejected(nu):
    with pytest.raises(InputError, match="poissons_ratio") as info:
        ElasticFoundationParams(poissons_ratio=nu)
    assert info.value.key == "poissons_ratio"
    if nu == 0.5:
        assert "incompressible" in str(info.value)


def test_linear_in_overlap_and_inverse_in_thickness():
    p = ef.CARTILAGE
    d = np.array([0.05, 0.1, 0.2, 0.4])
    np.testing.assert_allclose(ef.pressure(2 * d, p), 2 * ef.pressure(d, p), rtol=1e-14)
    np.testing.assert_allclose(ef.pressure(d, p, thickness=6.0), 0.5 * ef.pressure(d, p),
                               rtol=1e-14)
    h = 1e-3
    fd = (ef.pressure(0.2 + h, p) - ef.pressure(0.2 - h, p)) / (2 * h)
    assert ef.pressure_derivative(0.2, p) == pytest.approx(fd, rel=1e-10)


def test_no_pressure_without_overlap():
    d = np.array([-1.0, -1e-9, 0.0])
    np.testing.assert_array_equal(ef.pressure(d, ef.CARTILAGE), 0.0)
    np.testing.assert_array_equal(ef.pressure_derivative(d, ef.CARTILAGE), 0.0)


def test_per_element_thickness_and_areas():
    d = np.array([0.1, 0.2, -0.1])
    h = np.array([1.0, 2.0, 3.0])
    area = np.array([0.5, 1.0, 2.0])
    m = ef.foundation_modulus(ef.CARTILAGE)
    np.testing.assert_allclose(ef.force(d, area, ef.CARTILAGE, thickness=h),
                               [m * 0.1 * 0.5, m * 0.1 * 1.0, 0.0], rtol=1e-14)
    with pytest.raises(InputError, match="thickness"):
        ef.pressure(d, ef.CARTILAGE, thickness=np.array([1.0, 0.0, 2.0]))


def test_lumped_layers_add_thickness_and_average_material():
    a = ElasticFoundationParams(youngs_modulus=5.0, poissons_ratio=0.45, thickness=2.0)
    b = ElasticFoundationParams(youngs_modulus=1.0, poissons_ratio=0.35, thickness=3.0)
    c = ef.lumped(a, b)
    assert (c.youngs_modulus, c.poissons_ratio, c.thickness) == pytest.approx((3.0, 0.4, 5.0))


@pytest.mark.shared_data
def test_defaults_are_the_jam_models_values(jam_knee):
    """The default cartilage and meniscus layers equal those of the JAM knee in the shared data."""
    root = ET.parse(jam_knee / "smith2019.osim").getroot()
    meshes = {m.get("name"): m for m in root.iter("Smith2018ContactMesh")}
    for name, ours in [("femur_cartilage", ef.CARTILAGE), ("tibia_cartilage", ef.CARTILAGE),
                       ("patella_cartilage", ef.CARTILAGE), ("meniscus_med_sup", ef.MENISCUS)]:
        mesh = meshes[name]
        assert float(mesh.findtext("elastic_modulus")) * 1e-6 == pytest.approx(ours.youngs_modulus)
        assert float(mesh.findtext("poissons_ratio")) == pytest.approx(ours.poissons_ratio)
        assert float(mesh.findtext("thickness")) * 1e3 == pytest.approx(ours.thickness)
