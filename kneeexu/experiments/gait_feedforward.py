"""A feed-forward for the forward dynamics' controllers from inverse dynamics on the IK's motion
and the measured plates: the scheme the source names its top-priority future work ("the moment
required to move the model in an Inverse Dynamics simulation ... based on the moment arm ...
may be used as a feedforward signal", thesis, Discussion). The PIDs then correct what the
feed-forward misses instead of making every newton from a tracking error, which is what left
the calf silent in mid stance and pulling 2.4 kN in pre-swing.

- Joint torques: each torque-driven coordinate's inverse-dynamics moment, less what its own
  spring and damper give at the reference angle and rate.
- Muscles: the muscle-driven coordinates' moments (less their springs), shared among the
  muscles by static optimisation (:mod:`kneeexu.body.muscle_share`).
- The stabiliser, if asked: the residual the motion and the plates leave on the pelvis.

The inverse dynamics needs every force on a foot: where the IK's foot stands on the floor
beside the plates (:func:`.gait_outputs.off_plate_spans`), the coordinates whose subtree holds
that foot get no feed-forward, faded out and in over ``blend`` seconds; the PID alone drives
them there, as without the feed-forward. The predicted ground force is then not blind of the
plates: their force shaped the feed-forward (never applied to the body).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import plots
from ..body.inverse_dynamics import (BodyMotion, PointLoad, generalised_forces,
                                     joint_coordinates, root_residual)
from ..body.knee_part import PATELLA, TIBIA
from ..body.muscle_share import moment_arms, share
from ..errors import InputError
from ..io.grf import resampled
from ..io.mot import Table, write_mot
from ..units import from_internal
from ..virtual_lab.gaps import true_runs
from .gait_outputs import SAGITTAL, ik_floor_forces, off_plate_spans

# Two stretches of one foot on the floor beside the plates closer than this are one stance: a
# swing lasts about 40 % of a stride (Perry & Burnfield 2010), 0.4 s at a 1 s stride.
MIN_SWING = 0.3  # s


@dataclass
class FeedForward:
    """On the IK's clock ``time`` (K,) [s]: ``torques`` coordinate → (K,) the joint actuators'
    feed-forward [N·mm]; ``forces`` muscle → (K,) [N]; ``moments`` coordinate → (K,) the
    inverse-dynamics generalised force [N·mm]; ``unmet`` coordinate → (K,) what the muscles
    could not make [N·mm]; ``weight`` coordinate → (K,) the share of the feed-forward applied
    (0 where a foot in its subtree stood beside the plates); ``spans`` side → those spans."""

    time: np.ndarray
    torques: dict
    forces: dict
    moments: dict
    unmet: dict
    weight: dict
    spans: dict = field(default_factory=dict)
    # What the motion needs on the pelvis beyond gravity and the plates (K, 3) [N], [N·mm]:
    # the stabiliser is left to carry it, as OpenSim's residual actuators are.
    residual_force: np.ndarray | None = None
    residual_moment: np.ndarray | None = None
    residual_weight: np.ndarray | None = None   # (K,) 0 where a foot stands beside the plates

    def lines(self, body_mass: float) -> list[str]:
        """Summary lines: the peak moments in N·m/kg and the muscles' unmet share."""
        out = ["feed-forward: inverse dynamics on the IK's motion and the plates' force "
               "(filtered alike), shared among the muscles by static optimisation"]
        for side, spans in self.spans.items():
            for a, b in spans:
                out.append(f"feed-forward off for the joints above foot {side} at "
                           f"{a:.3f}–{b:.3f} s (standing beside the plates)")
        if self.residual_force is not None:
            seen = np.ones(len(self.time), bool)
            for spans in self.spans.values():
                seen &= _fade(self.time, spans, 0.0) > 0.0
            if not seen.any():
                out.append("residual on the pelvis: not known (a foot stands beside the "
                           "plates throughout)")
            else:
                f = np.sqrt(np.mean(self.residual_force[seen] ** 2, axis=0))
                m = np.sqrt(np.mean(self.residual_moment[seen] ** 2, axis=0)) / 1000.0
                out.append("residual on the pelvis (the motion against gravity and the "
                           "plates, RMS where no foot stands beside them): force x/y/z "
                           + " / ".join(f"{v:.0f}" for v in f) + " N, moment "
                           + " / ".join(f"{v:.1f}" for v in m)
                           + " N·m; the stabiliser carries it")
        kg = body_mass * 1000.0
        for name in sorted(self.unmet):
            m = self.moments[name] * self.weight[name] / 1000.0
            u = self.unmet[name] * self.weight[name] / 1000.0
            rms = float(np.sqrt(np.mean(u ** 2)))
            out.append(f"{name}: inverse-dynamics moment {m.min() / kg:+.2f} … "
                       f"{m.max() / kg:+.2f} N·m/kg; the muscles leave {rms:.2f} N·m RMS unmet")
        return out


def body_motions(parts, ik) -> dict:
    """Every moving body's recorded motion in the IK (its sensors) as a :class:`BodyMotion`."""
    out = {}
    d = ik.sensor_data
    for b in parts.bodies:
        if b.fixed or f"{b.name}/position" not in d:
            continue
        out[b.name] = BodyMotion(
            b.mass, np.asarray(b.com, float), np.asarray(b.inertia, float),
            d[f"{b.name}/rotation"][:, 1:].reshape(-1, 3, 3), d[f"{b.name}/position"][:, 1:],
            d[f"{b.name}/velocity"][:, 1:], d[f"{b.name}/angular_velocity"][:, 1:])
    return out


def owners(model, parts, attached) -> dict:
    """Body → the segment whose subtree carries it: segments themselves, the knee part's bones
    their carrying segment, a spherical joint's dummies its child. The patella goes with the
    shank: its tendon, nearly inextensible, ties it to the tibia, so a quadriceps pulling on it
    turns the shank (with the thigh's it would have no moment arm about the knee)."""
    out = {name: name for name in model.segments}
    for att in attached:
        out |= att.carried_by
        out[att.name(PATELLA)] = att.carried_by[att.name(TIBIA)]
    for j in model.joints:
        for k in (1, 2):
            out[f"{j.name}_dummy{k}"] = j.child
    missing = [b.name for b in parts.bodies if not b.fixed and b.name not in out]
    if missing:
        raise InputError(f"no segment carries {', '.join(missing)} for the inverse dynamics",
                         expected="segments, knee bones or joint dummies")
    return out


def _foot_segment(model, side: str) -> str:
    """The foot segment of ``side`` the plates' force goes to: of the segments carrying that
    side's skin parts, the one whose subtree holds the others (the rear foot)."""
    parents = {b.parent for b in model.bushings
               if b.child.startswith("skin_") and b.child.endswith(f"_{side}")}
    if not parents:
        raise InputError(f"the body has no skin under foot {side} for the plates' force",
                         key="experiment.floor", expected="floor contact (skin parts)")
    return max(parents, key=lambda s: len(model.subtree(s) & parents))


def _merged(spans, gap: float) -> list[tuple[float, float]]:
    """``spans`` [s] with those less than ``gap`` apart joined: one stance beside the plates,
    where the IK's foot, held by its markers, floats clear of the floor for a while."""
    out: list[tuple[float, float]] = []
    for a, b in sorted(spans):
        if out and a - out[-1][1] < gap:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _unrecorded(time, plates_vertical) -> list[tuple[float, float]]:
    """The spans [s] outside the plates' record (NaN): nothing there says what a foot
    carried."""
    gone = ~np.isfinite(np.asarray(plates_vertical, float))
    return [(float(time[a]), float(time[b])) for a, b in true_runs(gone)]


def _rows(model, keep) -> list[tuple[str, int, set, str]]:
    """(joint, index in its chain, the joint's subtree, coordinate) of every coordinate that
    ``keep(coordinate, subtree)`` selects, parent joints first."""
    rows = []
    for j in model.joints:
        below = model.subtree(j.child)
        rows += [(j.name, k, below, name) for k, (name, _) in enumerate(joint_coordinates(j))
                 if keep(name, below)]
    return rows


def _fade(time, spans, blend: float) -> np.ndarray:
    """1 outside ``spans``, 0 inside, linear over ``blend`` [s] on either side."""
    w = np.ones(len(time))
    for a, b in spans:
        gap = np.maximum(a - time, time - b)   # < 0 inside the span
        w = np.minimum(w, np.clip(gap / blend, 0.0, 1.0) if blend > 0 else (gap > 0) * 1.0)
    return w


def feedforward(model, parts, attached, ik, measured, cfg, *, passive: dict, muscle_paths,
                muscle_coordinates, gravity) -> FeedForward:
    """The feed-forward of ``cfg`` (``experiment.fd.feedforward``) for the IK result ``ik``
    and the plates ``measured`` (:class:`kneeexu.io.grf.FootLoads`); ``passive``: coordinate →
    (stiffness [N·mm/rad], offset [rad], damping [N·mm·s/rad]) of its own spring;
    ``muscle_paths``: the driven muscles; ``muscle_coordinates``: the coordinates they drive."""
    if measured is None:
        raise InputError("an inverse-dynamics feed-forward needs the measured plates",
                         key="experiment.fd.feedforward.kind",
                         expected="none, or experiment.grf with the trial's plates")
    t = np.asarray(ik.time, float)
    rate = 1.0 / float(np.median(np.diff(t)))
    motions = body_motions(parts, ik)
    owner = owners(model, parts, attached)
    plates = resampled(measured, t)
    floor = ik_floor_forces(ik)
    feet = {side: _foot_segment(model, side) for side in ("r", "l") if side in plates.force}
    loads, spans = [], {}
    for side, seg in feet.items():
        loads.append(PointLoad(seg, plates.force[side], plates.cop[side]))
        ik_v = (np.interp(t, *floor[side]) if side in floor else np.zeros(len(t)))
        spans[side] = _merged(off_plate_spans(t, plates.force[side][:, 1], ik_v)
                              + _unrecorded(t, plates.force[side][:, 1]), MIN_SWING)
    angles = {n: np.asarray(v, float) for n, v in ik.coordinates.items()}
    moments, frames = generalised_forces(model, motions, owner, angles, loads, rate=rate,
                                         cutoff=cfg.lowpass, gravity=gravity)
    weight = {}
    for j in model.joints:
        below = model.subtree(j.child)
        w = np.ones(len(t))
        for side, s in spans.items():
            if feet[side] in below:
                w = np.minimum(w, _fade(t, s, cfg.blend))
        for name, _ in joint_coordinates(j):
            weight[name] = w

    def active(name):   # the moment the actuators (or muscles) make: less the joint's spring
        k, q0, c = passive.get(name, (0.0, 0.0, 0.0))
        q = angles[name]
        return moments[name] + k * (q - q0) + c * np.gradient(q, t)

    torques = {n: active(n) * weight[n] for n in moments
               if n in angles and n not in muscle_coordinates}
    forces, unmet = {}, {}
    if muscle_paths:
        coords = _rows(model, lambda name, below: name in muscle_coordinates)
        poses = {n: (m.rotation, m.position) for n, m in motions.items()}
        arms = moment_arms(muscle_paths, poses, owner, frames, [c[:3] for c in coords])
        need = np.column_stack([active(c[3]) for c in coords])
        f, left = share(arms, need, [m.max_force for m in muscle_paths])
        # Every muscle takes the least fade of the coordinates they share (one leg's).
        w = np.min(np.column_stack([weight[c[3]] for c in coords]), axis=1)
        f = f * w[:, None]
        forces = {m.name: f[:, i] for i, m in enumerate(muscle_paths)}
        unmet = {c[3]: left[:, i] for i, c in enumerate(coords)}
        if "muscles" in cfg.to:
            # The muscles also cross torque-driven joints (the subtalar and toe joints): those
            # get what the fed-forward muscles do not already make there.
            def crosses(below):   # some muscle has points on both sides of the joint
                return any(len({owner.get(s, s) in below for s in m.segments}) == 2
                           for m in muscle_paths)

            crossed = _rows(model, lambda name, below: name in torques and crosses(below))
            extra = moment_arms(muscle_paths, poses, owner, frames, [c[:3] for c in crossed])
            made = np.einsum("kcm,km->kc", extra, f)
            for i, c in enumerate(crossed):
                torques[c[3]] = torques[c[3]] - made[:, i]
    force, moment = root_residual(model, motions, loads, rate=rate, cutoff=cfg.lowpass,
                                  gravity=gravity)
    everywhere = np.ones(len(t))
    for s in spans.values():
        everywhere = np.minimum(everywhere, _fade(t, s, cfg.blend))
    return FeedForward(t, torques, forces, moments, unmet, weight, spans, force, moment,
                       everywhere)


def write_feedforward(run_dir, ff: FeedForward, body_mass: float) -> dict:
    """``inverse_dynamics.sto`` (every coordinate's moment [N·m], OpenSim's columns
    ``<coordinate>_moment``), ``feedforward_forces.sto`` (the muscles' share [N]) and a PNG
    of the legs' sagittal moments in N·m/kg."""
    paths = {"inverse_dynamics": write_mot(run_dir / "inverse_dynamics.sto", Table(
        ff.time, {f"{n}_moment": from_internal(v, "N*m") for n, v in ff.moments.items()},
        in_degrees=False, header={"name": "inverse_dynamics", "Units": "N*m"}))}
    if ff.forces:
        paths["feedforward_forces"] = write_mot(run_dir / "feedforward_forces.sto", Table(
            ff.time, dict(ff.forces), in_degrees=False,
            header={"name": "feedforward_forces", "Units": "N"}))
    kg = from_internal(body_mass, "kg")
    groups = {}
    for side in ("r", "l"):
        for pattern in SAGITTAL:
            name = pattern.format(s=side)
            if name in ff.moments:
                groups[name] = {"inverse dynamics": (
                    ff.time, from_internal(ff.moments[name], "N*m") / kg),
                    "where fed forward": (ff.time, from_internal(
                        ff.moments[name] * ff.weight[name], "N*m") / kg)}
    paths["inverse_dynamics_png"] = plots.panels(
        run_dir / "inverse_dynamics.png", groups, xlabel="time [s]", ylabel="moment [N·m/kg]",
        title="inverse-dynamics moments (IK motion, plates), and where they are fed forward")
    return paths
