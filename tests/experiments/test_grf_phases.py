"""Ground reaction force per stance phase, toe-off apart, against hand-made plates."""

import numpy as np
import pytest

from kneeexu.experiments import grf_phases as gp

T = np.round(np.arange(0.0, 2.0, 0.001), 6)
W = 600.0  # body weight [N]


def _foot(*spans, level=W):
    f = np.zeros((len(T), 3))
    for a, b in spans:
        f[(T >= a) & (T < b), 1] = level
    return f


def _plates():
    # Right stance 0.2-0.8 s; the left foot leaves at 0.3 s and lands at 0.7 s.
    return {"r": _foot((0.2, 0.8)), "l": _foot((0.0, 0.3), (0.7, 1.3))}


def test_phases_come_from_the_other_foots_plates_and_toe_off_is_timed():
    plates = _plates()
    ours = {k: v.copy() for k, v in plates.items()}
    ours["r"][(T >= 0.8) & (T < 0.82), 1] = W          # leaves the floor 20 ms late
    pre = (T >= 0.7) & (T < 0.8)
    ours["r"][pre, 1] += 0.1 * W                        # 0.1 BW too much in pre-swing only
    ours["r"][pre, 0] -= 0.05 * W                       # and 0.05 BW less forward
    (right,) = [s for s in gp.stances(T, ours, plates) if s.foot == "r"]
    assert right.source == "the other foot's plates"
    assert (right.on, right.off) == pytest.approx((0.2, 0.8))
    assert right.bounds == pytest.approx((0.3, 0.5, 0.7, 0.8))
    assert right.predicted_off == pytest.approx(0.82)
    found = gp.stances(T, ours, plates)
    rows = {(r["phase"], r["component"]): r for r in gp.phase_scores(found, T, ours, plates, W)
            if r["foot"] == "r"}
    assert rows[("pre-swing", "vertical")]["rms"] == pytest.approx(0.1)
    assert rows[("pre-swing", "vertical")]["bias"] == pytest.approx(0.1)
    assert rows[("pre-swing", "anterior")]["rms"] == pytest.approx(0.05)
    assert rows[("pre-swing", "anterior")]["bias"] == pytest.approx(-0.05)
    assert rows[("pre-swing", "vertical")]["samples"] == 100
    for phase in ("loading response", "mid stance", "terminal stance"):
        assert rows[(phase, "vertical")]["rms"] == 0.0
    lines = gp.toe_off_lines(found)
    assert any("foot r toe-off" in x and "+20 ms" in x for x in lines)


def test_without_the_other_foot_on_a_plate_perrys_timing_cuts_the_stance():
    plates = _plates()
    plates["l"][:] = 0.0  # the left foot stepped beside the plates
    (right,) = gp.stances(T, plates, plates)
    assert right.source == "Perry's timing"
    assert right.bounds == pytest.approx((0.3, 0.5, 0.7, 0.8))  # 10/30/50 of a 60 % stance
    rows = gp.phase_scores(gp.stances(T, plates, plates), T, plates, plates, W)
    assert {r["phase"] for r in rows} == set(gp.PHASES)
    assert all(r["rms"] == 0.0 for r in rows)


def test_a_stance_cut_by_the_record_is_not_scored_and_a_foot_that_never_lifts_is_said():
    plates = {"r": _foot((1.9, 2.1))}            # toe-off after the record ends
    assert gp.stances(T, plates, plates) == []
    plates = {"r": _foot((0.5, 0.501))}          # one sample above 20 N: noise, no stance
    assert gp.stances(T, plates, plates) == []
    plates = {"r": _foot((0.2, 0.8))}
    ours = {"r": _foot((0.1, 2.1))}
    assert gp.toe_off_lines(gp.stances(T, ours, plates)) == [
        "- foot r toe-off: plates 0.800 s, the predicted foot never leaves the floor"]


def test_the_table_and_summary_name_each_phase(tmp_path):
    plates = _plates()
    rows = gp.phase_scores(gp.stances(T, plates, plates), T, plates, plates, W)
    path = gp.write_phase_table(tmp_path / "grf_phases.csv", rows)
    text = path.read_text().splitlines()
    assert text[0].startswith("foot,phase,component,start [s],end [s],rms [BW]")
    assert len(text) == 1 + len(rows)
    table = gp.summary_lines(rows)
    assert any(line.startswith("| r | pre-swing | 0.700–0.800 |") for line in table)


def test_the_stance_score_covers_heel_strike_to_toe_off_and_nothing_else():
    plates = _plates()
    ours = {k: v.copy() for k, v in plates.items()}
    ours["r"][(T >= 0.2) & (T < 0.5), 1] += 0.2 * W   # 0.2 BW over half the right stance
    ours["r"][(T >= 1.0) & (T < 1.5), 1] = W           # a swing-time error, outside the stance
    found = gp.stances(T, ours, plates)
    scores = gp.stance_scores(found, T, ours, plates, W)
    assert scores["r vertical"][0] == pytest.approx(0.2 * np.sqrt(0.5))
    assert scores["r anterior"][0] == 0.0
    assert scores["l vertical"][0] == 0.0   # its one whole stance, 0.7-1.3 s


def test_toe_off_is_not_taken_from_an_earlier_stance():
    plates = _plates()
    ours = {k: v.copy() for k, v in plates.items()}
    ours["r"][(T >= 0.0) & (T < 0.1), 1] = W   # an earlier step, off at 0.1 s
    ours["r"][T >= 0.2, 1] = W                 # this stance never ends
    (right,) = [s for s in gp.stances(T, ours, plates) if s.foot == "r"]
    assert np.isnan(right.predicted_off)
    assert any("never leaves the floor" in x for x in gp.toe_off_lines([right]))
