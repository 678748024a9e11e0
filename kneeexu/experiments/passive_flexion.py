"""Passive flexion: settle the knee at full extension, then flex it 0 → max → 0.

The femur is fixed; the tibia's Grood–Suntay flexion is prescribed (its other five DOF and all
patellar and meniscal DOF are free); gravity on or off per scenario; the quadriceps lines pull
the patella with a constant tone whose direction follows it (:mod:`.knee_system`).

Flexion profile (:func:`flexion_profile`): held at 0 during ``settle_time``, then up and down
in two minimum-jerk halves (s = (t − settle)/cycle_time): angle, rate and acceleration are
continuous, so the start of the cycle gives the light patella and wedges no jolt (a raised
cosine would step the angular acceleration to 2π²θmax/T², 10 rad/s² for 120° in 2 s).
Peak rate 3.75·θmax/T (3.9 rad/s for 120° in 2 s), peak acceleration 23·θmax/T² (12 rad/s²).

Settling (before the flexion starts): gravity and tone ramp in, translational dampers to
ground hold the light bodies back and fade out by settle_time (see SETTLE_DAMPING); the run
starts from zero accelerations.

Recording: the builder's sensors (every record_period) and, from a pre-step hook at the same
times, the patellofemoral per-element pressure and force vectors.

Robustness: :func:`kneeexu.mbs.run_dynamic` retries Newton failures with halved steps (each
retry restarts at t = 0); if the run still fails, :func:`run` re-evaluates every contact at
the last converged and at the failed state, writes what it has (time series so far, the last
converged state, the message) into the run folder and re-raises :class:`SimulationFailed`
naming the time reached and the contact or connector with a non-finite or the largest force.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import exudyn as exu
import numpy as np

from ..mbs import RunReport, SimulationFailed, run_dynamic, solver_settings
from ..errors import InputError
from ..knee.model import KneeModel
from ..results import write_arrays
from .knee_system import TIBIA, ExternalLoad, KneeSystem, build_knee_system
from .laxity import tibiofemoral_knee
from .settle import RestStart, RestState


def minimum_jerk(x: float) -> float:
    """10x³ − 15x⁴ + 6x⁵ on [0, 1]: rises 0 → 1 with zero rate and acceleration at both ends."""
    x = min(max(x, 0.0), 1.0)
    return x * x * x * (10.0 + x * (6.0 * x - 15.0))


class FlexionProfile:
    """θ(t) [rad]: 0 while settling, 0 → max → 0 over cycle_time from ``start``, then 0; each
    half a minimum-jerk ramp, so angle, rate and acceleration are continuous. ``start`` [s] is
    settle_time unless a :class:`RestStart` moves it to when the knee came to rest."""

    def __init__(self, settle_time: float, cycle_time: float, max_flexion: float):
        self.start, self.cycle_time, self.max_flexion = settle_time, cycle_time, max_flexion

    def __call__(self, t: float) -> float:
        s = (t - self.start) / self.cycle_time
        if s <= 0.0 or s >= 1.0:
            return 0.0
        return self.max_flexion * minimum_jerk(2.0 * s if s <= 0.5 else 2.0 - 2.0 * s)


def flexion_profile(settle_time: float, cycle_time: float, max_flexion: float) -> FlexionProfile:
    """The scenario's 0 → max → 0 profile starting at settle_time (:class:`FlexionProfile`)."""
    return FlexionProfile(settle_time, cycle_time, max_flexion)


# Settling aids, active only before the flexion starts (a numerical device to reach the static
# start state, as the source's 10 s bushing equilibrium before its laxity runs):
# - gravity and quadriceps tone ramp in (smoothstep) over the first half of settle_time: the
#   18 g patella starts clear of the trochlea and a 30 N step would throw it at the femur;
# - a translational damper to ground on every moving body, SETTLE_DAMPING during the first
#   half, then faded out (smoothstep) to zero at settle_time. 1 N·s/mm keeps the patella's
#   free approach under the full tone below ~30 mm/s, so its 100 Hertz elements (each with up
#   to 5 N·s/mm damping) are met gently. Fading rather than switching it off avoids a kick:
#   it acts on absolute velocity and must be gone before the flexion starts.
SETTLE_DAMPING = 1.0  # N·s/mm


def _smoothstep(x: float) -> float:
    s = min(max(x, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def load_ramp(settle_time: float) -> Callable[[float], float] | None:
    """Fraction of gravity and quadriceps tone at t: smoothstep over settle_time / 2."""
    if settle_time <= 0:
        return None
    span = 0.5 * settle_time
    return lambda t: _smoothstep(t / span)


def settle_damping_at(t: float, settle_time: float, damping: float) -> float:
    """The settling dampers' coefficient [N·s/mm] at t: full, then faded out over the second
    half of settle_time; zero from settle_time on."""
    if settle_time <= 0:
        return 0.0
    half = 0.5 * settle_time
    return damping * (1.0 - _smoothstep((t - half) / half))


class LigamentRampHook:
    """Ramps the ligaments' start stretch out with the loads (:meth:`KneeSystem.set_ligament_slack`
    at 1 − load fraction): the bundles reach their own l0 when gravity and tone are full."""

    def __init__(self, ramp: Callable[[float], float]):
        self.ramp, self.current = ramp, None

    def __call__(self, system: KneeSystem, t: float) -> None:
        f = 1.0 - float(self.ramp(t))
        if f != self.current:
            system.set_ligament_slack(f)
            self.current = f


class SettleDampingHook:
    """Sets the settling dampers for the coming step (t = its end time; back on if a retry
    restarts the run)."""

    def __init__(self, settle_time: float, damping: float):
        self.settle_time, self.damping, self.current = settle_time, damping, None

    def __call__(self, system: KneeSystem, t: float) -> None:
        c = settle_damping_at(t, self.settle_time, self.damping)
        if c != self.current:
            system.set_settle_damping(c)
            self.current = c


def start_of_step(system: KneeSystem) -> float:
    """Time [s] of the state a pre-step function sees. Exudyn 1.13 passes the pre-step
    function the END time of the coming step while the coordinates are still those at its
    start (measured with a drifting mass point)."""
    return float(system.mbs.systemData.GetTime(exu.ConfigurationType.StartOfStep))


class ProgressHook:
    """Prints simulated time and wall time each time another ~10 % of the run is done."""

    def __init__(self, end_time: float, progress=print, fraction: float = 0.1):
        self.end_time, self.progress, self.fraction = end_time, progress, fraction
        self.reset()

    def reset(self):
        self.next = self.fraction
        self.started = time.perf_counter()
        self.last_t = -1.0

    def __call__(self, system: KneeSystem, t: float) -> None:
        start = start_of_step(system)
        if start == 0.0 and self.last_t > 0.0:  # run_dynamic restarted with a smaller step
            self.reset()
            self.progress("  restarting from t = 0 with a smaller step")
        self.last_t = start
        done = t / self.end_time
        if done + 1e-9 >= self.next:
            self.progress(f"  t = {t:.3f} s of {self.end_time:.3f} s ({100 * done:3.0f} %), "
                          f"wall {time.perf_counter() - self.started:.1f} s")
            while self.next <= done + 1e-9:
                self.next += self.fraction


class PressureHook:
    """Records the patellofemoral contact's per-element pressure [MPa] and force vectors [N]
    (global) at every ``period`` [s], from the converged state at the start of a step."""

    def __init__(self, pair: str, period: float):
        self.pair, self.period = pair, period
        self.furthest = ([], [], [])  # the record of the retried attempt that got furthest
        self.times, self.pressure, self.element_force = [], [], []
        self.reset()

    def reset(self):
        if self.times and (not self.furthest[0] or self.times[-1] > self.furthest[0][-1]):
            self.furthest = (self.times, self.pressure, self.element_force)
        self.times, self.pressure, self.element_force = [], [], []
        self.next = 0.0

    def longest(self) -> tuple[list, list, list]:
        """The current record, or that of an earlier attempt if it got further (a failed run
        keeps the data of its furthest attempt, as :func:`kneeexu.mbs.run_dynamic` does)."""
        if self.furthest[0] and (not self.times or self.furthest[0][-1] > self.times[-1]):
            return self.furthest
        return self.times, self.pressure, self.element_force

    def record(self, system: KneeSystem, t: float) -> None:
        res = system.contact_result(self.pair)
        self.times.append(t)
        self.pressure.append(np.array(res.pressure, float))
        self.element_force.append(np.array(res.point_force, float))

    def __call__(self, system: KneeSystem, t: float) -> None:
        t = start_of_step(system)  # the state Exudyn holds before solving the step
        if self.times and t < self.times[-1] - 1e-12:
            self.reset()  # a retry restarted the run
        if t + 1e-9 >= self.next:
            self.record(system, t)
            self.next = (round(t / self.period) + 1) * self.period


@dataclass
class FlexionRun:
    """A finished run: the system (state at the end), its report, the sensor data, the
    prescribed angle function and the patellar pressure record (times [s], pressure [MPa]
    (T, N), element forces [N] (T, N, 3), global)."""

    system: KneeSystem
    report: RunReport | None  # None for the partial run of a failure
    data: dict
    angle: Callable[[float], float]
    pressure: tuple | None
    settle_time: float
    end_time: float
    wall_time: float = 0.0
    map_angles: tuple = ()  # rad, where to draw the patellar pressure map
    rest: RestState | None = None  # how the settle ended (the scenario's own profile only)
    rest_criterion: tuple = ()  # (mm/s, rad/s); inf: none (the settle ended at settle_time)

    def rest_note(self) -> str | None:
        return None if self.rest is None else self.rest.note(self.rest_criterion)


def run(knee: KneeModel, scenario, *, progress=print, run_dir: Path | None = None,
        end_time: float | None = None, ligament_backend: str | None = None,
        contacts_enabled: bool = True, gravity: bool | None = None, loads=None,
        quadriceps: bool = True, contact_coupling: str = "batched",
        settle_damping: float = SETTLE_DAMPING, hooks=(), timers: bool = False,
        angle: Callable[[float], float] | None = None, external_loads=(),
        joint_damping=(0.0, 0.0)) -> FlexionRun:
    """Simulate ``scenario``'s passive flexion on ``knee``.

    end_time [s] cuts the run short (default settle_time + cycle_time); ligament_backend and
    gravity default to the scenario's. contact_coupling: the builder's ("batched": one
    compiled object with analytic Jacobian; "loads": user-function loads, timed per contact).
    hooks: extra ``hook(system, t)`` called before every step (t = the step's end time).
    timers: let Exudyn time its solver phases (``mbs.sys["dynamicSolver"].timer``).
    angle: the prescribed flexion θ(t) [rad] instead of the scenario's 0 → max → 0 profile
    (then ``end_time`` is required); external_loads: extra :class:`.knee_system.ExternalLoad`;
    joint_damping: a femur–tibia settling damper (:func:`.knee_system.add_joint_damper`), full
    from the start: the caller's hooks schedule it (``system.set_joint_damping``).
    On failure after the retries, writes the data so far, the last converged state and the
    message into ``run_dir`` (if given) and re-raises.
    """
    exp, sol = scenario.experiment, scenario.solver
    if exp.subsystem == "tibiofemoral":
        knee = tibiofemoral_knee(knee)
    rest = None
    if angle is None:
        angle = flexion_profile(exp.settle_time, exp.cycle_time, exp.max_flexion)
        t_end = end_time if end_time is not None else exp.settle_time + exp.cycle_time
        cut = t_end - exp.settle_time
        # Without a criterion the settle ends at settle_time; how fast the knee still moves
        # then is measured all the same.
        speeds, latest = (math.inf, math.inf), exp.settle_time
        if getattr(exp, "rest_speed", 0.0) > 0.0:
            if exp.max_settle_time < exp.settle_time:
                raise InputError("max_settle_time is shorter than settle_time",
                                 key="experiment.max_settle_time",
                                 expected=f"≥ settle_time = {exp.settle_time:g} s",
                                 got=exp.max_settle_time)
            if exp.rest_angular_speed <= 0.0:
                raise InputError("a settle that ends at rest needs both speeds",
                                 key="experiment.rest_angular_speed",
                                 expected="> 0 deg/s with rest_speed > 0")
            # The run stops itself once the cycle is over; end_time cuts it relative to
            # the start of the flexion.
            speeds, latest = (exp.rest_speed, exp.rest_angular_speed), exp.max_settle_time
            t_end = latest + cut
        rest = RestStart(angle, exp.settle_time, *speeds, latest, cut)
    elif end_time is None:
        raise InputError("a run with its own flexion function needs an end time",
                         key="end_time", expected="a time [s] > 0")
    else:
        t_end = end_time
    system = build_knee_system(
        knee, ligament_backend=ligament_backend or sol.ligament_backend,
        gravity=_gravity(exp) if gravity is None else gravity, flexion=angle,
        contacts_enabled=contacts_enabled, quadriceps=quadriceps, loads=loads,
        contact_coupling=contact_coupling, load_ramp=load_ramp(exp.settle_time),
        settle_damping=settle_damping if exp.settle_time > 0 else 0.0,
        external_loads=tuple(external_loads) + _tibial_force(exp),
        shank_rotation_stiffness=getattr(exp, "shank_rotation_stiffness", 0.0),
        joint_damping=joint_damping)
    pf = knee.patellofemoral_contact if contacts_enabled else None
    pressure = PressureHook(_pf_pair(system, pf), sol.record_period) if pf else None
    if system.settle_dampers:
        system.hooks.append(SettleDampingHook(exp.settle_time, settle_damping))
    if system.start_stretch and system.load_ramp is not None:
        system.hooks.append(LigamentRampHook(system.load_ramp))
    if rest is not None:
        system.hooks.append(rest)
    system.hooks.append(ProgressHook(t_end, progress))
    if pressure:
        system.hooks.append(pressure)
    system.hooks.extend(hooks)
    settings = solver_settings(t_end, sol.step, spectral_radius=sol.spectral_radius,
                               newton_rel_tol=sol.newton_rel_tol,
                               newton_abs_tol=sol.newton_abs_tol,
                               jacobian_update_per_step=sol.jacobian_update_per_step,
                               full_newton=sol.newton == "full",
                               record_period=sol.record_period)
    # Start from zero accelerations instead of solving for them: the gravity and tone loads
    # are set by the pre-step hooks, which run only after Exudyn's initial-acceleration
    # solve; on a retry that solve would see the loads the failed attempt left behind (full
    # tone on the 18 g patella: a 1600 m/s² start, measured to fail the retries at once).
    # The knee starts at rest with the ramped loads at zero, so zero is the right start.
    settings.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
    settings.show.computationTime = bool(timers)  # measured silently: verboseMode is 0
    progress(f"  simulating {t_end:.3f} s at h = {1e3 * sol.step:g} ms: "
             f"{len(knee.parts.bodies)} bodies, {len(knee.parts.ligaments)} ligaments, "
             f"{len(system.handles.contacts)} contact pairs")
    started = time.perf_counter()
    try:
        report = run_dynamic(system.mbs, settings, system.handles,
                             max_halvings=sol.max_step_halvings)
    except SimulationFailed as exc:
        exc.system = system  # for callers that inspect the failed system (benchmarks)
        if run_dir is None:
            raise
        partial = FlexionRun(system, None, exc.sensor_data, angle,
                             _pressure_arrays(system, pressure, None), _started(rest, exp),
                             t_end, time.perf_counter() - started,
                             tuple(exp.pressure_map_angles), *_rest(rest))
        diagnosis = contact_diagnosis(system)
        write_failure(Path(run_dir), partial, exc, diagnosis)
        failed = SimulationFailed(f"{exc}; {diagnosis}; data so far and the last converged "
                                  f"state are in {run_dir}", time_reached=exc.time_reached,
                                  attempts=exc.attempts, culprit=exc.culprit,
                                  sensor_data=exc.sensor_data, steps_taken=exc.steps_taken,
                                  newton_iterations=exc.newton_iterations)
        failed.system = system
        raise failed from exc
    wall = time.perf_counter() - started
    progress(f"  done: {report.steps_taken} steps in {wall:.1f} s wall "
             f"({1e3 * wall / max(report.steps_taken, 1):.2f} ms/step, "
             f"{report.newton_iterations / max(report.steps_taken, 1):.2f} Newton it/step)")
    if rest is not None:  # it may have stopped the run before t_end
        t_end = float(system.mbs.systemData.GetTime())
        if rest.state is not None:  # none if the run ended inside the settle
            progress("  " + rest.state.note(rest.criterion))
    return FlexionRun(system, report, report.sensor_data, angle,
                      _pressure_arrays(system, pressure, t_end), _started(rest, exp), t_end,
                      wall, tuple(exp.pressure_map_angles), *_rest(rest))


def _started(rest, exp) -> float:
    """When the flexion started: at rest, or settle_time."""
    return rest.state.time if rest is not None and rest.state is not None else exp.settle_time


def _rest(rest) -> tuple:
    return (None, ()) if rest is None else (rest.state, rest.criterion)


def _tibial_force(exp) -> tuple:
    """The scenario's constant tibial force as an external load (none if zero)."""
    force = getattr(exp, "tibial_force", (0.0, 0.0, 0.0))
    if len(force) != 3:
        raise InputError("experiment.tibial_force must have 3 components",
                         key="experiment.tibial_force", expected="[x, y, z] N (tibia frame)",
                         got=list(force))
    return (ExternalLoad.constant("tibial_force", TIBIA, force),) if any(force) else ()


def _gravity(exp):
    """True / False, or the scenario's gravity vector [mm/s², femur frame] where it gives one."""
    vector = getattr(exp, "gravity_vector", None)
    return exp.gravity if vector is None or not exp.gravity else vector


def _pressure_arrays(system, hook: PressureHook | None, t_end: float | None):
    """(times, pressure, element forces) recorded by ``hook``; with ``t_end`` the final
    converged state is added (the pre-step hook only sees the start of each step)."""
    if hook is None:
        return None
    if t_end is not None and (not hook.times or hook.times[-1] < t_end - 1e-9):
        hook.record(system, t_end)
    times, pressure, force = hook.longest() if t_end is None else (
        hook.times, hook.pressure, hook.element_force)
    return (np.asarray(times, float), np.asarray(pressure, float), np.asarray(force, float))


def _pf_pair(system: KneeSystem, contact_name: str) -> str:
    """The contact pair evaluated by the contact object ``contact_name``."""
    for name, h in system.handles.contacts.items():
        if h.spec.contact == contact_name:
            return name
    raise KeyError(f"no contact pair uses the patellofemoral contact '{contact_name}'")


def contact_diagnosis(system: KneeSystem, top: int = 3) -> str:
    """Every contact pair evaluated afresh at the last converged state and at the state the
    solver gave up in: which return non-finite forces, and which carry the largest."""
    rows, bad = [], []
    for name in system.handles.contacts:
        forces = []
        for conf in (exu.ConfigurationType.StartOfStep, exu.ConfigurationType.Current):
            try:
                f = float(np.linalg.norm(system.contact_result(name, conf).force_b))
            except (ValueError, FloatingPointError, exu.ExudynError):
                f = float("nan")
            forces.append(f)
        if not all(math.isfinite(f) for f in forces):
            bad.append(name)
        rows.append((name, *forces))
    finite = sorted((r for r in rows if math.isfinite(r[2])), key=lambda r: -r[2])[:top]
    largest = ", ".join(f"{n} {f1:.4g} N (last converged {f0:.4g} N)" for n, f0, f1 in finite)
    return (f"contacts re-evaluated: non-finite force in {', '.join(bad) or 'none'}; "
            f"largest at the failed state: {largest or 'none'}")


def write_failure(run_dir: Path, run: FlexionRun, exc: SimulationFailed,
                  diagnosis: str = "") -> None:
    """Into ``run_dir``: failure.txt (message, attempts), last_good_state.npz (the last
    converged state: its time, ODE2 coordinates and velocities, every moving body's pose) and
    the outputs and plots of the data recorded so far (as a finished run writes them)."""
    from .flexion_outputs import collect, write_outputs

    run_dir.mkdir(parents=True, exist_ok=True)
    system = run.system
    mbs = system.mbs
    start = exu.ConfigurationType.StartOfStep
    lines = [str(exc), diagnosis, "", "attempts (step [s], time reached [s], solver message):"]
    lines += [f"  {s:.6g}  {t:.6g}  {m}" for s, t, m in exc.attempts]
    (run_dir / "failure.txt").write_text("\n".join(lines) + "\n")
    arrays = {"time": ("s", np.array([float(mbs.systemData.GetTime(start))])),
              "ode2_coordinates": ("1", np.asarray(mbs.systemData.GetODE2Coordinates(start))),
              "ode2_velocities": ("1", np.asarray(mbs.systemData.GetODE2Coordinates_t(start)))}
    for name, h in system.handles.bodies.items():
        if h.fixed:
            continue
        arrays[f"{name}/position"] = ("mm", np.asarray(
            mbs.GetNodeOutput(h.node, exu.OutputVariableType.Position, start)))
        arrays[f"{name}/rotation"] = ("1", np.asarray(
            mbs.GetNodeOutput(h.node, exu.OutputVariableType.RotationMatrix, start)))
    write_arrays(run_dir / "last_good_state.npz", arrays)
    if run.data and min(len(v) for v in run.data.values()) > 0:
        write_outputs(run_dir, collect(run), f"{system.knee.name} (failed)")
