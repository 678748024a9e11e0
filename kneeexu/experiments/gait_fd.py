"""Forward dynamics of gait after the marker-driven IK (the source's second half): the markers
let go, every revolute is driven by the joint PID towards the angles the IK recorded
(:mod:`kneeexu.mbs.joint_pid`), the pelvis rides on the stabiliser along its recorded path but
free vertically (:mod:`kneeexu.mbs.stabiliser`), and the body stands on its own feet: the floor
contact predicts the ground reaction force, the plates are never applied.

The run starts in the IK's own state at its first recorded frame (every body's pose and
velocity, from the IK's sensors, the anatomical knee's bodies included: the IK settled it), so
joints, skin, knee and floor start consistent; the first
``settle`` seconds, where the feet take over the weight the marker bushings carried, are left
out of the ground-force figures.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from ..body.knee_part import attach_knee, on_knee_patella
from ..body.parts import body_parts, posed
from ..errors import InputError
from ..knee.mirror import mirrored_name
from ..mbs import DEFAULT_GRAVITY, assemble_system, build, solver_settings
from ..mbs.contact_batch import BatchedPair
from ..mbs.contact_loads import commit_contacts
from ..mbs.follower import add_follower_forces, update_follower_forces
from ..mbs.joint_pid import joint_pids, update_joint_pids
from ..mbs.muscle_pid import add_muscles, attach_muscle_laws, muscle_forces, update_muscles
from ..mbs.solver import (ProgressTicks, scenario_retries, scenario_tolerances,
                          solve_keeping)
from ..mbs.stabiliser import add_stabiliser, follow_stabiliser, stabiliser_loads
from .gait_fall import FallWatch, fall_onset
from .gait_feedforward import feedforward
from .gait_ik import knee_coordinate, knee_kinematics
from .gait_outputs import foot_forces
from .knee_system import quadriceps_forces


@dataclass
class FDResult:
    """time (K,) [s]; coordinates name → (K,) [rad] (forward dynamics); feet side → (K, 3) [N]
    floor force per foot; stabiliser force (K, 3) [N] and torque (K, 3) [N·mm] on the pelvis;
    the solver report or failure."""

    time: np.ndarray
    coordinates: dict
    feet: dict
    stabiliser_force: np.ndarray
    stabiliser_torque: np.ndarray
    completed: bool
    message: str
    wall: float
    steps: int = 0
    newton_iterations: int = 0
    notes: list[str] = field(default_factory=list)
    knee: dict = field(default_factory=dict)   # knee body → Grood–Suntay coordinates
    muscle_forces: dict = field(default_factory=dict)   # muscle → (K,) [N]
    sensor_data: dict = field(default_factory=dict, repr=False)
    # The attached anatomical knees: (the knee's model as attached, its names' suffix).
    knee_models: tuple = ()
    solver_line: str = ""   # how it was solved (attempts), for the summary
    timers: dict = field(default_factory=dict)   # seconds by solver phase (run(timers=True))
    fell_at: float | None = None   # [s] where the body fell (experiment.fd.fall), if it did
    feedforward: object = None   # the controllers' feed-forward (gait_feedforward), if any


def start_state(ik, bodies) -> tuple[dict, dict]:
    """Every body's pose and velocity at the IK's first recorded frame (its sensors)."""
    poses, vel = {}, {}
    for name in bodies:
        key = f"{name}/position"
        if key not in ik.sensor_data:
            continue
        d = ik.sensor_data
        # Re-orthonormalised: a rotation from Euler parameters that drifted off unit length
        # by ~1e-9 is not a rotation to the part's check.
        r = Rotation.from_matrix(d[f"{name}/rotation"][0, 1:].reshape(3, 3)).as_matrix()
        poses[name] = (r, d[key][0, 1:])
        vel[name] = (tuple(d[f"{name}/velocity"][0, 1:]),
                     tuple(d[f"{name}/angular_velocity"][0, 1:]))
    return poses, vel


def run(model, ik, cfg, *, knee=None, solver=None, progress=print,
        timers: bool = False, compiled_muscles: bool = True, measured=None) -> FDResult:
    """Forward dynamics of ``model`` tracking the IK result ``ik`` under ``cfg`` (the
    scenario's ``experiment.fd``); ``knee``: the right knee's model when the body has the
    anatomical knee (attached as in the IK, its quadriceps tone on), ``solver``: the
    scenario's solver section; ``timers``: let Exudyn time its solver phases and keep them with
    the batched contacts' own time (:func:`solver_split`); ``compiled_muscles`` False keeps the
    muscles' Python piece law (the same law, slower: the benchmark's reference); ``measured``:
    the plates per foot (:class:`kneeexu.io.grf.FootLoads`), which only an inverse-dynamics
    feed-forward reads. A failed run returns what it computed (completed False)."""
    knees = [j for j in model.joints if j.kind == "knee"]
    by_muscles = cfg.right_leg == "muscles"
    if knees and not by_muscles:
        raise InputError(f"{', '.join(j.name for j in knees)} is the anatomical knee, which has "
                         "no revolute for a torque: only the right leg's muscles can drive it",
                         key="experiment.fd.right_leg", expected="muscles", got=cfg.right_leg)
    if knees and knee is None:
        raise InputError("the body's anatomical knee needs its knee model (describe_knee)",
                         key="body.knees")
    if not ik.completed:
        raise InputError("forward dynamics needs a completed IK to track", key="experiment",
                         got=ik.message)
    bp = body_parts(model, floor=True)
    attached = []
    for joint in knees:   # the knee part as in the IK; its state comes from the IK's sensors
        att = attach_knee(bp, model, knee, "l" if joint.name.endswith("_l") else "r")
        bp = att.body
        attached.append((att, *knee_coordinate(model, joint, att)))
    poses, vel = start_state(ik, [b.name for b in bp.parts.bodies])
    parts = posed(bp.parts, poses, vel)
    mbs = exu.SystemContainer().AddSystem()
    handles = build(mbs, parts, contacts=bp.contacts, gravity=DEFAULT_GRAVITY, assemble=False,
                    contact_coupling="batched",
                    ligament_backend=solver.ligament_backend if solver else "symbolic")
    quads = [f for att, _, _ in attached for f in add_follower_forces(
        mbs, quadriceps_forces(att.knee, handles, att.suffix))]
    clock0 = float(ik.time[0])
    t = ik.time - clock0   # the solver's clock starts at 0
    names = [n for joint in bp.revolutes.values() for n in joint]
    free = set()   # the muscle-driven joints' revolutes: only their passive springs
    ahead = None
    muscles = []
    notes = []
    paths = [m for m in on_knee_patella(model.muscles, model, *(att for att, _, _ in attached))
             if m.name in ik.muscle_lengths
             and all(s in handles for s in m.segments)] if by_muscles else []
    if by_muscles and not paths:
        # A body without muscle paths (the anthropometric body takes lenhart2015's from the
        # shared data): a hinge or spherical knee can still walk torque-driven; say so.
        if knees:
            raise InputError("the anatomical knee needs the right leg's muscles, and the body "
                             "has none with an IK length", key="body.muscles",
                             expected="lenhart2015 (needs the shared data)")
        notes.append("the body has no muscles (lenhart2015.osim, in the shared data, is "
                     "absent): the right leg is torque-driven like the rest")
    if paths:
        free = {n for j, revs in bp.revolutes.items() if j in cfg.muscle_joints for n in revs}
        g = cfg.muscles

        def gains(m):
            p = m.max_force / g.full_force_error
            return p, p / g.integral_time, p * g.derivative_time

        for key, names_given in (("tone", g.tone), ("strength", g.strength)):
            unknown = sorted(set(names_given) - {m.name for m in paths})
            if unknown:
                raise InputError(f"no driven muscle {', '.join(unknown)} for a {key}",
                                 key=f"experiment.fd.muscles.{key}",
                                 expected="some of " + ", ".join(m.name for m in paths))
        weak = {k: v for k, v in g.strength.items() if not v > 0.0}
        if weak:
            raise InputError("a muscle's strength is a factor on its maximum force",
                             key="experiment.fd.muscles.strength", expected="factor > 0",
                             got=weak)
        paths = [dataclasses.replace(m, max_force=m.max_force * g.strength[m.name])
                 if m.name in g.strength else m for m in paths]
        ahead = _feedforward(model, bp, attached, ik, measured, cfg, handles, names, paths,
                             free)
        bad = {k: v for k, v in g.tone.items() if not 0.0 <= v <= 1.0}
        if bad:
            raise InputError("a muscle's tone is a share of its maximum force",
                             key="experiment.fd.muscles.tone", expected="0 ≤ share ≤ 1",
                             got=bad)
        muscles = add_muscles(mbs, paths, handles, t, ik.muscle_lengths, gains=gains,
                              tone={m.name: g.tone[m.name] * m.max_force
                                    for m in paths if m.name in g.tone},
                              feedforward=ahead.forces
                              if ahead and "muscles" in cfg.feedforward.to else None)
        notes.append(f"{len(muscles)} muscles drive {', '.join(sorted(cfg.muscle_joints))}")
    if not paths:
        ahead = _feedforward(model, bp, attached, ik, measured, cfg, handles, names, [], free)
    if ahead is not None:
        notes += ahead.lines(sum(s.mass for s in model.segments.values()))
    pids = joint_pids({n: handles[n] for n in names if n not in free},
                      (cfg.joints.p, cfg.joints.i, cfg.joints.d), t,
                      {n: ik.coordinates[n] for n in names if n not in free},
                      feedforward=ahead.torques
                      if ahead and "joints" in cfg.feedforward.to else None)
    st = cfg.stabiliser
    stab = add_stabiliser(mbs, handles[model.root], t, ik.pelvis_rotation, ik.pelvis_position,
                          stiffness=st.stiffness, damping=st.damping,
                          rotational_stiffness=st.rotational_stiffness,
                          rotational_damping=st.rotational_damping)
    if ahead is not None and "stabiliser" in cfg.feedforward.to:
        stab.feedforward = CubicSpline(t, np.column_stack(
            [ahead.residual_force, ahead.residual_moment]) * ahead.residual_weight[:, None],
            axis=0)   # set on the stabiliser by restart(), before every attempt
    assemble_system(mbs, handles)
    if compiled_muscles:
        attach_muscle_laws(mbs, muscles)
    span = float(t[-1])
    clock = ProgressTicks("FD", 0.0, span, clock0, progress)

    def vertical(tt):
        # The stabiliser holds the pelvis vertically too while the feet take over the weight
        # the marker bushings carried, and lets go smoothly over the settle time.
        if cfg.settle <= 0:
            return 0.0
        u = float(np.clip(tt / cfg.settle, 0.0, 1.0))
        return 1.0 - u * u * (3.0 - 2.0 * u)

    watch = FallWatch(handles[model.root], stab, cfg.fall)

    def restart():
        watch.reset()
        for c in pids + muscles:
            c.reset(0.0)
        update_joint_pids(mbs, pids, 0.0)
        update_muscles(mbs, muscles, 0.0)
        update_follower_forces(mbs, quads)
        follow_stabiliser(mbs, stab, 0.0, vertical(0.0))
        clock.reset()

    restart()

    forces = []   # muscle forces at each step's start

    def pre_step(mbs, tt):
        update_joint_pids(mbs, pids, tt)
        update_muscles(mbs, muscles, tt)
        update_follower_forces(mbs, quads)
        if muscles:
            forces.append((tt, muscle_forces(muscles, tt)))
        follow_stabiliser(mbs, stab, tt, vertical(tt))
        commit_contacts(mbs, handles)
        clock(tt)
        # Past the settle (the stabiliser holds the pelvis up while the feet take over), a
        # body that has fallen stops the run: what follows would not be a walk.
        return not (watch.on and tt > cfg.settle and watch(mbs, tt))

    mbs.SetPreStepUserFunction(pre_step)
    n = max(1, int(round(span / cfg.step)))
    tol = scenario_tolerances(solver)
    settings = solver_settings(span, span / n, record_period=1.0 / cfg.record_rate, **tol)
    settings.show.computationTime = bool(timers)  # measured silently: verboseMode is 0
    run = solve_keeping(mbs, settings, handles, before_attempt=restart, clock=clock,
                        **scenario_retries(solver))
    split = solver_split(mbs, handles) if timers else {}
    data = run.data
    root = model.root
    tk0 = data[f"{root}/position"][:, 0]
    force, torque = stabiliser_loads(
        stab, tk0, data[f"{root}/rotation"][:, 1:].reshape(-1, 3, 3),
        data[f"{root}/position"][:, 1:], data[f"{root}/velocity"][:, 1:],
        data[f"{root}/angular_velocity"][:, 1:], [vertical(x) for x in tk0])
    data = {k: _shifted(v, clock0) for k, v in data.items()}
    tk = data[f"{root}/position"][:, 0]
    coords = {n: data[f"{n}/angle"][:, 1] for n in names}
    feet = foot_forces(data)
    kinematics = {}
    for att, coordinate, sign in attached:
        kin = knee_kinematics(knee, data, att.suffix)
        kinematics |= {mirrored_name(body, att.suffix): v for body, v in kin.items()}
        coords[coordinate] = sign * kin["tibia"]["flexion"]
    completed, message, fell_at = run.completed, run.message, None
    if run.completed and watch.fell is not None:
        tf, why = watch.fell
        completed, fell_at = False, tf + clock0
        onset = fall_onset(tk, data[f"{root}/rotation"][:, 1:].reshape(-1, 3, 3), ik, coords,
                           kinematics, feet, tf + clock0, limit=cfg.fall.pelvis_angle)
        message = (f"the body fell at t = {tf + clock0:.3f} s: {why}; the run stopped there "
                   f"and keeps what it computed. {onset[0].upper()}{onset[1:]}")
    mf = {}
    if forces:
        ft = np.array([x for x, _ in forces]) + clock0
        mf = {m.name: np.interp(tk, ft, [f[m.name] for _, f in forces]) for m in muscles}
    return FDResult(tk, coords, feet, force, torque, completed, message, run.wall,
                    run.steps, run.newton, notes=notes, knee=kinematics, muscle_forces=mf,
                    feedforward=ahead,
                    sensor_data=data,
                    knee_models=tuple((att.knee, att.suffix) for att, _, _ in attached),
                    solver_line=(run.solver_line() if completed or not run.completed
                                 else "stopped where the body fell (below)"), timers=split,
                    fell_at=fell_at)


def _feedforward(model, bp, attached, ik, measured, cfg, handles, names, paths, free):
    """The controllers' feed-forward of ``experiment.fd.feedforward`` (on the IK's clock), or
    None (``kind: none``)."""
    if cfg.feedforward.kind == "none":
        return None
    passive = {n: (float(handles[n].spec.stiffness), float(handles[n].spec.offset),
                   float(handles[n].spec.damping)) for n in names}
    knee_names = {c for _, c, _ in attached}
    ahead = feedforward(model, bp.parts, [att for att, _, _ in attached], ik, measured,
                        cfg.feedforward, passive=passive, muscle_paths=paths,
                        muscle_coordinates=set(free) | (knee_names if paths else set()),
                        gravity=DEFAULT_GRAVITY)
    # In with the feet: over the settle the stabiliser still holds the body up, while the
    # inverse dynamics has the plates carry it.
    u = np.clip((ahead.time - ahead.time[0]) / cfg.settle, 0.0, 1.0) if cfg.settle > 0 else 1.0
    ramp = cfg.feedforward.gain * u * u * (3.0 - 2.0 * u)
    ahead.torques = {n: v * ramp for n, v in ahead.torques.items()}
    ahead.forces = {n: v * ramp for n, v in ahead.forces.items()}
    ahead.residual_weight = ahead.residual_weight * ramp
    return ahead


def solver_split(mbs, handles) -> dict:
    """Seconds of the last solve by phase, from Exudyn's timers (``show.computationTime``) and
    the batched contacts' own clock: the contact callbacks (knee and floor), the rest of the
    right-hand side and Jacobians (bodies, ligaments, bushings, muscle laws), the linear solver
    (factorisation, Newton increments), the Python hooks (pre-step: the controllers, the
    stabiliser's path, the contacts' commit) and Exudyn's total. The contact clock counts every
    attempt; the timers only the last, so a retried run's split is not a sum."""
    t = mbs.sys["dynamicSolver"].timer
    batches = {id(h.coupling.batch): h.coupling.batch for h in handles.contacts.values()
               if isinstance(h.coupling, BatchedPair)}
    contact = sum(b.seconds for b in batches.values())
    model = t.ODE2RHS + t.jacobianODE2 + t.jacobianODE2_t
    return {"contacts": contact, "other model": max(model - contact, 0.0),
            "linear solver": t.factorization + t.newtonIncrement, "python hooks": t.python,
            "total": t.total}


def _shifted(v, clock0):
    v = np.array(v, float, copy=True)
    if v.ndim == 2 and v.shape[0]:
        v[:, 0] += clock0
    return v
