"""Field metadata of every tissue parameter class, and the checks that read it."""

from __future__ import annotations

import dataclasses

import pytest

from kneeexu.errors import InputError
from kneeexu.tissues.blankevoort1991 import Blankevoort1991Params
from kneeexu.tissues.elastic_foundation import ElasticFoundationParams
from kneeexu.tissues.hertz_contact import CARTILAGE, HertzParams
from kneeexu.tissues.meniscus_matrix import MeniscusMatrixParams
from kneeexu.tissues.param_checks import field_unit
from kneeexu.units import parse_unit

EXAMPLES = [
    Blankevoort1991Params(stiffness=2000.0),
    HertzParams(stiffness=19.0, exponent=3.37, damping_max=0.1),
    ElasticFoundationParams(),
    MeniscusMatrixParams(k_theta=1.0, k_r=1.0, k_z=1.0, tk_theta=1.0, tk_r=1.0, tk_z=1.0),
]

DIMENSIONS = {  # (length, mass, time) of each internal unit
    "N": (1, 1, -2), "1": (0, 0, 0), "N*s/mm": (0, 1, -1), "mm": (1, 0, 0), "MPa": (-1, 1, -2),
    "N/mm": (0, 1, -2), "N*mm/rad": (2, 1, -2), "s": (0, 0, 1), "N/mm^3.37": (-2.37, 1, -2),
}


@pytest.mark.parametrize("params", EXAMPLES, ids=lambda p: type(p).__name__)
def test_every_numeric_field_declares_an_internal_unit(params):
    for f in dataclasses.fields(params):
        if f.name == "name":
            continue
        unit_text = field_unit(params, f.name)
        unit = parse_unit(unit_text)
        assert unit.factor == pytest.approx(1.0), f"{f.name}: {unit_text} is not internal"
        assert unit.dim == pytest.approx(DIMENSIONS[unit_text]), f.name
        assert frozenset(f.metadata) <= {"unit", "positive", "nonnegative", "range",
                                         "range_open_hi", "why"}


@pytest.mark.parametrize("params", EXAMPLES, ids=lambda p: type(p).__name__)
def test_parameter_sets_are_frozen(params):
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(params, dataclasses.fields(params)[0].name, 1.0)


def test_unit_template_filled_from_given_values():
    assert field_unit(HertzParams, "stiffness", {"exponent": 2.07}) == "N/mm^2.07"
    assert field_unit(CARTILAGE, "stiffness") == "N/mm^2.07"


@pytest.mark.parametrize("value", [True, "10", float("inf"), None])
def test_non_numbers_rejected(value):
    with pytest.raises(InputError, match="finite number") as info:
        Blankevoort1991Params(stiffness=value)
    assert info.value.key == "stiffness"
