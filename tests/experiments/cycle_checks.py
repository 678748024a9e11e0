"""Checks shared by the full passive flexion cycle tests of both knees."""

import numpy as np
import pytest


def assert_full_cycle(ch: dict, peak_deg: float = 120.0) -> None:
    """The prescribed 0 -> peak -> 0 cycle was run to its end, the tibia followed it, and every
    output channel is finite."""
    flexion = np.degrees(ch["flexion_prescribed"])
    assert flexion.max() == pytest.approx(peak_deg, abs=0.5) and abs(flexion[-1]) < 0.5
    np.testing.assert_allclose(np.degrees(ch["tibia_flexion"]), flexion, atol=1e-3)
    for name, values in ch.items():
        assert np.all(np.isfinite(values)), name
