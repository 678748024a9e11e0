"""Units: internal mm, t, s, N; conversions only at the boundary."""

import math

import numpy as np
import pytest

from kneeexu import units
from kneeexu.errors import InputError


@pytest.mark.parametrize("text, factor", [
    ("m", 1000.0), ("mm", 1.0), ("kg", 1e-3), ("N", 1.0), ("N/mm", 1.0), ("N/m", 1e-3),
    ("MPa", 1.0), ("Pa", 1e-6), ("kg/m^3", 1e-12), ("kg*m^2", 1e3), ("N*s/mm", 1.0),
    ("deg", math.pi / 180), ("N·mm/deg", 180 / math.pi), ("lbf", 4.4482216152605), ("N*m", 1e3),
    ("m/s^2", 1e3), ("J", 1e3),
])
def test_factors_to_internal(text, factor):
    assert units.parse_unit(text).factor == pytest.approx(factor, rel=1e-12)


def test_newton_is_tonne_mm_per_s2():
    assert units.parse_unit("t*mm/s^2").same_dimension(units.parse_unit("N"))
    assert units.parse_unit("t*mm/s^2").factor == 1.0
    assert units.parse_unit("kg*m/s^2").factor == pytest.approx(1.0)


def test_round_trips():
    x = np.array([0.1, -2.5, 3.0])
    for u in ("m", "in", "kg/m^3", "N*mm/deg", "kg*m^2", "lbf"):
        assert np.allclose(units.from_internal(units.to_internal(x, u), u), x, rtol=1e-14)
    assert units.convert(1.0, "m", "mm") == 1000.0
    assert units.convert(2.0, "lbf", "N") == pytest.approx(8.896443230521)
    with pytest.raises(InputError, match="different dimensions"):
        units.convert(1.0, "m", "N")


def test_constants():
    assert units.GRAVITY == -9810.0
    assert units.DENSITY_BONE == pytest.approx(units.to_internal(1.08e-6, "kg/mm^3"))
    assert units.DENSITY_MENISCUS == pytest.approx(units.to_internal(1100, "kg/m^3"))
    # a 1 dm^3 block of bone-like material weighs 1.08 kg
    assert units.from_internal(units.DENSITY_BONE * 1e6, "kg") == pytest.approx(1.08)


def test_fractional_powers_for_hertz_stiffness():
    u = units.parse_unit("N/mm^2.07")
    assert u.factor == 1.0 and u.dim == pytest.approx((-1.07, 1.0, -2.0))
    assert units.parse_unit("N/m^2.07").factor == pytest.approx(1000.0 ** -2.07)


@pytest.mark.parametrize("bad", ["", "N/(mm)", "furlong", "N//mm"])
def test_bad_units(bad):
    with pytest.raises(InputError):
        units.parse_unit(bad)


def test_quantity():
    assert units.parse_quantity(3, "mm") == 3.0
    assert units.parse_quantity("2 m", "mm") == 2000.0
    assert units.parse_quantity("1.5e-3 m", "mm") == pytest.approx(1.5)
    assert units.parse_quantity("7", "N") == 7.0
    with pytest.raises(InputError, match="unit mismatch"):
        units.parse_quantity("2 s", "mm", file="f.yaml", key="a.b")
    with pytest.raises(InputError, match="boolean"):
        units.parse_quantity(True, "mm")
