"""Scenario files: extends, validation, unit conversion and one clear message per bad input."""

import math
import os
import textwrap

import pytest
import yaml

from kneeexu import scenario
from kneeexu.errors import InputError


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


BASE = """
name: base
ligaments:
  transition_strain: 0.03
  damping_lengthening: 0.5 N*s/mm
  bundles:
    ACL_AM: {stiffness: 6200 N}
    PCL_AL: {stiffness: 12.5 kN, reference_strain: -0.02}
geometry:
  sdf_spacing: 0.5 mm
"""


def test_units_are_converted_and_objects_frozen(tmp_path):
    s = scenario.load(write(tmp_path, "base.yaml", BASE))
    assert s.ligaments.bundles["PCL_AL"].stiffness == pytest.approx(12500.0)
    assert s.ligaments.damping_lengthening == 0.5
    assert s.geometry.sdf_spacing == 0.5
    with pytest.raises(Exception):
        s.name = "x"
    with pytest.raises(TypeError):
        s.ligaments.bundles["new"] = 1


def test_extends_overrides_only_what_changes(tmp_path):
    write(tmp_path, "base.yaml", BASE)
    v = write(tmp_path, "variant.yaml", """
        extends: base.yaml
        name: variant
        ligaments:
          bundles:
            ACL_AM: {stiffness: 5100}
          damping_lengthening: null
    """)
    s = scenario.load(v)
    assert s.name == "variant"
    assert s.ligaments.bundles["ACL_AM"].stiffness == 5100
    assert s.ligaments.bundles["PCL_AL"].stiffness == 12500  # inherited
    assert s.ligaments.damping_lengthening == 0.5  # null -> back to the schema default
    assert s.ligaments.transition_strain == 0.03


def test_extends_chain_of_three_and_cycle(tmp_path):
    write(tmp_path, "a.yaml", BASE)
    write(tmp_path, "b.yaml", "extends: a.yaml\ngeometry: {sdf_spacing: 1 mm}\n")
    c = write(tmp_path, "c.yaml", "extends: b.yaml\nname: c\n")
    s = scenario.load(c)
    assert (s.name, s.geometry.sdf_spacing) == ("c", 1.0)
    write(tmp_path, "x.yaml", "extends: y.yaml\nname: x\n")
    y = write(tmp_path, "y.yaml", "extends: x.yaml\nname: y\n")
    with pytest.raises(InputError, match="cycle"):
        scenario.load(y)


def test_resolved_scenario_round_trips(tmp_path):
    s = scenario.load(write(tmp_path, "base.yaml", BASE))
    out = scenario.write_resolved(s, tmp_path / "run")
    again = scenario.load(out)
    assert again == s
    assert "internal units" in out.read_text().splitlines()[0]


@pytest.mark.parametrize("body, key, fragment", [
    ("name: a\nligaments: {bundles: {ACL: {stifness: 3}}}\n", "ligaments.bundles.ACL.stifness",
     "unknown key (did you mean 'stiffness'?)"),
    ("name: a\ngeometry: {sdf_spacing: fine}\n", "geometry.sdf_spacing", "cannot read quantity"),
    ("name: a\nligaments: {bundles: {ACL: {stiffness: [1, 2]}}}\n", "ligaments.bundles.ACL.stiffness",
     "not a quantity"),
    ("name: a\nligaments: {bundles: {ACL: {stiffness: -5}}}\n", "ligaments.bundles.ACL.stiffness",
     "must be positive"),
    ("name: a\nligaments: {bundles: {ACL: {stiffness: 0 N}}}\n", "ligaments.bundles.ACL.stiffness",
     "must be positive"),
    ("name: a\nligaments: {bundles: {ACL: {stiffness: 6200 N/mm}}}\n",
     "ligaments.bundles.ACL.stiffness", "unit mismatch"),
    ("name: a\ngeometry: {sdf_spacing: 0.5 N}\n", "geometry.sdf_spacing", "unit mismatch"),
    ("name: a\nligaments: {law: blankevort}\n", "ligaments.law",
     "unknown choice (did you mean 'blankevoort1991'?)"),
    ("name: a\ngeometry: {knee: nope}\n", "geometry.knee", "unknown choice"),
    ("name: a\nsolver: {newton: quasi}\n", "solver.newton", "unknown choice"),
    ("description: no name\n", "name", "missing key"),
    ("name: 3\n", "name", "wrong type"),
    ("name: a\nligaments: {bundles: {ACL: {}}}\n", "ligaments.bundles.ACL.stiffness", "missing key"),
    ("name: a\nexperiment: {kind: laxity}\n", "experiment.kind", "unknown experiment kind"),
    ("name: a\nligaments: {bundles: {ACL: {stiffness: 1 parsec}}}\n",
     "ligaments.bundles.ACL.stiffness", "unknown unit symbol"),
])
def test_bad_input_names_file_key_and_expectation(tmp_path, body, key, fragment):
    p = write(tmp_path, "bad.yaml", body)
    with pytest.raises(InputError) as info:
        scenario.load(p)
    msg = str(info.value)
    assert str(p) in msg, msg
    assert f"key '{key}'" in msg, msg
    assert fragment in msg, msg
    assert "expected" in msg, msg


def test_error_in_extended_file_names_the_file_that_set_the_key(tmp_path):
    base = write(tmp_path, "base.yaml", "name: a\nligaments: {bundles: {ACL: {stiffness: -1}}}\n")
    v = write(tmp_path, "v.yaml", "extends: base.yaml\nname: b\n")
    with pytest.raises(InputError) as info:
        scenario.load(v)
    assert str(base) in str(info.value)


def test_missing_files(tmp_path):
    with pytest.raises(InputError, match="scenario file not found"):
        scenario.load(tmp_path / "nope.yaml")
    v = write(tmp_path, "v.yaml", "extends: gone.yaml\nname: b\n")
    with pytest.raises(InputError, match=r"key 'extends'.*not found"):
        scenario.load(v)


def test_invalid_yaml_reports_line(tmp_path):
    p = write(tmp_path, "bad.yaml", "name: a\nligaments: {bundles: [\n")
    with pytest.raises(InputError, match=r"not valid YAML at line \d+"):
        scenario.load(p)


def test_angles_in_degrees(tmp_path):
    p = write(tmp_path, "e.yaml", "name: a\nexperiment: {kind: contact_check, flexion_angles: [0, 90 deg]}\n")
    s = scenario.load(p)
    assert s.experiment.flexion_angles == (0.0, pytest.approx(math.pi / 2))
    plain = scenario.to_plain(s)
    assert plain["experiment"]["kind"] == "contact_check"
    assert yaml.safe_load(yaml.safe_dump(plain)) == plain


def test_contact_law_block_with_exponent_dependent_unit(tmp_path):
    p = write(tmp_path, "c.yaml", """
        name: c
        contacts:
          tf_medial:
            sdf_surface: femur_cartilage
            point_surface: tibia_cartilage_medial
            mode: patch
            law: {name: hertz, stiffness: 327 N/mm^2.07, exponent: 2.07, damping_max: 5 N*s/mm}
    """)
    s = scenario.load(p)
    law = s.contacts["tf_medial"].law
    assert (law.stiffness, law.exponent, law.damping_max) == (327.0, 2.07, 5.0)
    # the same stiffness per metre^n converts by 1000^-n
    p2 = write(tmp_path, "c2.yaml", p.read_text().replace("327 N/mm^2.07", "327 N/m^2.07"))
    assert scenario.load(p2).contacts["tf_medial"].law.stiffness == pytest.approx(327 * 1000 ** -2.07)
    p3 = write(tmp_path, "c3.yaml", p.read_text().replace("327 N/mm^2.07", "327 N/mm^2"))
    with pytest.raises(InputError, match="unit mismatch"):
        scenario.load(p3)
    p4 = write(tmp_path, "c4.yaml", p.read_text().replace("name: hertz", "name: hurtz"))
    with pytest.raises(InputError, match=r"contacts.tf_medial.law.name.*unknown contact law.*hertz"):
        scenario.load(p4)
    p5 = write(tmp_path, "c5.yaml", p.read_text().replace("exponent: 2.07", "exponent: 0.5"))
    with pytest.raises(InputError, match=r"key 'contacts.tf_medial.law.exponent'"):
        scenario.load(p5)


def test_switching_a_law_replaces_the_block_instead_of_merging(tmp_path):
    write(tmp_path, "base.yaml", """
        name: base
        contacts:
          tf:
            sdf_surface: femur_cartilage
            point_surface: tibia_cartilage
            mode: patch
            law: {name: hertz, stiffness: 327, exponent: 2.07, damping_max: 5}
    """)
    v = write(tmp_path, "v.yaml", """
        extends: base.yaml
        contacts:
          tf:
            mode: elastic_foundation
            law: {name: elastic_foundation, youngs_modulus: 5 MPa}
        """)
    law = scenario.load(v).contacts["tf"].law
    assert type(law).__name__ == "ElasticFoundationParams" and law.youngs_modulus == 5.0


def test_a_file_changed_between_loads_is_read_again(tmp_path):
    # Parsed files are kept for the next load: an edit must never be missed, not even one of
    # the same size with the file's clock set back.
    p = write(tmp_path, "base.yaml", BASE)
    assert scenario.load(p).geometry.sdf_spacing == 0.5
    p.write_text(p.read_text().replace("sdf_spacing: 0.5 mm", "sdf_spacing: 0.75 mm"))
    assert scenario.load(p).geometry.sdf_spacing == 0.75
    stat = p.stat()
    p.write_text(p.read_text().replace("0.75 mm", "0.25 mm"))
    os.utime(p, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert scenario.load(p).geometry.sdf_spacing == 0.25
