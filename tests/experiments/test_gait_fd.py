"""Forward dynamics of the walk after the IK: the whole body's momentum balances the floor,
the stabiliser and gravity (so the predicted ground force is the force the body felt), the
joints follow the IK, an anatomical knee (muscle-driven in the source) is refused clearly, and a
walk past the fall limit stops where it fell."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from kneeexu import scenario
from kneeexu.errors import InputError
from kneeexu.body.inverse_dynamics import PointLoad, generalised_forces
from kneeexu.body.parts import body_parts
from kneeexu.experiments import gait_fd
from kneeexu.experiments.gait_feedforward import body_motions, owners
from kneeexu.mbs import DEFAULT_GRAVITY
from kneeexu.experiments.gait_fall import turned
from kneeexu.experiments.gait_ik_study import run_ik_study
from kneeexu.paths import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "gait_normal.yaml"   # hinge right knee, muscles


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    sc = scenario.load(SCENARIO, overrides={"experiment": {"walk": {"cycles": 0.3}}})
    ik = run_ik_study(sc, SCENARIO, tmp_path_factory.mktemp("ik"), progress=lambda s: None)
    fd = gait_fd.run(ik.model, ik.result, sc.experiment.fd, progress=lambda s: None)
    return sc, ik, fd


def _momentum(model, data):
    """Total linear momentum [t·mm/s] of the body's segments over the record (K, 3)."""
    p = 0.0
    for name, seg in model.segments.items():
        if f"{name}/velocity" not in data:
            continue
        r = data[f"{name}/rotation"][:, 1:].reshape(-1, 3, 3)
        v = data[f"{name}/velocity"][:, 1:]
        w = data[f"{name}/angular_velocity"][:, 1:]
        c = np.einsum("kij,j->ki", r, np.asarray(seg.com))
        p = p + seg.mass * (v + np.cross(w, c))
    return p


def test_the_bodys_momentum_balances_floor_stabiliser_and_gravity(walk):
    sc, ik, fd = walk
    assert fd.completed, fd.message
    assert all(np.all(np.isfinite(f)) for f in fd.feet.values())
    t = fd.time
    mass = sum(s.mass for s in ik.model.segments.values())
    # Every skin, dummy and talus body is a segment of the model, or a dummy of the builder.
    floor = sum(fd.feet.values())
    net = floor + fd.stabiliser_force + np.array([0.0, -9810.0, 0.0]) * mass
    p = _momentum(ik.model, fd.sensor_data)
    impulse = np.concatenate([[np.zeros(3)], np.cumsum(0.5 * (net[1:] + net[:-1])
                                                          * np.diff(t)[:, None], axis=0)])
    # Records at 100 Hz against forces that change within milliseconds: measured 1 % of the
    # body-weight impulse over the run; without the stabiliser's loads, 37 % (x) and 10 % (y).
    scale = mass * 9810.0 * (t[-1] - t[0])
    err = np.abs((p - p[0]) - impulse).max(axis=0)
    assert err[1] < 0.03 * scale and err[0] < 0.03 * scale
    # The stabiliser is free vertically: only the feet hold the body up.
    assert np.abs(fd.stabiliser_force[t > t[0] + sc.experiment.fd.settle, 1]).max() < 1e-6


def test_the_joints_follow_the_ik_within_the_pid_bound(walk):
    sc, ik, fd = walk
    # The source's gains (30 N·m/deg): a joint carrying tens of N·m lags by a few degrees;
    # the right leg's joints follow its muscles (their lengths the IK's).
    for name in ("knee_r", "ankle_r", "knee_l_flexion", "ankle_l"):
        d = np.degrees(fd.coordinates[name] - np.interp(fd.time, ik.result.time,
                                                         ik.result.coordinates[name]))
        assert np.sqrt(np.mean(d ** 2)) < 5.0, name


def test_the_right_leg_is_driven_by_muscles_that_only_pull(walk):
    sc, ik, fd = walk
    assert sc.experiment.fd.right_leg == "muscles"
    assert len(fd.muscle_forces) == 44
    f_max = {m.name: m.max_force for m in ik.model.muscles}
    for name, f in fd.muscle_forces.items():
        assert f.min() >= 0.0 and f.max() <= f_max[name], name
    assert max(f.max() for f in fd.muscle_forces.values()) > 100.0   # they do work


def test_an_anatomical_knee_needs_the_muscles_and_its_model(walk):
    sc, ik, fd = walk
    joints = tuple(dataclasses.replace(j, kind="knee") if j.name == "knee_r" else j
                   for j in ik.model.joints)
    model = dataclasses.replace(ik.model, joints=joints)
    torques = dataclasses.replace(sc.experiment.fd, right_leg="torques")
    with pytest.raises(InputError, match="muscles"):
        gait_fd.run(model, ik.result, torques)
    with pytest.raises(InputError, match="knee model"):
        gait_fd.run(model, ik.result, sc.experiment.fd)


def test_a_body_without_muscles_walks_torque_driven_and_says_so(walk):
    """A fresh install without the shared data gives the anthropometric body no muscle paths:
    the main command still runs, its right leg on the joint PIDs, and the notes say why."""
    sc, ik, fd = walk
    bare = dataclasses.replace(ik.model, muscles=())
    res = gait_fd.run(bare, ik.result, sc.experiment.fd, progress=lambda s: None)
    assert res.completed and not res.muscle_forces
    assert any("no muscles" in n for n in res.notes)


def test_a_timed_run_splits_its_solve_by_phase(walk):
    sc, ik, _ = walk
    res = gait_fd.run(ik.model, ik.result, sc.experiment.fd, progress=lambda s: None,
                      timers=True)
    split = res.timers
    assert set(split) == {"contacts", "other model", "linear solver", "python hooks", "total"}
    assert all(v >= 0.0 for v in split.values())
    # The floor is a batched contact: its callbacks took time, inside Exudyn's own total,
    # and the phases add up to no more than that total.
    assert split["contacts"] > 0.0
    parts = sum(v for k, v in split.items() if k != "total")
    assert parts <= split["total"] * 1.05 and split["total"] <= res.wall


def test_a_muscles_strength_scales_its_cap_and_a_wrong_one_is_said(walk):
    sc, ik, fd = walk
    f_max = {m.name: m.max_force for m in ik.model.muscles}
    # The muscle nearest its maximum, made weak enough that the cap must hold it.
    name = max(fd.muscle_forces, key=lambda n: fd.muscle_forces[n].max() / f_max[n])
    factor = 0.5 * fd.muscle_forces[name].max() / f_max[name]
    cfg = sc.experiment.fd
    weaker = dataclasses.replace(cfg, muscles=dataclasses.replace(
        cfg.muscles, strength={name: factor}))
    res = gait_fd.run(ik.model, ik.result, weaker, progress=lambda s: None)
    assert res.completed, res.message
    cap = factor * f_max[name]
    assert 0.99 * cap <= res.muscle_forces[name].max() <= cap * (1.0 + 1e-9)
    for strength, match in (({"nope_r": 2.0}, "no driven muscle nope_r for a strength"),
                            ({name: 0.0}, "factor on its maximum force")):
        bad = dataclasses.replace(cfg, muscles=dataclasses.replace(cfg.muscles,
                                                                   strength=strength))
        with pytest.raises(InputError, match=match):
            gait_fd.run(ik.model, ik.result, bad)


def test_a_body_past_the_fall_limit_stops_there_and_says_where_it_began(walk):
    sc, ik, fd = walk
    cfg = sc.experiment.fd
    # The shipped walk's pelvis stays within the limit; the same walk with a limit of a tenth
    # of its largest turn from the IK after the settle must stop at the first frame past it.
    rot = fd.sensor_data[f"{ik.model.root}/rotation"][:, 1:].reshape(-1, 3, 3)
    ref = Slerp(ik.result.time, Rotation.from_matrix(ik.result.pelvis_rotation))
    err = turned(ref(fd.time).as_matrix(), rot)
    after = fd.time > fd.time[0] + cfg.settle
    assert fd.completed and err[after].max() < cfg.fall.pelvis_angle
    limit = 0.1 * err[after].max()
    tight = dataclasses.replace(cfg, fall=dataclasses.replace(cfg.fall, pelvis_angle=limit))
    res = gait_fd.run(ik.model, ik.result, tight, progress=lambda s: None)
    assert not res.completed and res.message.startswith("the body fell at t = ")
    t_fell = float(res.message.split("t = ")[1].split(" s")[0])
    assert fd.fell_at is None and res.fell_at == pytest.approx(t_fell, abs=5e-4)
    first = fd.time[after][np.argmax(err[after] > limit)]
    # The same trajectory up to the fall (a stop changes nothing before it), stopped within
    # one record period of the first recorded frame past the limit.
    assert abs(t_fell - first) <= 1.0 / cfg.record_rate + 1e-9
    assert res.time[-1] <= t_fell + 1e-9
    assert np.allclose(res.coordinates["hip_r_flexion"],
                       np.interp(res.time, fd.time, fd.coordinates["hip_r_flexion"]), atol=1e-6)
    assert "furthest from the IK:" in res.message and res.solver_line.startswith("stopped")


def test_inverse_dynamics_of_the_walk_gives_back_the_torques_that_drove_it(walk):
    """The forward dynamics knows every force: its motion and its own floor forces, put through
    the inverse dynamics, give back each torque-driven joint's spring, damper and actuator
    torque (the left leg and the trunk; the right leg's muscles are not joint torques)."""
    sc, ik, fd = walk
    data = fd.sensor_data
    parts = body_parts(ik.model, floor=True).parts
    loads = [PointLoad(key.split(":")[0], data[key][:, 1:],
                       data[key.split(":")[0] + "/position"][:, 1:],
                       data[key.replace("force_b", "torque_b")][:, 1:])
             for key in data if key.endswith(":floor/force_b")]
    t = data["pelvis/position"][:, 0]
    tau, _ = generalised_forces(ik.model, body_motions(parts, SimpleNamespace(sensor_data=data)),
                                owners(ik.model, parts, []), fd.coordinates, loads,
                                rate=1.0 / float(np.median(np.diff(t))), cutoff=40.0,
                                gravity=DEFAULT_GRAVITY)
    inner = (t > t[0] + sc.experiment.fd.settle) & (t < t[-1] - 0.05)
    # Measured: 2.6-5 % RMS of each torque (the filter's; 0.33 s of record at 100 Hz).
    for name in ("hip_l_flexion", "hip_l_adduction", "knee_l_flexion", "ankle_l",
                 "lumbar_flexion"):
        applied = -data[f"{name}/torque"][:, 1]
        scale = np.sqrt(np.mean(applied[inner] ** 2))
        err = np.sqrt(np.mean((tau[name] - applied)[inner] ** 2))
        assert scale > 1e3, name          # more than 1 N·m to check
        assert err < 0.1 * scale, (name, err, scale)
