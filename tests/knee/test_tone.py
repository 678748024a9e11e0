"""Muscle tone on the Lenhart knee (kneeexu.knee.tone): which muscles, where their lines run,
how hard they pull, and the builder's forces along them."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from kneeexu import effects, scenario
from kneeexu.errors import InputError
from kneeexu.io.dynamic_mri import tibia_r_in_tibia
from kneeexu.knee import describe_knee
from kneeexu.knee.bundles import read_smith2019
from kneeexu.knee.geometry import default_knee, lenhart2015
from kneeexu.knee.mirror import mirror_knee
from kneeexu.knee.muscle_paths import knee_crossing_muscles, pose_in_femur
from kneeexu.knee.tone import tone_lines
from kneeexu.paths import PROJECT_ROOT

LENHART = PROJECT_ROOT / "scenarios" / "knee_passive_flexion_lenhart.yaml"
ALL13 = ("recfem_r", "vasmed_r", "vaslat_r", "vasint_r", "bflh_r", "bfsh_r", "semimem_r",
         "semiten_r", "grac_r", "sart_r", "tfl_r", "gaslat_r", "gasmed_r")
LENHART_GEOMETRY = SimpleNamespace(source="lenhart2015")


@pytest.fixture(scope="module")
def smith(jam_knee):
    return read_smith2019(jam_knee)


def _scenario(muscles, hip="0 deg", ankle="0 deg", path=LENHART, law="constant"):
    return scenario.load(path, overrides={"knee": {"muscle_tone": {
        "muscles": muscles, "hip_flexion": hip, "ankle_flexion": ankle, "law": law}}})


def _lines(smith, muscles, **kw):
    lines, notes = tone_lines(_scenario(muscles, **kw), LENHART_GEOMETRY, smith)
    return {t.name: t for t in lines}, notes


def _tibial_mt_length(line, smith, values):
    """The muscle–tendon length [mm] of a tibial ``line`` at the reading pose."""
    r, t = pose_in_femur(smith, "tibia_proximal_r", values)
    return line.path_rest + np.linalg.norm(np.subtract(line.origin, r @ line.point + t))


def test_smith2019_has_thirteen_knee_crossing_muscles(smith):
    assert sorted(knee_crossing_muscles(smith)) == sorted(ALL13)


def test_each_muscle_pulls_its_share_of_its_maximum_force_on_the_right_body(smith):
    by, notes = _lines(smith, {m: 0.02 for m in ALL13})
    assert len(notes) == 13
    for name in ALL13:
        fmax = smith.muscle(name).max_isometric_force
        assert by[name].force == pytest.approx(0.02 * fmax, rel=1e-12)
        assert by[name].body == ("patella" if name in effects.LENHART_QUADRICEPS.values()
                                 else "tibia")
    assert by["semimem_r"].force == pytest.approx(0.02 * 1163, abs=0.1)  # smith2019's Fmax


def test_a_vastus_tone_line_is_its_quadriceps_line(smith, jam_knee):
    """Both read the same path points (the quadriceps lines at the joints' defaults)."""
    sc = _scenario({"vasmed_r": 0.02, "vaslat_r": 0.02, "vasint_r": 0.02}, hip="20 deg")
    knee = describe_knee(sc, lenhart2015(data_dir=jam_knee))
    quads = {q.name: q for q in knee.quadriceps}
    for tone_name, quad_name in (("vasmed_r", "vastus_medialis"),
                                 ("vaslat_r", "vastus_lateralis"),
                                 ("vasint_r", "vastus_intermedius")):
        t = next(x for x in knee.tone if x.name == tone_name)
        np.testing.assert_allclose(t.point, quads[quad_name].point, atol=1e-9)
        np.testing.assert_allclose(t.origin, quads[quad_name].origin, atol=1e-9)


def test_a_hamstring_inserts_at_its_path_point_on_tibia_r(smith, jam_knee):
    by, _ = _lines(smith, {"bflh_r": 0.02})
    rot, trans = tibia_r_in_tibia(jam_knee / "lenhart2015.osim")
    point = next(p for p in smith.muscle("bflh_r").path.points if p.body == "tibia_r")
    np.testing.assert_allclose(by["bflh_r"].point, rot @ point.location + trans, atol=1e-9)


def test_the_hip_turns_the_pelvic_origins_about_the_hip_centre(smith):
    at0, _ = _lines(smith, {"semimem_r": 0.02, "bfsh_r": 0.02})
    at20, _ = _lines(smith, {"semimem_r": 0.02, "bfsh_r": 0.02}, hip="20 deg")
    _, hip = pose_in_femur(smith, "femur_r")
    r0, _ = pose_in_femur(smith, "pelvis")
    r20, _ = pose_in_femur(smith, "pelvis", {"hip_flex_r": np.radians(20.0)})
    turn = r20 @ r0.T  # the pelvis turned in the femur's frame
    assert np.degrees(np.arccos((np.trace(turn) - 1.0) / 2.0)) == pytest.approx(20.0, abs=1e-9)
    a, b = np.asarray(at0["semimem_r"].origin), np.asarray(at20["semimem_r"].origin)
    np.testing.assert_allclose(b - hip, turn @ (a - hip), atol=1e-9)  # about the hip centre
    # The short head starts on the femur: the hip does not move it.
    np.testing.assert_allclose(at0["bfsh_r"].origin, at20["bfsh_r"].origin, atol=1e-12)


def test_the_ankle_moves_the_gastrocnemius_insertion_about_the_ankle(smith):
    at0, _ = _lines(smith, {"gasmed_r": 0.02})
    at20, _ = _lines(smith, {"gasmed_r": 0.02}, ankle="-20 deg")
    moved = np.linalg.norm(np.subtract(at0["gasmed_r"].point, at20["gasmed_r"].point))
    assert 5.0 < moved < 50.0  # the heel, some 50 mm behind the ankle, turned 20°
    np.testing.assert_allclose(at0["gasmed_r"].origin, at20["gasmed_r"].origin, atol=1e-12)


def test_a_hill_muscle_pulls_at_its_whole_paths_length(smith):
    """The line plus the rest of the path is the muscle's polyline through all its points;
    a hamstring stretched by the hip and the straight knee adds passive force to its 2 %."""
    muscles = {"semiten_r": 0.02, "vaslat_r": 0.02}
    by, _ = _lines(smith, muscles, hip="20 deg", law="hill_rigid_tendon")
    values = {"hip_flex_r": np.radians(20.0), "ankle_flex_r": 0.0}
    for name, line in by.items():
        m = smith.muscle(name)
        pts = [pose_in_femur(smith, p.body, values)[0] @ p.location
               + pose_in_femur(smith, p.body, values)[1] for p in m.path.points]
        total = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
        assert line.force == pytest.approx(line.muscle.force(total), rel=1e-12)
        assert line.muscle.activation == 0.02
        assert line.muscle.max_force == m.max_isometric_force
    l_norm = by["semiten_r"].muscle.fiber(_tibial_mt_length(by["semiten_r"], smith, values))[0]
    assert l_norm > 1.0 and by["semiten_r"].force > 0.02 * 302.0  # stretched: passive force


def test_a_share_of_zero_takes_the_muscle_out(smith):
    by, notes = _lines(smith, {"semimem_r": 0.0, "bflh_r": 0.02})
    assert set(by) == {"bflh_r"} and len(notes) == 1


@pytest.mark.parametrize("muscles, match", [
    ({"soleus_r": 0.02}, r"knee-crossing muscle 'soleus_r'"),
    ({"semimem_r": 1.5}, r"share of its maximum force"),
])
def test_bad_tone_entries_are_refused_by_name(smith, muscles, match):
    with pytest.raises(InputError, match=match) as err:
        _lines(smith, muscles)
    assert "knee.muscle_tone.muscles" in str(err.value)


def test_the_default_knee_has_no_muscle_paths_for_tone():
    sc = _scenario({"semimem_r": 0.02},
                   path=PROJECT_ROOT / "scenarios" / "knee_passive_flexion.yaml")
    with pytest.raises(InputError, match=r"knee\.muscle_tone\.muscles"):
        describe_knee(sc, default_knee())


def test_the_quadriceps_tone_effect_scales_both_ways_of_giving_it(smith):
    sc = _scenario({"vaslat_r": 0.02, "semimem_r": 0.02})
    ov = effects.get("quadriceps_tone").overrides(sc, {"scale": 2.0})
    scaled = scenario.load(LENHART, overrides=effects._merge(
        {"knee": {"muscle_tone": {"muscles": {"vaslat_r": 0.02, "semimem_r": 0.02}}}}, ov))
    assert scaled.knee.quadriceps.force_per_line == pytest.approx(15.0)
    assert dict(scaled.knee.muscle_tone.muscles) == pytest.approx(
        {"vaslat_r": 0.04, "semimem_r": 0.02})


def test_the_flexor_tone_effect_scales_every_muscle_but_the_quadriceps():
    sc = _scenario({"vaslat_r": 0.02, "semimem_r": 0.02, "gasmed_r": 0.01})
    ov = effects.get("flexor_tone").overrides(sc, {"scale": 3.0})
    assert ov == {"knee": {"muscle_tone": {"muscles": {"semimem_r": pytest.approx(0.06),
                                                       "gasmed_r": pytest.approx(0.03)}}}}
    scaled = scenario.load(LENHART, overrides=effects._merge(
        {"knee": {"muscle_tone": {"muscles": {"vaslat_r": 0.02, "semimem_r": 0.02,
                                              "gasmed_r": 0.01}}}}, ov))
    assert dict(scaled.knee.muscle_tone.muscles) == pytest.approx(
        {"vaslat_r": 0.02, "semimem_r": 0.06, "gasmed_r": 0.03})
    assert effects.get("flexor_tone").overrides(scenario.load(LENHART), {"scale": 3.0}) == {}


@pytest.mark.parametrize("name", ["quadriceps_tone", "flexor_tone"])
def test_the_tone_effects_are_neutral_on_the_toned_mri_scenario(name):
    path = PROJECT_ROOT / "scenarios" / "dynamic_mri_loop.yaml"
    base = scenario.load(path)
    assert base.knee.muscle_tone.muscles  # the scenario has the tone these effects scale
    ov = effects.get(name).overrides(base)
    assert scenario.to_plain(scenario.load(path, overrides=ov)) == scenario.to_plain(base)


def test_the_builder_pulls_along_each_line_and_the_mirror_reflects_it(smith, jam_knee):
    from kneeexu.experiments.knee_system import build_knee_system
    from kneeexu.mbs.follower import update_follower_forces

    sc = _scenario({"semimem_r": 0.02, "gaslat_r": 0.02}, law="hill_rigid_tendon")
    knee = describe_knee(sc, lenhart2015(data_dir=jam_knee))
    system = build_knee_system(knee, gravity=False)
    tone = {f.name: f for f in system.quadriceps if f.name.startswith("tone:")}
    assert set(tone) == {"tone:semimem_r", "tone:gaslat_r"}
    update_follower_forces(system.mbs, system.quadriceps, 0.5)
    tibia = knee.parts.body("tibia")
    for line in knee.tone:
        vector = np.asarray(system.mbs.GetLoadParameter(tone[f"tone:{line.name}"].load,
                                                        "loadVector"))
        start = np.asarray(tibia.position) + np.asarray(tibia.rotation) @ line.point
        direction = np.subtract(line.origin, start)
        span = np.linalg.norm(direction)
        force = line.muscle.force(line.path_rest + span)  # at the line's current length
        assert force == pytest.approx(line.force, rel=1e-9)  # the build pose: the reading pose
        np.testing.assert_allclose(vector, 0.5 * force * direction / span, rtol=1e-9,
                                   atol=1e-12)
    assert {"tone:semimem_r", "tone:gaslat_r"} <= set(system.handles.of_kind("load"))
    left = mirror_knee(dataclasses.replace(knee), "_l")
    s = np.diag([1.0, 1.0, -1.0])
    for t, m in zip(knee.tone, left.tone, strict=True):
        assert (m.name, m.body, m.force, m.muscle, m.path_rest) == (
            t.name, "tibia_l", t.force, t.muscle, t.path_rest)
        np.testing.assert_allclose(m.origin, s @ np.asarray(t.origin), atol=1e-12)
