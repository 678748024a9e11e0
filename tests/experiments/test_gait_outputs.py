"""The gait reports' comparison with the plates: RMS and R² on one clock, the plates' gaps left
out."""

import numpy as np
import pytest

from kneeexu.experiments.gait_outputs import _rms_seen, against_plates, contact_events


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
