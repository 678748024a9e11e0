"""Marker-driven IK: the machinery returns the motion that made the markers; bad marker input
is named; gaps are bridged or switched off, never zero-filled."""

from pathlib import Path

import numpy as np
import pytest

from kneeexu import scenario
from kneeexu.body import describe_body
from kneeexu.body.markers import marker_set
from kneeexu.errors import InputError
from kneeexu.experiments import gait_ik, gait_markers
from kneeexu.io.markers import MarkerData

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "gait_ik_hinge.yaml"


def _setup(tmp_path, **experiment):
    sc = scenario.load(SCENARIO, overrides={"experiment": experiment})
    model = describe_body(sc.body)
    locs = marker_set(model)
    filmed = gait_markers.film_normative_walk(model, locs, sc.experiment, tmp_path)
    return sc, model, locs, filmed


def test_ik_of_exact_markers_returns_the_generating_angles(tmp_path):
    # Exact lab, stiff bushings, no floor or gravity: what is left is the method's own error.
    sc, model, locs, filmed = _setup(
        tmp_path, lab={"noise_sd": 0.0, "dropout_rate": 0.0, "rate": 200.0}, lowpass=None,
        walk={"cycles": 0.35}, marker_stiffness=100.0, marker_damping=10.0, floor=False,
        gravity=False)
    cfg = sc.experiment
    data = filmed.recording.data
    pairing = gait_markers.pair_markers(gait_markers.model_markers(locs), data, cfg.marker_map,
                                        file="virtual")
    targets = gait_markers.prepare_targets(data, pairing.columns, cfg)
    res = gait_ik.run(model, pairing, targets, cfg, progress=lambda s: None)
    assert res.completed, res.message
    assert res.start_fit.rms < 0.5
    for name in ("hip_r_flexion", "knee_r", "ankle_r", "hip_l_flexion", "knee_l_flexion",
                 "ankle_l", "shoulder_r_flexion", "lumbar_flexion"):
        truth = np.interp(res.time, filmed.walk.time, filmed.walk.angles.get(
            name, np.zeros_like(filmed.walk.time)))
        err = np.degrees(res.coordinates[name] - truth)
        rms = np.sqrt(np.mean(err ** 2))
        # The bushings lag by what the walk's angular accelerations ask: its legs, under a
        # smooth pelvis with planted feet, turn at up to 2.2e4 deg/s² (knee, after toe-off);
        # Perry's angles with a rolling support, not a walk a body can walk, at 6e3. Measured:
        # RMS ≤ 0.66°, peak ≤ 1.51° after the start's 30 ms transient (ankle, early swing).
        late = res.time - res.time[0] > 0.03
        assert rms < 0.8 and np.abs(err[late]).max() < 2.0, f"{name}: RMS {rms:.2f} deg"
    assert np.nanmax(res.residuals) < 1.5


def _markers(names, n=101, rate=100.0):
    t = np.arange(n) / rate
    pos = np.stack([np.column_stack([t * 1000 + 10 * j, np.full(n, 900.0), np.zeros(n)])
                    for j in range(len(names))], axis=1)
    return MarkerData(t, pos, list(names), rate)


def test_bad_marker_input_names_the_file_and_the_markers(tmp_path):
    sc = scenario.load(SCENARIO)
    model = describe_body(sc.body)
    markers = gait_markers.model_markers(marker_set(model))
    names = [m.name for m in markers]
    mm = sc.experiment.marker_map
    with pytest.raises(InputError) as err:
        gait_markers.pair_markers(markers, _markers(names[:-2]), mm, file="walk.trc")
    assert "walk.trc" in str(err.value) and names[-1] in str(err.value)
    bad = type(mm)(aliases={"RASI": "R.ASIS"})
    with pytest.raises(InputError, match="R.ASIS"):
        gait_markers.pair_markers(markers, _markers(names), bad, file="walk.trc")
    bad = type(mm)(aliases={"NOPE": names[0]})
    with pytest.raises(InputError, match="NOPE"):
        gait_markers.pair_markers(markers, _markers(names), bad, file="walk.trc")
    bad = type(mm)(ignore=("GHOST",))
    with pytest.raises(InputError, match="GHOST"):
        gait_markers.pair_markers(markers, _markers(names), bad, file="walk.trc")
    # A model marker listed as unused need not be in the trial; extra trial markers are listed.
    ok = type(mm)(unused=(names[-1], names[-2]))
    pairing = gait_markers.pair_markers(markers, _markers(names[:-2] + ["EXTRA"]), ok,
                                        file="walk.trc")
    assert pairing.unmatched_trial == ["EXTRA"] and len(pairing.model) == len(names) - 2


def test_empty_or_reversed_time_spans_are_refused():
    sc = scenario.load(SCENARIO, overrides={"experiment": {"start_time": 0.8, "end_time": 0.5}})
    data = _markers(["A"])
    with pytest.raises(InputError, match="start_time"):
        gait_markers.prepare_targets(data, ["A"], sc.experiment)
    sc = scenario.load(SCENARIO, overrides={"experiment": {"end_time": 5.0}})
    with pytest.raises(InputError, match="outside"):
        gait_markers.prepare_targets(data, ["A"], sc.experiment)


def test_gaps_are_bridged_or_switched_off_never_zero_filled():
    sc = scenario.load(SCENARIO, overrides={"experiment": {"lowpass": None}})
    data = _markers(["A", "B"])
    data.positions[20:30, 0] = np.nan    # 0.1 s: bridged
    data.positions[40:70, 1] = np.nan    # 0.3 s: longer than max_gap 0.2 s
    tg = gait_markers.prepare_targets(data, ["A", "B"], sc.experiment)
    np.testing.assert_allclose(tg.positions[20:30, 0, 0], data.time[20:30] * 1000, atol=1e-6)
    assert np.all(np.isnan(tg.positions[40:70, 1]))
    assert [(m, round(a, 2), round(b, 2)) for m, a, b in tg.off] == [("B", 0.4, 0.69)]
