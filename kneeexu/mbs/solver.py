"""Solver settings that suit the knee model, and a dynamic run that retries with smaller steps.

Settings follow the measured recipe (docs/exudyn-notes.md): generalized-α with spectral radius
0.7–0.8, modified Newton with an early Jacobian update (DEFAULT_MAX_MODIFIED_NEWTON_ITERATIONS),
EigenSparse, relative Newton tolerance 1e-6 and an absolute tolerance in the mm–N system,
solution files off, sensors stored in memory.
"""

from __future__ import annotations

import copy
import math
import time as _time
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np

from ..errors import InputError, KneeexuError
from .contact_loads import reset_contacts
from .handles import Handles, sensor_data
from .model import assemble_system

OVT = exu.OutputVariableType

# Exudyn's absolute Newton criterion is ‖residual‖/n ≤ tol, residuals here in N (forces) and
# N·mm (torques): its default 1e-8 asks for 1e-11 N·m. 1e-6 is still far below any tissue
# force that matters; in the 30-ligament benchmark iterations per step were the same from 1e-8
# to 1e-4 (the relative tolerance decides), and 1e-3 began to move the trajectory.
DEFAULT_NEWTON_ABS_TOL = 1e-6

# Modified Newton: Exudyn keeps a Jacobian across steps and updates it once a step's iteration
# count passes maxModifiedNewtonIterations (or convergence is poor: contraction > 0.5 from the
# third iteration on). With Exudyn's 8 a step runs up to 9 iterations on a Jacobian from many
# steps before; with 3 the Jacobian is renewed after 4 iterations that have not converged.
# Measured, same (shared, noisy) machine, medians, with the compiled batched contact kernel:
#   benchmarks/contact_coupling.py, 100 wedge pairs, batched analytic contact Jacobian, 0.2 s:
#     8: 3,150-4,030 µs/step at 8.6 iterations/step and 8 Jacobians; 3: 1,530-2,060 µs/step,
#     3.4 it/step, 25 Jacobians; 2: 1,660-2,180 (3.2 it/step, 36 Jacobians); 1: 1,330-1,960;
#     0: 2,650; a Jacobian every step (modifiedNewtonJacUpdatePerStep): 1,650-2,060 at
#     1.3 it/step.
#     A residual costs ~0.4 ms there and a Jacobian ~1 ms, so fewer iterations pay while
#     Jacobians stay rarer than one per step. A contraction limit of 0.3 or 0.8 changed nothing.
#   default knee, passive flexion (batched): the tests' short run (0.4 s, tolerance 1e-4)
#     takes 2.3-2.6 s with 8, 3 or 2 alike (at 1e-6 all stop at t = 0.20 s at h = 1 ms and
#     finish at 0.5 ms, 5.7-5.9 s); benchmarks/knee_passive_flexion.py gave 7.7 ms/step with 8
#     and 8.0-8.5 with 3 over runs that stop at different times (t = 0.59, 0.66 s). There a
#     Jacobian costs ~2.4 ms (meniscus bushings, factorisation) and most updates come from the
#     contraction test, so this count hardly matters.
#   1 is not robust: on tests/mbs/test_solver.py's violent stiff drop it fails at every step
#     tried (near-full-Newton overshoots trip Exudyn's contraction restarts), where 2, 3 and 8
#     fail at 50 ms and recover at 25 ms alike. Of 2 and 3, 3 needs fewer Jacobians, which
#     matters where one is dear (the knee, the loads coupling's numerical Jacobian).
# All converge to the same Newton tolerance: in the benchmark the final positions of the
# settings differ by <= 2e-9 mm, as much as each differs from full Newton at 1e-9.
DEFAULT_MAX_MODIFIED_NEWTON_ITERATIONS = 3

# Exudyn's newton.adaptInitialResidual (default True) raises a step's reference residual to the
# largest residual met in its first iteration. On the knee a first iterate can overshoot into a
# state with kN contact forces; measured against that, relativeTolerance accepted a state with the
# patella at 77 m/s (default knee, passive flexion, t = 0.596 s at relative tolerance 1e-7 and
# t = 0.659 s at 1e-4: one "converged" step, then the blow-up). Off, the residual must fall
# relative to the step's true starting residual; the same run then passes 0.9 s.
ADAPT_INITIAL_RESIDUAL = False


class SimulationFailed(KneeexuError):
    """A dynamic run failed: numerically even at the smallest step tried, or at once on a
    model or user-function error.

    Attributes: ``time_reached`` [s] (solver time at failure), ``attempts`` (list of
    (step [s], time reached [s], solver message)), ``culprit`` (text naming the item with the
    largest or a non-finite force), ``sensor_data`` (what the sensors stored in the attempt
    that got furthest, as :func:`kneeexu.mbs.handles.sensor_data`), ``steps_taken`` and
    ``newton_iterations`` (of that attempt).
    """

    def __init__(self, message: str, *, time_reached: float, attempts, culprit: str,
                 sensor_data: dict, steps_taken: int = 0, newton_iterations: int = 0):
        super().__init__(message)
        self.time_reached = time_reached
        self.attempts = attempts
        self.culprit = culprit
        self.sensor_data = sensor_data
        self.steps_taken = steps_taken
        self.newton_iterations = newton_iterations


@dataclass
class RunReport:
    """A successful run: sensor data, the step that succeeded [s], every attempt, Newton
    statistics of the successful attempt and its wall-clock time [s]."""

    sensor_data: dict
    step: float
    attempts: list = field(default_factory=list)
    newton_iterations: int = 0
    jacobians: int = 0
    steps_taken: int = 0
    wall_time: float = 0.0


def solver_settings(end_time: float, step: float, *, spectral_radius: float = 0.8,
                    newton_rel_tol: float = 1e-6, newton_abs_tol: float = DEFAULT_NEWTON_ABS_TOL,
                    record_period: float | None = None, min_step: float | None = None,
                    loads_jacobian: int = 2, adaptive_step: bool = True,
                    start_time: float = 0.0,
                    max_modified_newton_iterations: int = DEFAULT_MAX_MODIFIED_NEWTON_ITERATIONS,
                    jacobian_update_per_step: bool = False,
                    full_newton: bool = False) -> exu.SimulationSettings:
    """Exudyn settings for a generalized-α run from ``start_time`` to ``end_time`` [s] with
    maximum step ``step`` [s].

    record_period [s]: sensor sampling (default: every step). min_step [s]: smallest step the
    solver's own adaptive reduction may reach (default step/64) before it gives up.
    loads_jacobian: ``timeIntegration.computeLoadsJacobian`` — 2 (default) differentiates
    user-function loads such as mesh contact w.r.t. coordinates and velocities; 0 ignores them.
    max_modified_newton_iterations: ``newton.maxModifiedNewtonIterations``, Newton iterations
    past which the Jacobian is updated (see DEFAULT_MAX_MODIFIED_NEWTON_ITERATIONS for why 3;
    Exudyn's own default is 8). jacobian_update_per_step:
    ``newton.modifiedNewtonJacUpdatePerStep``, a new Jacobian at every step (slower here).
    full_newton: a new Jacobian at every iteration (``newton.useModifiedNewton`` False).
    """
    span = end_time - start_time
    if not (step > 0 and span > 0):
        raise InputError("need step > 0 and end_time > start_time",
                         expected="positive step [s] and time span [s]",
                         got={"step": step, "start": start_time, "end": end_time})
    n_steps = max(1, int(round(span / step)))
    if not math.isclose(n_steps * step, span, rel_tol=1e-9):
        raise InputError("the time span is not a whole number of steps", key="step",
                         expected=f"a step dividing {span} s", got=step)
    if not 0.0 <= spectral_radius <= 1.0:
        raise InputError("spectral radius out of range", key="spectral_radius",
                         expected="0 ≤ ρ∞ ≤ 1", got=spectral_radius)
    if loads_jacobian not in (0, 1, 2):
        raise InputError("computeLoadsJacobian is 0, 1 or 2", key="loads_jacobian",
                         got=loads_jacobian)
    if not (isinstance(max_modified_newton_iterations, (int, np.integer))
            and not isinstance(max_modified_newton_iterations, bool)
            and max_modified_newton_iterations >= 0):
        raise InputError("maxModifiedNewtonIterations is a whole number >= 0",
                         key="max_modified_newton_iterations",
                         got=max_modified_newton_iterations)
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.startTime = float(start_time)
    ti.endTime = float(end_time)
    ti.numberOfSteps = n_steps
    ti.generalizedAlpha.spectralRadius = float(spectral_radius)
    ti.newton.useModifiedNewton = not full_newton
    ti.newton.maxModifiedNewtonIterations = int(max_modified_newton_iterations)
    ti.newton.modifiedNewtonJacUpdatePerStep = bool(jacobian_update_per_step)
    ti.newton.relativeTolerance = float(newton_rel_tol)
    ti.newton.adaptInitialResidual = ADAPT_INITIAL_RESIDUAL
    ti.newton.absoluteTolerance = float(newton_abs_tol)
    ti.adaptiveStep = bool(adaptive_step)
    ti.minimumStepSize = float(min_step if min_step is not None else step / 64.0)
    ti.computeLoadsJacobian = int(loads_jacobian)
    ti.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = float(record_period if record_period is not None else step)
    return ss


def settings_step(settings: exu.SimulationSettings) -> float:
    """The (maximum) step [s] of ``settings``."""
    ti = settings.timeIntegration
    return (ti.endTime - ti.startTime) / ti.numberOfSteps


def _with_step(settings, factor: float):
    ss = copy.deepcopy(settings)
    ti = ss.timeIntegration
    ti.numberOfSteps = int(round(ti.numberOfSteps / factor))
    ti.minimumStepSize = ti.minimumStepSize * factor
    return ss


def _all_sensor_data(mbs) -> dict:
    out = {}
    for i in range(mbs.systemData.NumberOfSensors()):
        name = mbs.GetSensor(i).get("name") or f"sensor{i}"
        try:
            out[name] = np.asarray(mbs.GetSensorStoredData(i), dtype=float)
        except exu.ExudynError:
            continue
    return out


def _force_norm(value) -> float:
    a = np.atleast_1d(np.asarray(value, dtype=float))
    return float("nan") if not np.all(np.isfinite(a)) else float(np.linalg.norm(a))


def _largest(forces: dict[str, float]) -> str | None:
    finite = {k: v for k, v in forces.items() if math.isfinite(v)}
    if not finite:
        return None
    top = max(finite, key=finite.get)
    return f"{top} {finite[top]:.4g} N"


def _recorded_peaks(handles: Handles, data: dict) -> dict[str, float]:
    peaks = {}
    for kind, channel in (("ligament", "force"), ("bushing", "force"), ("contact", "force_b"),
                          ("contact", "force_a")):
        for name in handles.of_kind(kind):
            d = data.get(f"{name}/{channel}")
            if d is None or not len(d):
                continue
            norms = np.linalg.norm(d[:, 1:], axis=1)
            key = f"{kind} '{name}'"
            peak = float("nan") if not np.all(np.isfinite(norms)) else float(norms.max())
            peaks[key] = peak if key not in peaks else max(peaks[key], peak)
    return peaks


def culprit_report(mbs, handles: Handles | None, data: dict | None = None) -> str:
    """Which connector or contact carries the largest force in the current (last reached)
    state and over the recorded data, and which have non-finite forces."""
    if handles is None:
        return "no handles given: connector and contact forces not inspected"
    now: dict[str, float] = {}
    for kind in ("ligament", "bushing"):
        for name, h in handles.of_kind(kind).items():
            try:
                now[f"{kind} '{name}'"] = _force_norm(
                    mbs.GetObjectOutput(h.object, OVT.ForceLocal))
            except exu.ExudynError:
                now[f"{kind} '{name}'"] = float("nan")
    for name, h in handles.contacts.items():
        last = h.coupling.last
        if last is not None:
            now[f"contact '{name}'"] = max(_force_norm(last[1][0]), _force_norm(last[1][2]))
    if not now:
        return "no connectors or contacts"
    peaks = _recorded_peaks(handles, data or {})
    bad = sorted({k for k, v in list(now.items()) + list(peaks.items()) if not math.isfinite(v)})
    parts = [f"largest force at failure: {_largest(now) or 'none finite'}"]
    if peaks:
        parts.append(f"largest recorded: {_largest(peaks) or 'none finite'}")
    parts.append("non-finite force: " + (", ".join(bad) if bad else "none"))
    return "; ".join(parts)


def _first_line(exc: Exception) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _iteration_data(mbs):
    try:
        return mbs.sys["dynamicSolver"].it
    except (KeyError, AttributeError):
        return None


def run_dynamic(mbs, settings: exu.SimulationSettings, handles: Handles | None = None, *,
                max_halvings: int = 3, before_attempt=None) -> RunReport:
    """Solve ``mbs`` dynamically; on a numerical failure (Newton failure after Exudyn's own
    adaptive step reduction down to ``minimumStepSize``, or a NaN state) restart from the
    initial state with half the step, up to ``max_halvings`` times. Model and user-function
    errors (Exudyn's ModelError, e.g. a Python exception in a law) are not retried.

    Each attempt restarts at ``startTime`` (Exudyn resets the sensors), so a retry is a clean
    run at the finer step rather than a patched one. Raises :class:`SimulationFailed` after the
    last attempt, with the time the last attempt reached, the culprit (in the last attempt's
    state) and the sensor data of the attempt that got furthest.

    State kept outside Exudyn is put back before every retry: stateful contacts (the floor's
    anchors) by their ``reset``, anything else a run keeps (ramps, schedules) by
    ``before_attempt()``.
    """
    if not mbs.systemIsConsistent:
        if handles is None:
            mbs.Assemble()
        else:
            assemble_system(mbs, handles)
    attempts = []
    best = None  # (time reached, step, sensor data) of the attempt that got furthest
    current = settings
    for halving in range(max_halvings + 1):
        if halving:
            if handles is not None:
                reset_contacts(handles)
            if before_attempt is not None:
                before_attempt()
        step = settings_step(current)
        started = _time.perf_counter()
        error, retry = None, True
        try:
            if mbs.SolveDynamic(current, autoAssemble=False) is False:
                error = "SolveDynamic returned False"
        except exu.ModelError as exc:
            # A model or user-function error (a Python exception in a law, a bad item) fails
            # the same way at any step: report it now instead of retrying.
            error, retry = _first_line(exc), False
        except exu.ExudynError as exc:
            # Newton failure (SolverError) or a NaN state breaking the factorisation
            # (InternalError "matrix is not factorized"): a smaller step may avoid it.
            error = _first_line(exc)
        wall = _time.perf_counter() - started
        it = _iteration_data(mbs)
        reached = float(it.currentTime) if it is not None else float("nan")
        attempts.append((step, reached, error or "ok"))
        if error is None:
            data = sensor_data(mbs, handles) if handles is not None else _all_sensor_data(mbs)
            return RunReport(data, step, attempts, int(it.newtonStepsCount),
                             int(it.newtonJacobiCount), int(it.currentStepIndex), wall)
        data = sensor_data(mbs, handles) if handles is not None else _all_sensor_data(mbs)
        if best is None or reached > best[0]:
            counts = ((int(it.currentStepIndex), int(it.newtonStepsCount)) if it is not None
                      else (0, 0))
            best = (reached, step, data, counts)
        if not retry:
            break
        if halving < max_halvings:
            current = _with_step(current, 0.5)

    culprit = culprit_report(mbs, handles, data)
    # A finer retry can fail sooner than a coarser one (another trajectory): keep the data of
    # the attempt that got furthest, not merely of the last.
    furthest, furthest_step, data, (steps_taken, newton) = best
    last_recorded = max((float(d[-1, 0]) for d in data.values() if len(d)), default=float("nan"))
    tried = ", ".join(f"{s:.4g} s → t = {t:.6g} s" for s, t, _ in attempts)
    message = (f"dynamic simulation failed at t = {reached:.6g} s after {len(attempts)} "
               f"attempt(s) ({tried}): {attempts[-1][2]}; {culprit}; data kept from the "
               f"furthest attempt (step {furthest_step:.4g} s, t = {furthest:.6g} s, last "
               f"recorded t = {last_recorded:.6g} s)")
    raise SimulationFailed(message, time_reached=reached, attempts=attempts, culprit=culprit,
                           sensor_data=data, steps_taken=steps_taken, newton_iterations=newton)


def scenario_tolerances(solver) -> dict:
    """The :func:`solver_settings` keywords a scenario's ``solver:`` section sets (none for
    None)."""
    if solver is None:
        return {}
    return {"newton_rel_tol": solver.newton_rel_tol, "newton_abs_tol": solver.newton_abs_tol,
            "spectral_radius": solver.spectral_radius,
            "jacobian_update_per_step": solver.jacobian_update_per_step,
            "full_newton": solver.newton == "full"}


def scenario_retries(solver) -> dict:
    """The :func:`solve_keeping` keywords a scenario's ``solver:`` section sets (none for
    None)."""
    return {} if solver is None else {"max_halvings": solver.max_step_halvings}


@dataclass
class Outcome:
    """A run that may have failed: its sensor data (of the furthest attempt if it failed),
    whether it completed, the failure message ("ok"), steps, Newton iterations, wall [s] of all
    attempts, and a completed run's earlier attempts ((step [s], time reached [s]), failed)."""

    data: dict
    completed: bool
    message: str
    steps: int
    newton: int
    wall: float
    retried: tuple = ()
    step: float = float("nan")   # the step [s] of the attempt that completed

    def solver_line(self) -> str:
        """How the run was solved, for a summary: the step it completed at and where the
        attempts before it failed (a retry restarts from t = 0 at half the step)."""
        if not self.completed:
            return "did not complete (below)"
        if not self.retried:
            return "completed on its first attempt"
        before = ", ".join(f"h = {1000 * h:g} ms failed at t = {t:.3f} s" for h, t in self.retried)
        return (f"completed on attempt {len(self.retried) + 1}, at h = {1000 * self.step:g} ms "
                f"(each restarted from t = 0; {before})")


def solve_keeping(mbs, settings, handles, *, before_attempt=None, clock=None,
                  max_halvings: int = 3) -> Outcome:
    """:func:`run_dynamic`, a failure kept as data instead of raised (an experiment writes what
    it computed either way); ``clock`` (a :class:`ProgressTicks`) is started with the run."""
    started = _time.perf_counter()
    if clock is not None:
        clock.started = started
    try:
        report = run_dynamic(mbs, settings, handles, before_attempt=before_attempt,
                             max_halvings=max_halvings)
        return Outcome(report.sensor_data, True, "ok", report.steps_taken,
                       report.newton_iterations, _time.perf_counter() - started,
                       tuple((h, t) for h, t, _ in report.attempts[:-1]), report.step)
    except SimulationFailed as exc:
        # The steps and iterations of the attempt whose data is kept (the furthest).
        return Outcome(exc.sensor_data, False, str(exc), exc.steps_taken,
                       exc.newton_iterations, _time.perf_counter() - started)


class ProgressTicks:
    """Progress lines at tenths of a run's span, from its pre-step function: ``label`` t (in the
    record's time: solver time + ``clock0``), per cent and wall time since the run started."""

    def __init__(self, label: str, start: float, end: float, clock0: float, progress):
        self.label, self.start, self.span = label, float(start), float(end - start)
        self.clock0, self.progress = float(clock0), progress
        self.ticks = np.linspace(start, end, 11)[1:]
        self.next = 0
        self.started = _time.perf_counter()

    def reset(self) -> None:
        self.next = 0

    def __call__(self, t: float) -> None:
        if self.next < len(self.ticks) and t >= self.ticks[self.next] - 1e-12:
            self.progress(f"  {self.label} t = {t + self.clock0:.2f} s "
                          f"({100 * (t - self.start) / self.span:.0f} %), "
                          f"{_time.perf_counter() - self.started:.1f} s wall")
            self.next += 1
