import dataclasses

import numpy as np
import pytest

from kneeexu.body import deleva1996
from kneeexu.body.anthropometric import (describe_anthropometric, mass_report, subtalar_axis,
                                         talocrural_axis)
from kneeexu.errors import InputError
from kneeexu.scenario.body_schema import Body, Knees


@pytest.fixture(scope="module")
def source_subject():
    return describe_anthropometric(Body())   # the source's subject: female, 159.5 cm, 59 kg


def _density_bodies(model):
    return {n: s for n, s in model.segments.items() if not n.startswith(("talus", "skin"))}


@pytest.mark.parametrize("sex", ["female", "male"])
def test_de_leva_masses_are_the_whole_body(sex):
    assert sum(r.mass * (2 if n in deleva1996.PAIRED else 1)
               for n, r in deleva1996.table(sex).items()) == pytest.approx(1.0, abs=2e-4)


def test_ellipsoid_segments_share_one_density_and_sum_to_body_mass(source_subject):
    segs = _density_bodies(source_subject)
    assert sum(s.mass for s in segs.values()) == pytest.approx(0.059, rel=1e-12)
    rho = [s.mass / s.ellipsoid.volume for s in segs.values()]
    assert np.ptp(rho) / np.mean(rho) < 1e-12
    # A plausible tissue density (the source's rule gives a mean, not a measured one).
    assert 900 < rho[0] * 1e12 < 1200


def test_regression_rule_keeps_the_regression_masses():
    model = describe_anthropometric(Body(density_rule="regression"))
    for row in mass_report(model):
        assert row["model_kg"] == pytest.approx(row["regression_kg"], rel=1e-9)
    # de Leva's female fractions add up to 99.99 %.
    assert sum(s.mass for s in _density_bodies(model).values()) == pytest.approx(0.059, rel=2e-4)


def test_inertia_is_the_ellipsoids(source_subject):
    for seg in _density_bodies(source_subject).values():
        np.testing.assert_allclose(seg.inertia, seg.ellipsoid.inertia(seg.mass))


def test_whole_body_centre_of_mass_height_is_a_humans(source_subject):
    # Standing CoM at about 55 % of stature (Winter 2009, ch. 4; females 0.54-0.56).
    com = source_subject.centre_of_mass()
    assert 0.53 < com[1] / 1595.0 < 0.57
    assert abs(com[2]) < 1e-9 and abs(com[0]) < 20.0


def test_limbs_are_mirror_images(source_subject):
    segs = source_subject.segments
    for name in segs:
        if name.endswith("_r"):
            r, left = segs[name], segs[name[:-2] + "_l"]
            assert left.mass == pytest.approx(r.mass)
            np.testing.assert_allclose(np.multiply(left.origin, (1, 1, -1)), r.origin, atol=1e-9)


def test_segment_lengths_follow_stature(source_subject):
    lm = {k: np.array(v) for k, v in source_subject.landmarks.items()}
    scale = 1595.0 / 1735.0
    assert np.linalg.norm(lm["HJC_r"] - lm["KJC_r"]) == pytest.approx(368.5 * scale)
    assert np.linalg.norm(lm["KJC_r"] - lm["AJC_r"]) == pytest.approx(432.3 * scale)
    assert np.linalg.norm(lm["HEEL_r"] - lm["TTIP_r"]) == pytest.approx(228.3 * scale)
    assert lm["VERT"][1] == pytest.approx(1595.0)


def test_foot_parts_are_the_foot(source_subject):
    segs = source_subject.segments
    foot = deleva1996.table("female")["foot"].mass * 0.059
    reg = [segs[n].regression for n in ("rear_foot_r", "toes_r")]
    assert reg[0].mass + reg[1].mass == pytest.approx(foot)
    # The toes ahead of the metatarsophalangeal joint, the rear foot behind it.
    mtp = np.array(source_subject.landmarks["MTP_r"])
    assert segs["toes_r"].origin[0] + segs["toes_r"].com[0] > mtp[0]
    assert segs["rear_foot_r"].origin[0] + segs["rear_foot_r"].com[0] < mtp[0]


def test_inman_axes():
    for side in "rl":
        t, s = np.array(talocrural_axis(side)), np.array(subtalar_axis(side))
        assert np.linalg.norm(t) == pytest.approx(1.0) and np.linalg.norm(s) == pytest.approx(1.0)
        assert np.degrees(np.arcsin(-t[1])) == pytest.approx(8.0)
        assert np.degrees(np.arcsin(s[1])) == pytest.approx(42.0)
        assert np.degrees(np.arctan2(abs(s[2]), s[0])) == pytest.approx(23.0)
        lateral = 1 if side == "r" else -1
        assert t[2] * lateral > 0 and s[2] * lateral < 0   # talocrural lateral, subtalar medial


def test_joints_form_a_tree_over_every_segment(source_subject):
    children = [j.child for j in source_subject.joints] + [b.child for b in source_subject.bushings]
    assert sorted(children + ["pelvis"]) == sorted(source_subject.segments)
    seen = {"pelvis"}
    for j in source_subject.joints:
        assert j.parent in seen, f"{j.name}: parent before child"
        seen.add(j.child)


def test_knee_switches():
    model = describe_anthropometric(Body(knees=Knees(right="anatomical", left="hinge")))
    joints = {j.name: j for j in model.joints}
    assert joints["knee_r"].kind == "knee" and not joints["knee_r"].actuated
    assert joints["knee_l"].kind == "revolute"
    assert "thigh_r/knee" in model.sites and "shank_r/knee" in model.sites
    kjc = np.add(model.segments["thigh_r"].origin, model.sites["thigh_r/knee"].point)
    np.testing.assert_allclose(kjc, model.segments["shank_r"].origin)


def test_source_joint_springs_in_internal_units(source_subject):
    hip = next(j for j in source_subject.joints if j.name == "hip_r")
    assert hip.stiffness == pytest.approx(100.0 * 180 / np.pi)   # 100 N·mm/deg
    assert hip.damping == pytest.approx(20.0 * 180 / np.pi)


def test_bad_input_is_named():
    with pytest.raises(InputError, match="scapula"):
        describe_anthropometric(dataclasses.replace(Body(), proportions=dataclasses.replace(
            Body().proportions, scapula=(0.01, 0.02))))


def test_command_prints_the_mass_table(tmp_path, capsys):
    from kneeexu.body.__main__ import main

    p = tmp_path / "b.yaml"
    p.write_text("name: b\nbody: {height: 1.803 m, mass: 72.6 kg, sex: male}\n")
    assert main([str(p)]) == 0
    out = capsys.readouterr().out
    assert "thigh_r" in out and "male, 1803.0 mm, 72.60 kg" in out
