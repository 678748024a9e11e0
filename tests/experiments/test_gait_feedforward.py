"""The feed-forward's pieces: where a foot stands beside the plates it fades out, the patella
turns with the shank, and without plates it is refused before anything runs."""

import numpy as np
import pytest

from kneeexu import scenario
from kneeexu.body import describe_body
from kneeexu.body.knee_part import attach_knee
from kneeexu.body.parts import body_parts
from kneeexu.errors import InputError
from kneeexu.experiments.gait_feedforward import (_fade, _merged, _unrecorded, feedforward,
                                                  owners)
from kneeexu.experiments.scenario_runs import gait_fd as gait_fd_run
from kneeexu.knee import describe_knee
from kneeexu.paths import PROJECT_ROOT
from kneeexu.units import GRAVITY


def test_the_fade_is_zero_inside_a_span_and_linear_over_the_blend():
    t = np.round(np.arange(0.0, 1.0, 0.01), 10)
    w = _fade(t, [(0.4, 0.5)], 0.05)
    assert np.all(w[(t >= 0.4) & (t <= 0.5)] == 0.0)
    assert w[np.searchsorted(t, 0.37)] == pytest.approx(0.6)
    assert w[np.searchsorted(t, 0.52)] == pytest.approx(0.4)
    assert np.all(w[(t <= 0.35) | (t >= 0.55)] == 1.0)
    assert np.all(_fade(t, [], 0.05) == 1.0)


def test_stretches_of_one_stance_closer_than_a_swing_are_one():
    assert _merged([(0.26, 0.56), (0.81, 0.88), (2.34, 2.57)], 0.3) == [(0.26, 0.88),
                                                                         (2.34, 2.57)]
    assert _merged([(0.8, 0.9), (0.0, 0.35)], 0.3) == [(0.0, 0.35), (0.8, 0.9)]


def test_outside_the_plates_record_nothing_is_known():
    t = np.round(np.arange(10) * 0.1, 10)
    v = np.array([np.nan, np.nan, 5.0, 700.0, 700.0, 0.0, 0.0, np.nan, np.nan, np.nan])
    assert _unrecorded(t, v) == [(0.0, 0.1), (0.7, 0.9)]
    assert _unrecorded(t, np.zeros(10)) == []


def test_without_plates_the_feedforward_is_refused_naming_the_key(tmp_path):
    path = PROJECT_ROOT / "scenarios" / "gait_normal.yaml"   # the embedded walk: no plates
    sc = scenario.load(path, overrides={"experiment": {"fd": {"feedforward": {
        "kind": "inverse_dynamics"}}}})
    with pytest.raises(InputError, match="experiment.fd.feedforward.kind"):
        gait_fd_run(sc, path, tmp_path, progress=lambda s: None)
    assert not (tmp_path / "ik").exists()   # refused before the IK ran


def test_without_plates_the_feedforward_itself_refuses_too():
    with pytest.raises(InputError, match="measured plates"):
        feedforward(None, None, [], None, None, None, passive={}, muscle_paths=[],
                    muscle_coordinates=set(), gravity=(0.0, GRAVITY, 0.0))


def test_every_knee_body_has_a_segment_and_the_patella_turns_with_the_shank():
    sc = scenario.load(PROJECT_ROOT / "scenarios" / "gait_ik_two_knees.yaml")
    model = describe_body(sc.body, name=sc.name)
    knee = describe_knee(sc)
    right = attach_knee(body_parts(model), model, knee, "r")
    left = attach_knee(right.body, model, knee, "l")
    owner = owners(model, left.body.parts, [right, left])
    assert owner["patella"] == owner["tibia"] == right.carried_by["tibia"]
    assert owner["patella_l"] == left.carried_by["tibia_l"] != owner["patella"]
    assert owner["femur"] == right.carried_by["femur"]
    assert all(b.name in owner for b in left.body.parts.bodies if not b.fixed)
