"""The gait reports' comparison with the plates: RMS and R² on one clock, the plates' gaps left
out."""

import numpy as np
import pytest

from kneeexu.experiments.gait_outputs import (_rms_seen, against_plates, contact_events,
                                              measured_only, off_plate_spans)


def test_rms_and_r2_against_the_plates_leave_their_gaps_out():
    t = np.linspace(0.0, 1.0, 101)
    plates = 600.0 * np.sin(np.pi * t)
    ours = plates + 30.0                      # a constant 30 N offset
    plates_gappy = plates.copy()
    plates_gappy[:10] = np.nan                # outside the plates' record
    rms, r2 = against_plates(t, ours, plates_gappy)
    assert rms == pytest.approx(30.0)
    seen = plates[10:]
    assert r2 == pytest.approx(1.0 - 30.0 ** 2 * len(seen) / np.sum((seen - seen.mean()) ** 2))
    assert all(np.isnan(v) for v in against_plates(t[:2], ours[:2], plates[:2]))


def test_contact_events_are_the_threshold_crossings():
    t = np.linspace(0.0, 1.0, 11)
    f = np.array([0, 0, 50, 80, 80, 10, 0, 30, 30, 0, 0], float)
    events = contact_events(t, f)
    assert [k for _, k in events] == ["on", "off", "on", "off"]
    np.testing.assert_allclose([x for x, _ in events], [0.2, 0.5, 0.7, 0.9])


def test_residual_rms_over_seen_markers_only(recwarn):
    # A frame with every marker in a gap and a marker never seen give NaN, quietly.
    r = np.array([[3.0, 4.0, np.nan], [np.nan, np.nan, np.nan]])
    per_frame = _rms_seen(r, axis=1)
    assert per_frame[0] == pytest.approx(np.sqrt(12.5)) and np.isnan(per_frame[1])
    per_marker = _rms_seen(r, axis=0)
    assert per_marker[:2] == pytest.approx([3.0, 4.0]) and np.isnan(per_marker[2])
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def _loaded(t, *spans, level=600.0):
    f = np.zeros_like(t)
    for a, b in spans:
        f[(t >= a) & (t < b)] = level
    return f


def test_a_step_beside_the_plates_is_left_out_and_a_dragging_swing_foot_is_not():
    t = np.round(np.arange(0.0, 2.0, 0.01), 6)
    plates = _loaded(t, (1.0, 1.6))                   # the one step on a plate
    ik = _loaded(t, (0.2, 0.8), (1.02, 1.58), (1.9, 1.93))  # the last: a 30 ms toe scuff
    fd = _loaded(t, (0.15, 0.85), (0.9, 0.97), (1.05, 1.62), (1.88, 1.95))
    spans = off_plate_spans(t, plates, ik, fd)
    # The first step, by the wider of the two contacts; the drag in swing (0.9 s: the IK's foot
    # in the air) and the scuff shorter than MIN_IK_STEP stay, and so does the plate's step.
    assert spans == [pytest.approx((0.15, 0.84))]
    force = np.column_stack([fd, plates, plates])
    kept = measured_only(t, np.column_stack([plates] * 3), spans)
    assert np.isnan(kept[(t >= 0.15) & (t <= 0.84)]).all()
    assert np.isfinite(kept[(t < 0.15) | (t > 0.84)]).all()
    # The score over what the plates measured: the drag (7 samples of 600 N), the late heel
    # strike (5 samples short) and the late toe-off (2 samples over), the scuff (7 samples).
    rms = against_plates(t, force[:, 0], kept[:, 1])[0]
    n = np.count_nonzero(np.isfinite(kept[:, 1]))
    assert rms == pytest.approx(600.0 * np.sqrt((7 + 5 + 2 + 7) / n))
    assert rms < against_plates(t, force[:, 0], plates)[0]
    assert off_plate_spans(t, plates, ik) == [pytest.approx((0.2, 0.79))]  # the IK's alone
