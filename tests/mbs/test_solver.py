"""Solver settings and the retrying dynamic run."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from kneeexu.mbs.solver import Outcome, solve_keeping
from kneeexu.mbs import (SimulationFailed, build, run_dynamic, settings_step,
                           solver_settings)
from kneeexu.errors import InputError, KneeexuError
from kneeexu.parts import Parts, LigamentSpec, MeshContactPairSpec, RigidBodySpec
from .sphere_plane import SpherePlaneContact


def test_solver_settings_follow_the_recipe():
    ss = solver_settings(1.2, 1e-3, spectral_radius=0.7, record_period=5e-3)
    ti = ss.timeIntegration
    assert ti.numberOfSteps == 1200 and settings_step(ss) == pytest.approx(1e-3)
    assert ti.generalizedAlpha.spectralRadius == pytest.approx(0.7)
    assert ti.newton.useModifiedNewton
    # Jacobian renewed after 4 unconverged iterations, not 9 (solver.py says why)
    assert ti.newton.maxModifiedNewtonIterations == 3
    assert not ti.newton.modifiedNewtonJacUpdatePerStep
    assert ti.newton.relativeTolerance == pytest.approx(1e-6)
    assert ti.computeLoadsJacobian == 2
    assert ti.adaptiveStep and ti.minimumStepSize == pytest.approx(1e-3 / 64)
    assert ss.linearSolver.solverType == exu.LinearSolverType.EigenSparse
    assert not ss.solution.file.write
    assert ss.solution.sensors.writePeriod == pytest.approx(5e-3)


def test_newton_jacobian_update_settings_pass_through():
    ss = solver_settings(1.0, 1e-3, max_modified_newton_iterations=8,
                         jacobian_update_per_step=True)
    newton = ss.timeIntegration.newton
    assert newton.maxModifiedNewtonIterations == 8 and newton.modifiedNewtonJacUpdatePerStep
    assert newton.useModifiedNewton


def test_full_newton_renews_the_jacobian_every_iteration_and_agrees_with_modified():
    ends, counts = {}, {}
    for full in (False, True):
        sc, mbs, h = _stiff_drop()
        run_dynamic(mbs, solver_settings(0.05, 1e-4, newton_rel_tol=1e-10, full_newton=full), h)
        it = mbs.sys["dynamicSolver"].it
        counts[full] = (it.newtonStepsCount, it.newtonJacobiCount)
        ends[full] = np.asarray(mbs.GetNodeOutput(h["tibia"].node, exu.OutputVariableType.Position))
    newton, jacobians = counts[True]
    assert jacobians == newton > 0
    assert counts[False][1] < counts[False][0]
    # The same trajectory to the Newton tolerance: the tibia's end position.
    assert np.abs(ends[True] - ends[False]).max() < 1e-6


def test_a_scenario_asks_for_full_newton(tmp_path):
    from kneeexu import scenario
    from kneeexu.mbs.solver import scenario_tolerances
    p = tmp_path / "s.yaml"
    p.write_text("name: s\nsolver: {newton: full}\n")
    tol = scenario_tolerances(scenario.load(p).solver)
    assert tol["full_newton"] is True
    assert not solver_settings(1.0, 1e-3, **tol).timeIntegration.newton.useModifiedNewton
    p.write_text("name: s\n")
    assert scenario_tolerances(scenario.load(p).solver)["full_newton"] is False


@pytest.mark.parametrize("kwargs", [dict(end_time=1.0, step=0.3), dict(end_time=0.0, step=1e-3),
                                    dict(end_time=1.0, step=1e-3, spectral_radius=1.5),
                                    dict(end_time=1.0, step=1e-3, loads_jacobian=3),
                                    dict(end_time=1.0, step=1e-3,
                                         max_modified_newton_iterations=-1),
                                    dict(end_time=1.0, step=1e-3,
                                         max_modified_newton_iterations=1.5)])
def test_bad_solver_settings_are_input_errors(kwargs):
    with pytest.raises(InputError):
        solver_settings(**kwargs)


def _stiff_drop(contacts=None):
    """1 kg thrown down at 0.5 m/s onto a just-taut 10⁷ N bundle: a violent, stiff impact;
    ``contacts`` (name → contact object) are paired femur–tibia."""
    contacts = contacts or {}
    parts = Parts(
        bodies=(RigidBodySpec("femur", 0.0, fixed=True, position=(0.0, 100.0, 0.0)),
                RigidBodySpec("tibia", 1e-3, inertia=np.eye(3) * 0.1, position=(0.0, 50.0, 0.0),
                              velocity=(0.0, -500.0, 0.0))),
        ligaments=(LigamentSpec("acl", "femur", (0, 0, 0), "tibia", (0, 0, 0),
                                stiffness=1e7, l0=50.0),),
        contact_pairs=tuple(MeshContactPairSpec(n, n, "femur", "tibia") for n in contacts))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    return sc, mbs, build(mbs, parts, contacts=contacts, assemble=not contacts)


def test_failure_with_huge_step_reports_time_culprit_and_partial_data():
    sc, mbs, h = _stiff_drop()
    # 50 ms steps may only shrink to 25 ms inside Exudyn, and no retry is allowed.
    settings = solver_settings(0.5, 0.05, min_step=0.025, record_period=0.025)
    with pytest.raises(SimulationFailed) as info:
        run_dynamic(mbs, settings, h, max_halvings=0)
    err = info.value
    assert isinstance(err, KneeexuError)
    assert 0.0 < err.time_reached < 0.5
    assert f"failed at t = {err.time_reached:.6g} s" in str(err)
    assert "ligament 'acl'" in err.culprit and "ligament 'acl'" in str(err)
    # The failed attempt's own steps and iterations, not zeros.
    assert err.steps_taken >= 1 and err.newton_iterations >= err.steps_taken
    assert len(err.attempts) == 1
    data = err.sensor_data
    t = data["tibia/position"][:, 0]
    assert len(t) >= 2 and t[-1] <= err.time_reached + 1e-12 and t[-1] < 0.5
    # Only converged states are recorded (Newton no longer accepts a blown-up iterate, see
    # ADAPT_INITIAL_RESIDUAL): the ligament was loaded on the way to the failure.
    assert data["acl/force"][:, 1].max() > 10.0


def test_retry_with_half_step_recovers():
    sc, mbs, h = _stiff_drop()
    settings = solver_settings(0.5, 0.05, min_step=0.025, record_period=0.025)
    report = run_dynamic(mbs, settings, h, max_halvings=4)
    steps = [a[0] for a in report.attempts]
    assert report.attempts[0][2] != "ok" and report.attempts[-1][2] == "ok"
    assert steps == pytest.approx([0.05 / 2 ** i for i in range(len(steps))])
    assert report.step == pytest.approx(steps[-1])
    # The successful attempt started from t = 0 again and reached the end.
    t = report.sensor_data["tibia/position"][:, 0]
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.5)


def test_a_failed_kept_run_counts_the_steps_of_the_attempt_whose_data_it_keeps():
    sc, mbs, h = _stiff_drop()
    run = solve_keeping(mbs, solver_settings(0.5, 0.05, min_step=0.025, record_period=0.025),
                        h, max_halvings=0)
    assert not run.completed and run.steps >= 1 and run.newton >= run.steps


def test_a_kept_run_says_which_attempt_completed_and_where_the_others_failed():
    sc, mbs, h = _stiff_drop()
    settings = solver_settings(0.5, 0.025, min_step=0.0125, record_period=0.025)
    run = solve_keeping(mbs, settings, h)
    assert run.completed and run.message == "ok"
    assert run.retried and [s for s, _ in run.retried] == pytest.approx(
        [0.025 / 2 ** i for i in range(len(run.retried))])
    line = run.solver_line()
    assert line.startswith(f"completed on attempt {len(run.retried) + 1}, at h = ")
    assert f"h = 25 ms failed at t = {run.retried[0][1]:.3f} s" in line
    assert Outcome({}, True, "ok", 1, 1, 0.0).solver_line() == "completed on its first attempt"


class BrittleContact(SpherePlaneContact):
    """Returns NaN forces once the sphere penetrates more than 0.01 mm: a kernel blowing up."""

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        r = super().evaluate(pose_a, pose_b, vel_a, vel_b, want_jacobian)
        if r.penetration > 0.01:
            for k in ("force_a", "torque_a", "force_b", "torque_b"):
                setattr(r, k, np.full(3, np.nan))
        return r


def test_non_finite_contact_force_is_named_after_all_retries():
    parts = Parts(
        bodies=(RigidBodySpec("ground", 0.0, fixed=True),
                RigidBodySpec("ball", 1e-3, inertia=np.eye(3) * 0.04, position=(0.0, 12.0, 0.0))),
        contact_pairs=(MeshContactPairSpec("floor", "brittle", "ground", "ball"),))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts={"brittle": BrittleContact((0, 0, 0), (0, 1, 0),
                                                              (0, 0, 0), 10.0)})
    with pytest.raises(SimulationFailed) as info:
        run_dynamic(mbs, solver_settings(0.2, 2e-3, min_step=5e-4), h, max_halvings=1)
    err = info.value
    assert [a[0] for a in err.attempts] == pytest.approx([2e-3, 1e-3])
    # Falls 2 mm under gravity before touching: t ≈ √(2·2/9810) ≈ 0.020 s.
    assert 0.015 < err.time_reached < 0.03
    assert "non-finite force: contact 'floor'" in str(err)
    assert len(err.sensor_data["ball/position"]) > 5
    # The data are those of the attempt that got furthest (recorded every 2 ms at most).
    furthest = max(r for _, r, _ in err.attempts)
    assert err.sensor_data["ball/position"][-1, 0] >= furthest - 2e-3 - 1e-12
    assert "data kept from the furthest attempt" in str(err)


def test_run_dynamic_assembles_and_finalizes_a_modified_system():
    """Items added after build(): run_dynamic must re-run Assemble *and* finalize, otherwise
    the symbolic law would be missing or the load dependencies dropped."""
    parts = Parts(
        bodies=(RigidBodySpec("femur", 0.0, fixed=True, position=(0.0, 100.0, 0.0)),
                RigidBodySpec("tibia", 1e-3, inertia=np.eye(3) * 0.1, position=(0.0, 49.0, 0.0))),
        ligaments=(LigamentSpec("acl", "femur", (0, 0, 0), "tibia", (0, 0, 0),
                                stiffness=2000.0, l0=50.0),))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts)
    mbs.AddSensor(exu.itemInterface.SensorBody(bodyNumber=h["tibia"].body, storeInternal=True,
                                               writeToFile=False,
                                               outputVariableType=exu.OutputVariableType.Position))
    assert not mbs.systemIsConsistent
    data = run_dynamic(mbs, solver_settings(2.0, 1e-3), h).sensor_data
    assert data["acl/force"][-1, 1] == pytest.approx(9.81, rel=1e-3)


class FaultyContact(SpherePlaneContact):
    """A contact whose code raises on first touch: a bug, not a stiff state."""

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        r = super().evaluate(pose_a, pose_b, vel_a, vel_b, want_jacobian)
        if r.penetration > 0.0:
            raise ValueError("kernel bug: negative area")
        return r


def test_python_error_in_a_user_function_is_not_retried():
    parts = Parts(
        bodies=(RigidBodySpec("ground", 0.0, fixed=True),
                RigidBodySpec("ball", 1e-3, inertia=np.eye(3) * 0.04, position=(0.0, 10.5, 0.0))),
        contact_pairs=(MeshContactPairSpec("floor", "faulty", "ground", "ball"),))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts={"faulty": FaultyContact((0, 0, 0), (0, 1, 0),
                                                            (0, 0, 0), 10.0)})
    with pytest.raises(SimulationFailed) as info:
        run_dynamic(mbs, solver_settings(0.1, 1e-3), h, max_halvings=3)
    assert len(info.value.attempts) == 1
    assert "USER FUNCTION" in str(info.value)
    assert 0.005 < info.value.time_reached < 0.02  # it fell 0.5 mm before touching


class StatefulContact(SpherePlaneContact):
    """A contact keeping state between steps (as the floor's anchors): it counts its commits
    and its resets."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.commits, self.resets = 0, 0

    def commit(self, pose_b, vel_b):
        self.commits += 1

    def reset(self):
        self.commits, self.resets = 0, self.resets + 1


def test_a_retry_puts_back_the_state_kept_outside_exudyn():
    from kneeexu.mbs.contact_loads import commit_contacts

    # Far apart: the contact never touches, it only keeps its state.
    contact = StatefulContact((0.0, -1000.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), 1.0)
    sc, mbs, h = _stiff_drop({"far": contact})
    schedule = {"restarts": 0}
    mbs.SetPreStepUserFunction(lambda mbs, t: commit_contacts(mbs, h) or True)
    settings = solver_settings(0.5, 0.05, min_step=0.025, record_period=0.025)
    report = run_dynamic(mbs, settings, h, max_halvings=4,
                         before_attempt=lambda: schedule.__setitem__(
                             "restarts", schedule["restarts"] + 1))
    retries = len(report.attempts) - 1
    assert retries >= 1 and report.attempts[-1][2] == "ok"
    assert contact.resets == retries and schedule["restarts"] == retries
    # The commits counted since the last reset are those of the successful attempt alone.
    assert contact.commits == pytest.approx(report.steps_taken, abs=2)


def test_a_kept_run_retries_no_more_than_it_is_allowed():
    sc, mbs, h = _stiff_drop()
    settings = solver_settings(0.5, 0.025, min_step=0.0125, record_period=0.025)
    run = solve_keeping(mbs, settings, h, max_halvings=0)
    assert not run.completed and "after 1 attempt(s)" in run.message
