"""What the plates weigh the subject at: the mean vertical force over whole strides, steps beside
the plates left out; on hand-made plates and on OpenSim's subject01, whose mass is known."""

import numpy as np
import pytest

from kneeexu.experiments.plate_weight import plate_weight, stride_time
from kneeexu.io.grf import foot_loads

T = np.round(np.arange(0.0, 3.0, 0.002), 6)
W = 700.0  # N


def _steps(starts, length=0.6, level=W / 1.2):
    f = np.zeros_like(T)
    for a in starts:
        f[(T >= a) & (T < a + length)] = level
    return f


def test_whole_strides_average_to_the_weight_and_a_step_beside_the_plates_is_skipped():
    # A 1.0 s stride, each stance 0.6 s: the two feet carry 1.2 stances' worth per stride.
    plates = {"r": _steps([0.0, 1.0, 2.0]), "l": _steps([0.5, 1.5, 2.5])}
    assert stride_time(T, plates) == pytest.approx(1.0)
    w = plate_weight(T, plates, {})
    assert w.weight == pytest.approx(W, rel=1e-3)
    assert w.stride == pytest.approx(1.0)
    # The left's first step lands beside the plates: they read zero there.
    plates["l"] = _steps([1.5, 2.5])
    assert plate_weight(T, plates, {}).low < 0.8 * W          # counted, it lightens her
    w = plate_weight(T, plates, {"l": [(0.5, 1.1)]})
    assert w.weight == pytest.approx(W, rel=1e-3)
    assert w.windows[0] > 1.1 - 1e-9                           # every window after that step
    assert plate_weight(T, plates, {"l": [(0.5, 1.1)], "r": [(1.9, 2.6)]}) is None
    assert "+0.0 %" in w.line(W / 9810.0)


def test_subject01s_plates_weigh_him_at_his_recorded_mass(shared_data):
    d = shared_data / "opensim_subject01"
    loads = foot_loads(d / "subject01_walk1_grf.mot", d / "subject01_walk1_grf.xml")
    w = plate_weight(loads.time, {s: f[:, 1] for s, f in loads.force.items()}, {})
    # 72.6 kg in OpenSim's own scale setup (subject01_Setup_Scale.xml).
    assert w.weight / 9.81 == pytest.approx(72.6, rel=0.01)
    assert w.stride == pytest.approx(1.235, abs=0.01)
