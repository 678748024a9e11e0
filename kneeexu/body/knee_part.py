"""The anatomical knee as a part of the body: the knee's own description (:mod:`kneeexu.knee`)
attached at the thigh's and shank's ``knee`` sites, as dm_control attaches a model at a site.

The knee part is placed so that its flexion axis passes through the body's knee centre, its
frame parallel to the body's (both x anterior, y superior, z to the right for a right knee).
Its femur is welded to the thigh and its tibia to the shank, so the knee's own code (contacts,
ligaments, menisci, patella, quadriceps tone) runs unchanged inside the walking body; the knee
bones' mass and inertia are taken out of the thigh and shank they are welded to, so the body's
mass and inertia stay the regression's. A left knee is the right knee's mirror image
(:func:`kneeexu.knee.mirror.mirror_knee`, every name + ``_l``): the knee descriptions are of
right knees, and the body's frame (z to the right) is the mirrored knee's (z medial).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..knee.mirror import mirror_knee, mirrored_name
from ..knee.model import KneeModel
from ..parts import FixedSpec, Parts, RigidBodySpec
from .model import BodyModel
from .parts import DUMMY_INERTIA, DUMMY_MASS, BodyParts

FEMUR, TIBIA, PATELLA = "femur", "tibia", "patella"


@dataclass(frozen=True)
class AttachedKnee:
    """The body parts with the knee inside; which body segment carries each knee body (for
    posing it); the side's knee (the mirror for a left knee) and its bodies' name suffix."""

    body: BodyParts
    carried_by: dict[str, str]
    knee: KneeModel
    rotation: np.ndarray   # the knee's own frame in the global build pose: x = R·x_knee + t
    translation: np.ndarray
    side: str = "r"
    suffix: str = ""

    def name(self, body: str) -> str:
        """The name in the body of the knee's ``body`` (femur, tibia, patella)."""
        return mirrored_name(body, self.suffix)

    def build_pose(self, spec) -> tuple[np.ndarray, np.ndarray]:
        """(R, t) of a knee body spec (knee frame) in the body's build pose."""
        return (self.rotation @ np.asarray(spec.rotation),
                self.translation + self.rotation @ np.asarray(spec.position))


def _inertia_about(mass, com, inertia, point=np.zeros(3)):
    d = np.asarray(com, float) - point
    return np.asarray(inertia, float) + mass * (d @ d * np.eye(3) - np.outer(d, d))


def _without(seg: RigidBodySpec, parts: list[RigidBodySpec]) -> RigidBodySpec:
    """``seg`` minus the mass, CoM moment and inertia of ``parts`` (all at their start poses,
    frames parallel), so that seg + parts is what seg was."""
    o = np.asarray(seg.position, float)
    m = seg.mass
    first = m * np.asarray(seg.com)
    j = _inertia_about(m, seg.com, seg.inertia)
    for p in parts:
        r = np.asarray(p.rotation)
        c = np.asarray(p.position) + r @ np.asarray(p.com) - o
        m -= p.mass
        first = first - p.mass * c
        j = j - _inertia_about(p.mass, c, r @ np.asarray(p.inertia) @ r.T)
    if m <= 0:
        raise InputError(f"the knee bones weigh more than the body's {seg.name}",
                         key=f"body segment {seg.name}", got=seg.mass)
    com = first / m
    inertia = j - m * (com @ com * np.eye(3) - np.outer(com, com))
    if np.any(np.linalg.eigvalsh(0.5 * (inertia + inertia.T)) <= 0):
        raise InputError(f"{seg.name} without the knee bones has no valid inertia",
                         key=f"body segment {seg.name}")
    return dataclasses.replace(seg, mass=m, com=tuple(com), inertia=0.5 * (inertia + inertia.T))


def _heaviest_welded(model: BodyModel, segment: str) -> str:
    """The heaviest segment welded to ``segment`` (itself included): the one that can give up
    the knee bones' mass (an OpenSim knee's frame bodies weigh grams)."""
    group, todo = {segment}, [segment]
    while todo:
        s = todo.pop()
        for j in model.joints:
            if j.kind == "fixed" and s in (j.parent, j.child):
                other = j.child if j.parent == s else j.parent
                if other not in group:
                    group.add(other)
                    todo.append(other)
    return max(group, key=lambda n: model.segments[n].mass)


def attach_knee(bp: BodyParts, model: BodyModel, knee: KneeModel, side: str = "r") -> AttachedKnee:
    """``bp`` (the body's parts, its knee joint left open) with the right knee ``knee`` inside
    on ``side`` (its mirror on the left)."""
    if side not in ("r", "l"):
        raise InputError(f"no knee side '{side}'", expected="r or l")
    if knee.tone:
        # The body's own muscles cross this knee; lines held at a fixed hip would pull twice.
        raise InputError("knee.muscle_tone is for the knee alone; in the body the muscles pull "
                         "themselves", key="knee.muscle_tone.muscles",
                         expected="no muscle tone (experiment.fd.muscles.tone for the walk)")
    suffix = "" if side == "r" else "_l"
    if side == "l":
        knee = mirror_knee(knee, suffix)
    femur, tibia = mirrored_name(FEMUR, suffix), mirrored_name(TIBIA, suffix)
    joint = next((j for j in model.joints if j.kind == "knee" and j.name.endswith(f"_{side}")),
                 None)
    if joint is None:
        raise InputError(f"the body has no {side} knee joint left to the knee part",
                         expected="a joint of kind 'knee'")
    thigh, shank = joint.parent, joint.child
    site = model.sites[f"{thigh}/knee"]
    r_t = np.asarray(site.rotation, float)
    p_site = np.asarray(model.segments[thigh].origin) + np.asarray(site.point)
    if site.align == "frame":
        t_t = p_site
    else:
        t_t = p_site - r_t @ np.asarray(knee.flexion_axis[0], float)
    knee_bodies = []
    for b in knee.parts.bodies:
        # A knee without a femur bone mesh (Lenhart's) gives its fixed femur no mass; in the
        # body it is welded to the thigh, so the source's dummy mass will do.
        mass = {} if b.mass > 0 else dict(mass=DUMMY_MASS, com=(0.0, 0.0, 0.0),
                                          inertia=np.eye(3) * DUMMY_INERTIA)
        knee_bodies.append(dataclasses.replace(b, position=t_t + r_t @ np.asarray(b.position),
                                               rotation=r_t @ np.asarray(b.rotation),
                                               fixed=False, **mass))
    by_name = {b.name: b for b in knee_bodies}
    carried = {b.name: (shank if b.name in knee.tibia_carried else thigh) for b in knee_bodies}
    bodies = {b.name: b for b in bp.parts.bodies}
    clash = sorted(set(bodies) & set(by_name))
    if clash:
        raise InputError(f"knee part names clash with body parts: {', '.join(clash)}")
    for seg in (thigh, shank):
        donor = _heaviest_welded(model, seg)
        bodies[donor] = _without(bodies[donor], [b for b in knee_bodies if carried[b.name] == seg])
    centre = np.asarray(joint.position, float)
    fixed = (FixedSpec.at_global_point(f"knee_{side}:femur_weld", bodies[thigh], by_name[femur],
                                       centre),
             FixedSpec.at_global_point(f"knee_{side}:tibia_weld", bodies[shank], by_name[tibia],
                                       centre))
    parts = Parts(bodies=tuple(bodies.values()) + tuple(knee_bodies),
                  ligaments=bp.parts.ligaments + knee.parts.ligaments,
                  bushings=bp.parts.bushings + knee.parts.bushings,
                  contact_pairs=bp.parts.contact_pairs + knee.parts.contact_pairs,
                  revolutes=bp.parts.revolutes, fixed=bp.parts.fixed + fixed)
    contacts = dict(bp.contacts) | dict(knee.contacts)
    return AttachedKnee(BodyParts(parts, contacts, bp.revolutes), carried, knee, r_t, t_t, side,
                        suffix)


def carried_poses(attached: AttachedKnee, model: BodyModel, poses: dict, velocities: dict):
    """Start poses and velocities of the knee bodies, moving rigidly with the segment that
    carries each (the knee as built, at the segments' pose)."""
    out_p, out_v = {}, {}
    for b in attached.body.parts.bodies:
        seg = attached.carried_by.get(b.name)
        if seg is None or seg not in poses:
            continue
        r, t = (np.asarray(x, float) for x in poses[seg])
        rel = np.asarray(b.position) - np.asarray(model.segments[seg].origin)
        pos = t + r @ rel
        out_p[b.name] = (r @ np.asarray(b.rotation), pos)
        if seg in velocities:
            v, w = (np.asarray(x, float) for x in velocities[seg])
            out_v[b.name] = (tuple(v + np.cross(w, pos - t)), tuple(w))
    return out_p, out_v


def settled_start(attached: AttachedKnee, model: BodyModel, poses: dict, velocities: dict,
                  settled: dict) -> tuple[dict, dict]:
    """Start poses with the knee in ``settled`` (knee body → (R, t) in the knee's own frame,
    e.g. after settling at the start flexion): every knee body placed from the femur's pose,
    and the shank with everything below it moved rigidly to where the welded tibia puts it.
    Velocities: each body moves with the segment that carries it."""
    specs = {b.name: b for b in attached.knee.parts.bodies}
    femur, tibia = attached.name(FEMUR), attached.name(TIBIA)
    rf0, pf0 = np.asarray(specs[femur].rotation), np.asarray(specs[femur].position)
    thigh = attached.carried_by[femur]
    shank = attached.carried_by[tibia]
    rt, tt = (np.asarray(x, float) for x in poses[thigh])
    # The femur's pose now: it moves with the thigh (welded in the build pose, whose segment
    # frames are parallel to the global frame).
    r_fb, p_fb = attached.build_pose(specs[femur])
    r_f = rt @ r_fb
    p_f = tt + rt @ (p_fb - np.asarray(model.segments[thigh].origin))
    out_p = dict(poses)
    for name, (r_k, p_k) in settled.items():
        rel_r = rf0.T @ np.asarray(r_k)
        rel_p = rf0.T @ (np.asarray(p_k) - pf0)
        out_p[name] = (r_f @ rel_r, p_f + r_f @ rel_p)
    # The shank from the tibia through the weld.
    r_tb, p_tb = attached.build_pose(specs[tibia])
    r_tib, p_tib = out_p[tibia]
    r_s = r_tib @ r_tb.T
    p_s = p_tib + r_s @ (np.asarray(model.segments[shank].origin) - p_tb)
    r_old, p_old = (np.asarray(x, float) for x in poses[shank])
    dr = r_s @ r_old.T
    for seg in sorted(model.subtree(shank)):
        r, t = (np.asarray(x, float) for x in poses[seg])
        out_p[seg] = (dr @ r, p_s + dr @ (t - p_old))
    out_v = dict(velocities)
    for name in settled:
        seg = attached.carried_by.get(name)
        if seg in velocities:
            v, w = (np.asarray(x, float) for x in velocities[seg])
            r0, t0 = (np.asarray(x, float) for x in out_p[seg])
            out_v[name] = (tuple(v + np.cross(w, out_p[name][1] - t0)), tuple(w))
    return out_p, out_v


def on_knee_patella(muscles, model: BodyModel, *attached: AttachedKnee) -> tuple:
    """``muscles`` with their patella points (``MusclePath.on_patella``, given on a segment of
    ``model`` in its build pose) carried by the attached right knee's patella, where they sit
    in the build pose: the quadriceps then pulls the patella, and the knee's patellar tendon
    the tibia. The IK's recorded lengths and the forward dynamics' paths use it alike. Only
    the right leg has muscles: without a right knee part they are left as they are."""
    right = [a for a in attached if a.side == "r"]
    if not right:
        return tuple(muscles)
    attached = right[0]
    spec = next(b for b in attached.knee.parts.bodies if b.name == PATELLA)
    rot, pos = attached.build_pose(spec)
    name = attached.name(PATELLA)
    out = []
    for m in muscles:
        pts = list(m.points)
        for i in m.on_patella:
            seg, local = pts[i]
            x = np.asarray(model.segments[seg].origin, float) + np.asarray(local, float)
            pts[i] = (name, tuple(float(v) for v in rot.T @ (x - pos)))
        out.append(dataclasses.replace(m, points=tuple(pts), on_patella=()) if m.on_patella
                   else m)
    return tuple(out)
