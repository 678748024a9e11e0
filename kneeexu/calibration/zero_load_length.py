"""Zero-load-length (l₀) calibration of ligament bundles against a recorded laxity test.

The source (thesis ch. 2) starts every bundle at its imaging (MRI origin–insertion) length, runs
the laxity simulation, and lengthens each bundle whose force exceeded 50 N; repeat until none
does. Here one simulation is a user callback ``simulate(l0) -> SimulationPeaks`` (so this module
knows nothing of Exudyn) and the l₀ update is one of three small functions:

- :func:`source_rule` — the thesis: l₀ ← (l₀ + peak length)/2 for every bundle over the threshold.
- :func:`force_law` — invert the Blankevoort law at the recorded peak length so that the bundle
  would carry ``target`` = target_fraction·threshold there. Exact when the peak length does not
  depend on l₀; otherwise the knee moves further once bundles are longer, hence re-simulation.
- :func:`illinois` — per-bundle safeguarded secant on g(l₀) = peak_force(l₀) − target over that
  bundle's (l₀, peak force) history, Illinois-modified regula falsi once g changes sign; first
  step and fallback are :func:`force_law`.

Units: lengths mm, forces N, times s; stiffness k [N] per unit strain, ε₁ [-] as in
:mod:`kneeexu.tissues.blankevoort1991`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Mapping

from ..errors import InputError
from ..tissues.blankevoort1991 import DEFAULT_TRANSITION_STRAIN, l0_for_force

DEFAULT_THRESHOLD = 50.0  # N, the source's acceptance force
DEFAULT_TARGET_FRACTION = 0.9  # aim below the threshold so that small peak-length drift passes
DEFAULT_TIGHTEN_BELOW = 0.5  # fraction of the threshold under which tighten=True shortens


@dataclass(frozen=True)
class SimulationPeaks:
    """What one laxity simulation reports, per bundle, as maxima over the run.

    peak_force [N], peak_length [mm]: ``{bundle: value}``. completed: the run reached its end;
    a failed run still reports the peaks of what it computed, up to ``time_reached`` [s].
    wall_time [s]: the simulation's own timing; None lets :func:`calibrate` time the call.
    """

    peak_force: Mapping[str, float]
    peak_length: Mapping[str, float]
    completed: bool = True
    time_reached: float = math.nan
    wall_time: float | None = None


@dataclass(frozen=True)
class IterationRecord:
    """One simulation of a calibration: the l₀ [mm] it used and what it reported."""

    l0: dict[str, float]
    peak_force: dict[str, float]
    peak_length: dict[str, float]
    completed: bool
    time_reached: float
    wall_time: float

    @property
    def max_force(self) -> float:
        """Largest peak force over the bundles [N]."""
        return max(self.peak_force.values())

    def over(self, threshold: float) -> list[str]:
        """Bundles at or over ``threshold`` [N] (at exactly the threshold is not "< threshold",
        so it must be updated too, or the loop would stall)."""
        return sorted(b for b, f in self.peak_force.items() if f >= threshold)


@dataclass(frozen=True)
class CalibrationResult:
    """Outcome of :func:`calibrate`.

    l0 [mm]: the l₀ of the LAST simulation, so that it always matches ``iterations[-1]``'s peaks
    (also when not converged). converged: that simulation completed and every peak force was
    below ``threshold`` [N]. iterations: one record per simulation; ``updates`` = simulations − 1
    l₀ updates. wall_time [s]: the whole calibration. message: why it stopped.
    """

    l0: dict[str, float]
    converged: bool
    iterations: list[IterationRecord]
    simulations: int
    wall_time: float
    method: str
    threshold: float
    target: float
    message: str

    @property
    def updates(self) -> int:
        """Number of l₀ updates (each is followed by one simulation)."""
        return max(self.simulations - 1, 0)

    @property
    def final(self) -> IterationRecord:
        return self.iterations[-1]


@dataclass(frozen=True)
class _Settings:
    threshold: float
    target: float
    stiffness: dict[str, float]
    eps1: dict[str, float]
    tighten: bool = False
    tighten_below: float = DEFAULT_TIGHTEN_BELOW


def _law_l0(bundle: str, rec: IterationRecord, s: _Settings) -> float:
    """l₀ [mm] at which ``bundle`` carries exactly the target at its last peak length."""
    return float(l0_for_force(rec.peak_length[bundle], s.target, s.stiffness[bundle],
                              s.eps1[bundle]))


def _midpoint(bundle: str, l0: Mapping[str, float], rec: IterationRecord) -> float:
    return 0.5 * (l0[bundle] + rec.peak_length[bundle])


def source_rule(l0: Mapping[str, float], rec: IterationRecord, s: _Settings,
                state: dict | None = None) -> dict[str, float]:
    """The thesis rule: every bundle over the threshold gets l₀ ← (l₀ + peak length)/2 [mm]."""
    new = dict(l0)
    for b in rec.over(s.threshold):
        new[b] = _midpoint(b, l0, rec)
    return new


def _force_law_over(bundle: str, l0: Mapping[str, float], rec: IterationRecord,
                    s: _Settings) -> float:
    cand = _law_l0(bundle, rec, s)
    # The inversion uses the elastic law only. If damping raised the peak force while the spring
    # force at the peak length stayed under the target, the inversion would SHORTEN a bundle that
    # is over the threshold; such a bundle must get longer, so take the source's midpoint.
    return cand if cand > l0[bundle] else _midpoint(bundle, l0, rec)


def force_law(l0: Mapping[str, float], rec: IterationRecord, s: _Settings,
              state: dict | None = None) -> dict[str, float]:
    """Bundles over the threshold: l₀ such that the law gives ``target`` [N] at the recorded peak
    length. With ``tighten``: bundles under tighten_below·threshold are shortened the same way."""
    new = dict(l0)
    for b, f in rec.peak_force.items():
        if f >= s.threshold:
            new[b] = _force_law_over(b, l0, rec, s)
        elif s.tighten and f < s.tighten_below * s.threshold:
            new[b] = min(l0[b], _law_l0(b, rec, s))  # only ever shorten here
    return new


def _feed(st: dict, x: float, g: float) -> None:
    """Add the point (l₀ = x [mm], g = F − target [N]) to one bundle's secant/Illinois state."""
    if "b" not in st:
        st["b"] = (x, g)
        return
    bx, bg = st["b"]
    if x == bx:
        # Same l₀ simulated again (other bundles moved): the newest force is the relevant one.
        st["b"] = (x, g)
    elif st.get("bracket"):
        if g * bg < 0.0:
            st["a"] = st["b"]
        else:
            ax, ag = st["a"]
            st["a"] = (ax, 0.5 * ag)  # Illinois: halve the kept end so it cannot stick
        st["b"] = (x, g)
    else:
        st["a"], st["b"] = st["b"], (x, g)
        st["bracket"] = g * bg < 0.0


def _secant(st: dict, x: float, peak_length: float, law: float) -> float | None:
    """Next l₀ [mm] from the state, or None when the secant is not usable. ``law`` [mm] is the
    force-law step, ``peak_length`` [mm] the bundle's last peak length."""
    if "a" not in st:
        return None
    (ax, ag), (bx, bg) = st["a"], st["b"]
    if ag == bg or ax == bx:
        return None
    c = bx - bg * (bx - ax) / (bg - ag)
    if not math.isfinite(c) or c <= x:  # called only while over: the bundle must get longer
        return None
    if st.get("bracket"):
        return c if min(ax, bx) < c < max(ax, bx) else None
    # Without a bracket the force must fall as l₀ grows. The force-law step is exact if the
    # peak length stays put and the peak length only grows with l₀ (a less constrained knee),
    # so go at least that far; never past the last peak length, where the bundle would be slack
    # (a flat toe makes wild secant steps, and a slack bundle would pass the threshold test).
    slope = (bg - ag) / (bx - ax)
    if slope >= 0.0 or law >= peak_length:
        return None
    return min(max(c, law), peak_length)


def illinois(l0: Mapping[str, float], rec: IterationRecord, s: _Settings,
             state: dict) -> dict[str, float]:
    """Per bundle over the threshold: secant/Illinois step on g(l₀) = F(l₀) − target, falling
    back to :func:`force_law` (also the first step). ``state`` carries the per-bundle history
    between calls; bundles seen before are fed every run, also while under the threshold, so
    that a sign change of g (overshoot below the target) is kept as a bracket."""
    over = set(rec.over(s.threshold))
    new = dict(l0)
    for b in sorted(over | set(state)):
        st = state.setdefault(b, {})
        _feed(st, l0[b], rec.peak_force[b] - s.target)
        if b in over:
            law = _force_law_over(b, l0, rec, s)
            c = _secant(st, l0[b], rec.peak_length[b], law)
            new[b] = law if c is None else c
    return new


METHODS: dict[str, Callable] = {"source_rule": source_rule, "force_law": force_law,
                                "illinois": illinois}


def _positive_finite(x) -> bool:
    try:
        return math.isfinite(float(x)) and float(x) > 0.0
    except (TypeError, ValueError):
        return False


def _check_inputs(initial_l0, stiffness, eps1, method, threshold, target_fraction,
                  max_iterations, tighten) -> tuple[dict, dict, dict]:
    if method not in METHODS:
        raise InputError(f"unknown calibration method '{method}'", key="method",
                         expected=" | ".join(METHODS), got=method)
    if tighten and method != "force_law":
        raise InputError("tighten applies to the force_law method only", key="tighten",
                         expected="method='force_law'", got=method)
    if not _positive_finite(threshold):
        raise InputError("threshold must be a positive force", key="threshold",
                         expected="> 0 N", got=threshold)
    if not 0.0 < target_fraction < 1.0:
        # 1 would aim exactly at the threshold, which never satisfies "< threshold".
        raise InputError("target_fraction must lie strictly between 0 and 1",
                         key="target_fraction", expected="0 < f < 1", got=target_fraction)
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) \
            or max_iterations < 0:
        raise InputError("max_iterations must be a non-negative integer", key="max_iterations",
                         expected="int >= 0", got=max_iterations)
    if not initial_l0:
        raise InputError("no bundles to calibrate", key="initial_l0",
                         expected="{bundle: l0 [mm]}")
    l0, k, e1 = {}, {}, {}
    for b, v in initial_l0.items():
        if not _positive_finite(v):
            raise InputError(f"bundle '{b}': zero-load length must be positive",
                             key=f"initial_l0.{b}", expected="l0 > 0 mm", got=v)
        if b not in stiffness:
            raise InputError(f"bundle '{b}' has no stiffness", key=f"stiffness.{b}",
                             expected="stiffness > 0 N for every bundle")
        if not _positive_finite(stiffness[b]):
            raise InputError(f"bundle '{b}': stiffness must be positive",
                             key=f"stiffness.{b}", expected="> 0 N", got=stiffness[b])
        e = eps1.get(b) if isinstance(eps1, Mapping) else eps1
        if not _positive_finite(e):
            raise InputError(f"bundle '{b}': transition strain eps1 missing or not positive",
                             key=f"eps1.{b}", expected="eps1 > 0", got=e)
        l0[b], k[b], e1[b] = float(v), float(stiffness[b]), float(e)
    return l0, k, e1


def _record(l0: dict, peaks, elapsed: float) -> IterationRecord:
    """Check the callback's answer for every calibrated bundle and freeze it as a record."""
    if not isinstance(peaks, SimulationPeaks):
        raise InputError("simulate must return a SimulationPeaks", key="simulate",
                         expected="SimulationPeaks", got=type(peaks).__name__)
    force, length = {}, {}
    for b in l0:
        f = peaks.peak_force.get(b)
        n = peaks.peak_length.get(b)
        if f is None or n is None:
            raise InputError(f"simulation reported no peak for bundle '{b}'",
                             key=f"peaks.{b}", expected="peak_force and peak_length")
        if not (math.isfinite(float(f)) and float(f) >= 0.0) or not _positive_finite(n):
            raise InputError(f"bundle '{b}': simulated peaks must be finite",
                             key=f"peaks.{b}", expected="force >= 0 N, length > 0 mm",
                             got={"peak_force": f, "peak_length": n})
        force[b], length[b] = float(f), float(n)
    wall = elapsed if peaks.wall_time is None else float(peaks.wall_time)
    return IterationRecord(dict(l0), force, length, bool(peaks.completed),
                           float(peaks.time_reached), wall)


def _pending(rec: IterationRecord, s: _Settings) -> list[str]:
    """Bundles that still need an update: over the threshold, or (tighten) far below it."""
    todo = set(rec.over(s.threshold))
    if s.tighten:
        todo |= {b for b, f in rec.peak_force.items() if f < s.tighten_below * s.threshold}
    return sorted(todo)


def _say(progress, method: str, n: int, rec: IterationRecord, s: _Settings) -> None:
    if progress is None:
        return
    worst = max(rec.peak_force, key=rec.peak_force.get)
    progress(f"[{method}] simulation {n}: max peak force {rec.max_force:.4g} N ({worst}), "
             f"{len(rec.over(s.threshold))} bundle(s) >= {s.threshold:g} N, "
             f"completed={rec.completed}, t={rec.time_reached:.4g} s, "
             f"wall {rec.wall_time:.3g} s")


def calibrate(simulate: Callable[[dict], SimulationPeaks], initial_l0: Mapping[str, float],
              stiffness: Mapping[str, float],
              eps1: Mapping[str, float] | float = DEFAULT_TRANSITION_STRAIN, *,
              method: str = "force_law", threshold: float = DEFAULT_THRESHOLD,
              target_fraction: float = DEFAULT_TARGET_FRACTION, max_iterations: int = 20,
              tighten: bool = False, tighten_below: float = DEFAULT_TIGHTEN_BELOW,
              progress: Callable[[str], None] | None = print) -> CalibrationResult:
    """Calibrate l₀ [mm] per bundle so that no peak force reaches ``threshold`` [N].

    simulate(l0) runs the laxity test with ``{bundle: l0 [mm]}`` and returns its
    :class:`SimulationPeaks`. initial_l0 [mm] (the source: imaging lengths), stiffness [N] and
    eps1 [-] (a float for all bundles, or a dict) per bundle. method: 'source_rule',
    'force_law' or 'illinois' (module docstring); target = target_fraction·threshold [N].
    max_iterations: l₀ updates at most, i.e. at most max_iterations + 1 simulations.
    tighten (force_law only): also shorten bundles under tighten_below·threshold to the target,
    and accept a run only when none is left there. progress: called with one line per
    simulation (None: quiet).

    Converged means the last simulation completed AND every peak force < threshold; a failed
    run (completed=False) is never accepted. When the loop stops otherwise (max_iterations, a
    failed run with nothing over the threshold to change, no change) the result says so.
    """
    l0, k, e1 = _check_inputs(initial_l0, stiffness, eps1, method, threshold, target_fraction,
                              max_iterations, tighten)
    s = _Settings(float(threshold), float(target_fraction) * float(threshold), k, e1,
                  bool(tighten), float(tighten_below))
    step, state = METHODS[method], {}
    records: list[IterationRecord] = []
    converged, message = False, ""
    start = time.perf_counter()
    for n in range(max_iterations + 1):
        t0 = time.perf_counter()
        peaks = simulate(dict(l0))
        rec = _record(l0, peaks, time.perf_counter() - t0)
        records.append(rec)
        _say(progress, method, n + 1, rec, s)
        todo = _pending(rec, s)
        if rec.completed and not todo:
            converged, message = True, (f"all peak forces < {s.threshold:g} N in a completed "
                                        f"simulation")
            break
        if not todo:
            # Nothing to change: the same l₀ would fail the same way, so stop and say so.
            message = (f"simulation did not complete (stopped at t = {rec.time_reached:.4g} s) "
                       f"while every bundle was below {s.threshold:g} N; not converged")
            break
        if n == max_iterations:
            message = (f"max_iterations = {max_iterations} reached with "
                       f"{len(todo)} bundle(s) still to update; not converged")
            break
        new = step(l0, rec, s, state)
        if new == l0:
            message = "the update changed no l0; not converged"
            break
        l0 = new
    return CalibrationResult(l0=dict(l0), converged=converged, iterations=records,
                             simulations=len(records), wall_time=time.perf_counter() - start,
                             method=method, threshold=s.threshold, target=s.target,
                             message=message)
