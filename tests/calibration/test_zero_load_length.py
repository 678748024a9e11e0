"""Zero-load-length calibration on toys with known answers (no Exudyn)."""

from __future__ import annotations

import math

import pytest

from kneeexu.calibration import SimulationPeaks, calibrate
from kneeexu.errors import InputError
from kneeexu.tissues import blankevoort1991 as blk

from .toys import EPS1, K, L_MAX, PrescribedPath, SoftKnee

THRESHOLD, TARGET = 50.0, 45.0  # N; target = 0.9 * threshold
L0_START = {"ACL": 32.0, "MCL": 36.0, "PCL": 33.0}  # mm; PCL is slack (L_MAX < 33)


def run(sim, method, l0=L0_START, stiffness=K, **kw):
    kw.setdefault("progress", None)
    return calibrate(sim, l0, stiffness, EPS1, method=method, **kw)


def test_toy_starts_over_threshold_with_one_slack_bundle():
    first = PrescribedPath()(L0_START)
    assert first.peak_force["ACL"] > THRESHOLD and first.peak_force["MCL"] > THRESHOLD
    assert first.peak_force["PCL"] == 0.0


def test_force_law_hits_target_in_one_update_then_verifies():
    sim = PrescribedPath()
    r = run(sim, "force_law")
    assert r.converged and r.simulations == 2 and r.updates == 1 and sim.calls == 2
    final = r.final
    for b in ("ACL", "MCL"):
        assert final.peak_force[b] == pytest.approx(TARGET, rel=1e-9)
        expected = blk.l0_for_force(L_MAX[b], TARGET, K[b], EPS1)
        assert r.l0[b] == pytest.approx(expected, rel=1e-12)
    assert r.l0["PCL"] == L0_START["PCL"]  # under the threshold: untouched
    assert r.iterations[0].l0 == L0_START and r.iterations[1].l0 == r.l0
    assert r.target == TARGET and r.method == "force_law"


def test_source_rule_converges_within_closed_form_bound():
    r = run(PrescribedPath(), "source_rule")
    assert r.converged and r.simulations > 2
    assert all(f < THRESHOLD for f in r.final.peak_force.values())
    for b in ("ACL", "MCL"):
        l0_at_threshold = blk.l0_for_force(L_MAX[b], THRESHOLD, K[b], EPS1)
        assert l0_at_threshold < r.l0[b] < L_MAX[b]
        # The rule halves the gap to L_max at each update of this bundle.
        n = sum(1 for rec in r.iterations[:-1] if rec.peak_force[b] >= THRESHOLD)
        assert r.l0[b] == pytest.approx(L_MAX[b] - (L_MAX[b] - L0_START[b]) / 2 ** n)
    assert r.l0["PCL"] == L0_START["PCL"]


def test_illinois_converges_to_target():
    r = run(PrescribedPath(), "illinois")
    assert r.converged
    for b in ("ACL", "MCL"):
        assert r.final.peak_force[b] == pytest.approx(TARGET, rel=1e-6)


@pytest.mark.parametrize("method", ["force_law", "illinois", "source_rule"])
def test_peak_length_moving_with_l0_needs_resimulation(method):
    sim = SoftKnee()
    start = {"ACL": 34.0}
    r = run(sim, method, l0=start, stiffness={"ACL": sim.K_BUNDLE})
    assert r.converged and r.final.peak_force["ACL"] < THRESHOLD
    assert r.simulations > 2  # the first update moves the peak length: no one-shot answer
    lengths = [rec.peak_length["ACL"] for rec in r.iterations]
    assert lengths == sorted(lengths)  # longer l0, less constrained knee, longer peak length
    # The result is self-consistent: the reported peaks are those of the final l0.
    length, force = sim.peak(r.l0["ACL"])
    assert r.final.peak_force["ACL"] == pytest.approx(force)
    assert r.final.peak_length["ACL"] == pytest.approx(length)


def test_force_law_first_update_overshoots_on_soft_knee():
    sim = SoftKnee()
    r = run(sim, "force_law", l0={"ACL": 34.0}, stiffness={"ACL": sim.K_BUNDLE})
    assert r.iterations[1].peak_force["ACL"] > THRESHOLD  # verify run fails: re-simulate
    assert r.simulations > 2


def test_illinois_is_faster_than_force_law_on_soft_knee():
    sims = {}
    for method in ("force_law", "illinois"):
        sim = SoftKnee()
        sims[method] = run(sim, method, l0={"ACL": 34.0},
                           stiffness={"ACL": sim.K_BUNDLE}).simulations
    assert sims["illinois"] < sims["force_law"]


def test_tighten_shortens_slack_bundle_to_target():
    r = run(PrescribedPath(), "force_law", tighten=True)
    assert r.converged
    assert r.l0["PCL"] < L0_START["PCL"]
    assert r.final.peak_force["PCL"] == pytest.approx(TARGET, rel=1e-9)


# --- failed runs and limits -------------------------------------------------------------------

class FailingAt:
    """Wraps a toy: runs numbered in ``fail`` (or, with ``when_below``, every run whose peaks are
    all under the threshold) stop early (completed=False) reporting the same peaks."""

    def __init__(self, sim, fail=(), when_below=False):
        self.sim, self.fail, self.when_below, self.calls = sim, set(fail), when_below, 0

    def __call__(self, l0):
        self.calls += 1
        p = self.sim(l0)
        below = max(p.peak_force.values()) < THRESHOLD
        if self.calls in self.fail or (self.when_below and below):
            return SimulationPeaks(p.peak_force, p.peak_length, False, 0.37)
        return p


@pytest.mark.parametrize("method", ["force_law", "illinois", "source_rule"])
def test_failed_run_below_threshold_is_never_converged(method):
    sim = FailingAt(PrescribedPath(), when_below=True)  # the run that would pass fails
    r = run(sim, method)
    assert not r.converged
    assert not r.final.completed and r.final.time_reached == 0.37
    assert all(f < THRESHOLD for f in r.final.peak_force.values())
    assert "did not complete" in r.message
    assert sim.calls == r.simulations  # stops there: the same l0 would fail the same way
    reference = run(PrescribedPath(), method)
    assert r.simulations == reference.simulations and r.l0 == reference.l0


def test_failed_run_over_threshold_keeps_calibrating():
    sim = FailingAt(PrescribedPath(), fail={1})
    r = run(sim, "force_law")
    assert r.converged and r.simulations == 2
    assert not r.iterations[0].completed and r.final.completed


def test_always_failing_run_is_not_converged():
    sim = FailingAt(PrescribedPath(), fail=range(1, 100))
    r = run(sim, "source_rule")
    assert not r.converged and not r.final.completed


def test_max_iterations_reached_is_reported():
    r = run(PrescribedPath(), "source_rule", max_iterations=1)
    assert not r.converged and r.simulations == 2
    assert "max_iterations" in r.message
    assert r.final.max_force >= THRESHOLD
    assert r.l0 == r.final.l0  # the returned l0 is the one whose peaks are reported


def test_progress_gets_one_line_per_simulation():
    lines = []
    r = run(PrescribedPath(), "force_law", progress=lines.append)
    assert len(lines) == r.simulations and "max peak force" in lines[0]


def test_wall_time_from_callback_or_measured():
    r = run(PrescribedPath(), "force_law")
    assert all(rec.wall_time >= 0.0 for rec in r.iterations)
    sim = PrescribedPath()

    def timed(l0):
        p = sim(l0)
        return SimulationPeaks(p.peak_force, p.peak_length, True, 1.0, wall_time=40.0)
    r = run(timed, "force_law")
    assert [rec.wall_time for rec in r.iterations] == [40.0, 40.0]


# --- input errors -----------------------------------------------------------------------------

def test_missing_stiffness_names_bundle():
    with pytest.raises(InputError, match="MCL"):
        run(PrescribedPath(), "force_law", stiffness={"ACL": 2000.0, "PCL": 3000.0})


@pytest.mark.parametrize("bad", [0.0, -3.0, math.nan, "x"])
def test_non_positive_l0_names_bundle(bad):
    with pytest.raises(InputError, match="PCL"):
        run(PrescribedPath(), "force_law", l0={**L0_START, "PCL": bad})


@pytest.mark.parametrize("kw, word", [
    ({"method": "bisection"}, "method"),
    ({"threshold": 0.0}, "threshold"),
    ({"target_fraction": 1.0}, "target_fraction"),
    ({"max_iterations": -1}, "max_iterations"),
    ({"method": "source_rule", "tighten": True}, "tighten"),
])
def test_bad_options(kw, word):
    kw = {"method": "force_law", **kw}
    with pytest.raises(InputError, match=word):
        calibrate(PrescribedPath(), L0_START, K, EPS1, progress=None, **kw)


def test_eps1_dict_missing_bundle_and_nonpositive_stiffness():
    with pytest.raises(InputError, match="MCL"):
        calibrate(PrescribedPath(), L0_START, K, {"ACL": 0.03, "PCL": 0.03}, progress=None)
    with pytest.raises(InputError, match="ACL"):
        calibrate(PrescribedPath(), L0_START, {**K, "ACL": -1.0}, EPS1, progress=None)


def test_simulation_missing_or_bad_peaks():
    def missing(l0):
        return SimulationPeaks({"ACL": 1.0}, {"ACL": 30.0})
    with pytest.raises(InputError, match="MCL"):
        run(missing, "force_law")

    def nan_force(l0):
        return SimulationPeaks({b: math.nan for b in l0}, {b: 30.0 for b in l0})
    with pytest.raises(InputError, match="finite"):
        run(nan_force, "force_law")
    with pytest.raises(InputError, match="SimulationPeaks"):
        run(lambda l0: {"ACL": 1.0}, "force_law")


def test_illinois_bracket_halves_the_kept_end():
    from kneeexu.calibration.zero_load_length import _feed, _secant
    st = {}
    _feed(st, 30.0, 100.0)
    assert _secant(st, 30.0, 40.0, 31.0) is None  # one point: no secant, force-law step
    _feed(st, 32.0, -20.0)  # overshoot below the target: bracket [30, 32]
    assert st["bracket"] and st["a"] == (30.0, 100.0)
    _feed(st, 31.5, -5.0)  # same side as the last point: the kept end's g is halved
    assert st["a"] == (30.0, 50.0) and st["b"] == (31.5, -5.0)
    _feed(st, 31.0, 10.0)  # sign change: the last point becomes the kept end
    assert st["a"] == (31.5, -5.0) and st["b"] == (31.0, 10.0)
    c = _secant(st, 31.0, 40.0, 31.2)
    assert 31.0 < c < 31.5 and c == pytest.approx(31.0 + 10.0 * 0.5 / 15.0)
