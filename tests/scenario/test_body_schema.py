import math

import pytest

from kneeexu import scenario
from kneeexu.errors import InputError


def _write(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text("name: body_test\n" + text)
    return p


def test_body_section_converts_units(tmp_path):
    s = scenario.load(_write(tmp_path, """body:
  height: 159.5 cm
  mass: 59 kg
  joints: {stiffness: "100 N*mm/deg", damping: "20 N*mm*s/deg"}
  knees: {left: anatomical}
"""))
    assert s.body.height == pytest.approx(1595.0)
    assert s.body.mass == pytest.approx(0.059)
    assert s.body.joints.stiffness == pytest.approx(100 * 180 / math.pi)
    assert s.body.knees.left == "anatomical" and s.body.knees.right == "anatomical"


@pytest.mark.parametrize("text, key", [
    ("body: {toe: {position: 0.95}}", "body.toe.position"),
    ("body: {mass: 59 mm}", "body.mass"),
    ("body: {knees: {right: ball}}", "body.knees.right"),
    ("body: {hieght: 1600}", "hieght"),
])
def test_bad_body_input_names_the_key(tmp_path, text, key):
    p = _write(tmp_path, text + "\n")
    with pytest.raises(InputError) as err:
        scenario.load(p)
    assert key in str(err.value) and str(p) in str(err.value)
