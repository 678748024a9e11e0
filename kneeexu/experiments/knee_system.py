"""A :class:`~kneeexu.knee.model.KneeModel` built into Exudyn for a knee experiment.

What the builder does not know about and an experiment needs: the flexion driver (femur →
tibia, :mod:`kneeexu.mbs.drivers`), the quadriceps tone on the patella, a load ramp that
scales gravity and tone, optional settling dampers to ground (zero stiffness, switched by the
experiment), optional constant loads (tests), timing counters around every contact evaluation
(loads coupling) and pre-step hooks (progress, recording arrays the sensors cannot hold).

Quadriceps: each line is a constant-magnitude force at its patellar point directed at its
femoral origin, following the patella (:mod:`kneeexu.mbs.follower`; the flexion rate peaks at
3.9 rad/s, so its line turns by a few milliradians per 1 ms step).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np
from exudyn import itemInterface as eii

from ..mbs import DEFAULT_GRAVITY, Handles, assemble_system, build
from ..mbs.bodies import body_state
from ..mbs.drivers import FlexionDriverHandle, add_driver_sensors, add_flexion_driver
from ..mbs.follower import (FollowerForce, add_follower_forces, add_follower_sensors,
                            update_follower_forces)
from ..errors import InputError
from ..knee.describe import ligament_lengths
from ..knee.model import KneeModel
from ..parts import Parts

FEMUR, TIBIA, PATELLA = "femur", "tibia", "patella"


class TimedContact:
    """A contact object whose ``evaluate`` calls are counted and timed (wall seconds)."""

    def __init__(self, contact):
        self.contact = contact
        self.calls = 0
        self.seconds = 0.0

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        t0 = time.perf_counter()
        out = self.contact.evaluate(pose_a, pose_b, vel_a, vel_b, want_jacobian)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out

    def __getattr__(self, name):
        return getattr(self.contact, name)


@dataclass
class KneeSystem:
    """The built system. ``hooks`` are called as ``hook(system, t)`` before every step, t
    being the END time of that step (Exudyn's pre-step convention; the state is at its start);
    a hook returning False ends the run there."""

    sc: Any
    mbs: Any
    knee: KneeModel
    handles: Handles
    driver: FlexionDriverHandle | None
    quadriceps: list[FollowerForce]  # and the muscle tone lines, ramped alike
    contacts: dict[str, TimedContact]
    hooks: list[Callable] = field(default_factory=list)
    pre_step: Any = None  # the function Exudyn calls, kept alive here
    # Fraction (0..1) of gravity and quadriceps (and muscle) tone applied at time t [s].
    load_ramp: Callable[[float], float] = None  # None: fully on
    gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    settle_dampers: list = field(default_factory=list)
    # (load number, force(t) [N] in the body frame): external loads, ramped with gravity.
    body_loads: list = field(default_factory=list)
    restraint: Any = None  # the shank rotation restraint's object number, if any
    # (object number, full 6×6 damping) of the femur–tibia settling damper, if any.
    joint_damper: tuple | None = None
    # Ligament name -> how much longer than its l0 it starts [mm] (only those stretched at
    # the start pose): the settle's pre-tension ramp (set_ligament_slack).
    start_stretch: dict = field(default_factory=dict)

    def set_settle_damping(self, damping: float) -> None:
        """Set the settling dampers' coefficient [N·s/mm]; 0 switches them off (they act on
        absolute velocity, so they must be off while the knee is being flexed)."""
        for obj in self.settle_dampers:
            self.mbs.SetObjectParameter(obj, "damping", [float(damping)] * 3)
            self.mbs.SetObjectParameter(obj, "activeConnector", bool(damping > 0))

    def set_ligament_slack(self, fraction: float) -> None:
        """Let every bundle stretched at the start pose begin ``fraction`` (1 → 0) of that
        stretch later: its reference length l0 + fraction × stretch. At 1 no bundle pulls
        harder than at its own l0 from where it starts (a knee whose l0 are set at the contact
        pose starts, at the imaging pose, with its cruciates and collaterals over-stretched:
        hundreds of N at t = 0, which the first Newton steps do not survive); at 0 every
        bundle has its own l0 exactly. The law's strain divides by l0 throughout."""
        for name, stretch in self.start_stretch.items():
            h = self.handles[name]
            self.mbs.SetObjectParameter(h.object, "referenceLength",
                                        float(h.spec.l0 + fraction * stretch))

    def set_joint_damping(self, fraction: float) -> None:
        """Scale the femur–tibia settling damper to ``fraction`` of its full damping (0: off)."""
        if self.joint_damper is None:
            return
        obj, full = self.joint_damper
        self.mbs.SetObjectParameter(obj, "damping", (float(fraction) * full).tolist())
        self.mbs.SetObjectParameter(obj, "activeConnector", bool(fraction > 0))

    def body_state(self, name: str, configuration=exu.ConfigurationType.Current):
        """((position [mm], rotation), (velocity [mm/s], angular velocity [rad/s])) of a body
        in ``configuration`` (default: the current one), all global."""
        return body_state(self.mbs, self.handles[name], configuration)

    def contact_result(self, pair: str, configuration=exu.ConfigurationType.Current):
        """The full contact result (per point pressure and forces) of contact pair ``pair``
        in ``configuration``, evaluated outside the timing counters."""
        spec = self.handles[pair].spec
        (pa, va) = self.body_state(spec.body_a, configuration)
        (pb, vb) = self.body_state(spec.body_b, configuration)
        contact = self.contacts[spec.contact]
        contact = contact.contact if isinstance(contact, TimedContact) else contact
        return contact.evaluate(pa, pb, va, vb, False)

    def contact_seconds(self) -> tuple[float, int]:
        """Wall time [s] spent in contact evaluations by the solver, and their number (loads
        coupling only: the batched coupling's evaluations are not timed here)."""
        timed = [c for c in self.contacts.values() if isinstance(c, TimedContact)]
        return sum(c.seconds for c in timed), sum(c.calls for c in timed)

    def update_loads(self, t: float) -> None:
        """Quadriceps directions from the current patella pose; gravity and tone scaled by
        ``load_ramp(t)``."""
        f = 1.0 if self.load_ramp is None else float(self.load_ramp(t))
        for h in self.handles.bodies.values():
            if h.gravity_load is not None:
                self.mbs.SetLoadParameter(h.gravity_load, "loadVector", f * self.gravity)
        for load, force in self.body_loads:
            self.mbs.SetLoadParameter(load, "loadVector",
                                      (f * np.asarray(force(t), float)).tolist())
        update_follower_forces(self.mbs, self.quadriceps, f)


@dataclass(frozen=True)
class ExternalLoad:
    """A force ``force(t)`` [N] (t in s) in ``body``'s frame, acting at ``point`` [mm, body
    frame] or, None, at the body's reference point: a strap, a weight, an elastic band.
    ``torque=True``: ``force(t)`` is a torque [N·mm] in the body's frame instead (a laxity
    rig's moment; ``point`` then only says where it is drawn)."""

    name: str
    body: str
    force: Callable[[float], Any]
    point: tuple | None = None
    torque: bool = False

    @staticmethod
    def constant(name: str, body: str, force, point=None) -> "ExternalLoad":
        f = np.asarray(force, float)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise InputError(f"external load '{name}' on '{body}' must be a finite 3-vector",
                             key=name, expected="[x, y, z] N", got=np.asarray(force).tolist())
        return ExternalLoad(name, body, lambda _t: f, point)


def _joint_markers(mbs, knee: KneeModel, handles: Handles):
    """Rigid markers on femur and tibia at the Grood–Suntay origin (the joint centre on the
    flexion axis) and the joint's anatomical frames (:class:`JointFrames`)."""
    from ..kinematics.grood_suntay import JointFrames

    point, direction = (np.asarray(v, float) for v in knee.flexion_axis)
    fem, tib = knee.parts.body(FEMUR), knee.parts.body(TIBIA)
    frames = JointFrames.about_flexion_axis(
        (np.asarray(fem.position, float), np.asarray(fem.rotation, float)),
        (np.asarray(tib.position, float), np.asarray(tib.rotation, float)), point, direction)
    hf, ht = handles[FEMUR], handles[TIBIA]
    origin = np.asarray(tib.rotation, float) @ frames.origin_distal + np.asarray(tib.position)
    at_femur = np.asarray(fem.rotation, float).T @ (origin - np.asarray(fem.position, float))
    m0 = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=hf.body, localPosition=at_femur.tolist()))
    m1 = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ht.body,
                                           localPosition=frames.origin_distal.tolist()))
    return m0, m1, frames


def add_shank_rotation_restraint(mbs, knee: KneeModel, handles: Handles, stiffness: float):
    """The foot held by the apparatus (or resting on the table) resisting axial rotation of
    the shank: a torque −k·ψ about the tibia's long axis, ψ the tibia's Grood–Suntay internal
    rotation relative to the femur (zero at the imaging pose).

    A rigid-body spring-damper between femur and tibia whose marker frames are the joint's
    anatomical frames; its user function gets the relative rotation as intrinsic XYZ
    Tait–Bryan angles (measured on Exudyn 1.13), rebuilds the relative rotation, takes ψ from
    it exactly (any flexion) and returns the torque in the femoral frame. Exudyn
    differentiates the connector numerically, so Newton sees its stiffness."""
    from scipy.spatial.transform import Rotation

    from ..kinematics.grood_suntay import angles_of

    m0, m1, frames = _joint_markers(mbs, knee, handles)

    def torque(mbs, t, item, u, rot, v, w, k, d, rot_j0, rot_j1, offset):
        r_rel = Rotation.from_euler("XYZ", rot).as_matrix()
        psi = angles_of(r_rel[None])[2][0]
        # Exudyn's convention, as for its linear springs: return K·(displacement, rotation);
        # marker 1 then receives minus that (measured: the other sign turns the shank away).
        return [0.0, 0.0, 0.0] + list(stiffness * psi * r_rel[:, 1])

    return mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
        name="shank_rotation_restraint", markerNumbers=[m0, m1],
        stiffness=np.zeros((6, 6)).tolist(), damping=np.zeros((6, 6)).tolist(),
        rotationMarker0=frames.rotation_proximal.tolist(),
        rotationMarker1=frames.rotation_distal.tolist(),
        springForceTorqueUserFunction=torque,
        visualization=eii.VObjectConnectorRigidBodySpringDamper(show=False)))


def add_joint_damper(mbs, knee: KneeModel, handles: Handles, damping: np.ndarray):
    """A femur–tibia damper (no stiffness) at the joint centre, in the joint's anatomical
    frames: ``damping`` (6×6: N·s/mm, N·mm·s/rad) on the tibia's velocity relative to the femur.
    Unlike the settling dampers to ground it damps the tibia's rotation about its own long
    axis, which hardly moves its reference point; the point lies on the flexion axis and the
    driver takes the damping about that axis, so it does not hold back a prescribed flexion."""
    m0, m1, frames = _joint_markers(mbs, knee, handles)
    return mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
        name="settle_joint_damper", markerNumbers=[m0, m1],
        stiffness=np.zeros((6, 6)).tolist(), damping=np.asarray(damping, float).tolist(),
        rotationMarker0=frames.rotation_proximal.tolist(),
        rotationMarker1=frames.rotation_distal.tolist(),
        visualization=eii.VObjectConnectorRigidBodySpringDamper(show=False)))


def quadriceps_forces(knee: KneeModel, handles: Handles, suffix: str = "") -> list[FollowerForce]:
    """The knee's quadriceps lines as follower forces patella → femur (origins given in the
    knee's own frame, where its femur sits at its spec's pose); ``suffix``: of the knee's body
    names (a mirrored left knee's)."""
    femur = handles[FEMUR + suffix]
    spec = knee.parts.body(FEMUR + suffix)
    p0, r0 = np.asarray(spec.position), np.asarray(spec.rotation)
    return [FollowerForce(f"quadriceps{suffix}:{q.name}", handles[PATELLA + suffix],
                          np.asarray(q.point, float),
                          femur, r0.T @ (np.asarray(q.origin, float) - p0), q.force)
            for q in knee.quadriceps]


def tone_forces(knee: KneeModel, handles: Handles, suffix: str = "") -> list[FollowerForce]:
    """The knee's muscle tone lines as follower forces on the tibia or patella towards the femur
    (origins in the knee's own frame, as :func:`quadriceps_forces`)."""
    femur = handles[FEMUR + suffix]
    spec = knee.parts.body(FEMUR + suffix)
    p0, r0 = np.asarray(spec.position), np.asarray(spec.rotation)
    return [FollowerForce(f"tone{suffix}:{t.name}", handles[t.body],
                          np.asarray(t.point, float),
                          femur, r0.T @ (np.asarray(t.origin, float) - p0), t.force,
                          law=None if t.muscle is None else _at_length(t.muscle, t.path_rest))
            for t in knee.tone]


def _at_length(muscle, rest: float):
    def law(span: float) -> float:
        return muscle.force(rest + span)
    return law


def _without_contacts(parts: Parts) -> Parts:
    return Parts(bodies=parts.bodies, ligaments=parts.ligaments, bushings=parts.bushings)


def build_knee_system(knee: KneeModel, *, ligament_backend: str = "symbolic",
                      gravity=True, flexion: Callable[[float], float] | None = None,
                      contacts_enabled: bool = True, quadriceps: bool = True,
                      loads: Mapping[str, Any] | None = None,
                      contact_coupling: str = "loads",
                      load_ramp: Callable[[float], float] | None = None,
                      settle_damping: float = 0.0,
                      external_loads=(), shank_rotation_stiffness: float = 0.0,
                      joint_damping=(0.0, 0.0)) -> KneeSystem:
    """Build ``knee`` (its femur must be fixed) into a new Exudyn system and assemble it.

    flexion: prescribed knee flexion angle(t) [rad] (None: the tibia is free in 6 DOF).
    contacts_enabled=False leaves every contact out (benchmark split). loads: constant global
    forces [N] at bodies' reference points, by body name (tests). load_ramp(t) in [0, 1]
    scales gravity, the quadriceps tone and the knee's muscle tone (default: fully on from the
    start). quadriceps=False leaves the quadriceps lines out; the muscle tone
    (``knee.tone``) is applied whenever the knee has it.
    settle_damping [N·s/mm]: a translational damper to ground on every moving body (zero
    stiffness), for settling; :meth:`KneeSystem.set_settle_damping` changes or removes it.
    external_loads: :class:`ExternalLoad` s, forces (or torques) in their body's frame that
    turn with it, scaled by ``load_ramp`` like gravity.
    shank_rotation_stiffness [N·mm/rad]: :func:`add_shank_rotation_restraint` (0: none).
    joint_damping: (translational [N·s/mm], rotational [N·mm·s/rad]) of
    :func:`add_joint_damper` (both 0: none); :meth:`KneeSystem.set_joint_damping` scales it.
    """
    parts = knee.parts
    if not parts.body(FEMUR).fixed:
        raise InputError("the knee experiments need the femur fixed to ground",
                         key="parts.femur.fixed", expected=True, got=False)
    # The batched coupling evaluates mesh contacts in its own compiled loop, not through
    # evaluate(): wrapping them would hide that they are mesh contacts.
    contacts = ({name: TimedContact(c) for name, c in knee.contacts.items()}
                if contact_coupling == "loads" else dict(knee.contacts))
    if not contacts_enabled:
        parts, contacts = _without_contacts(parts), {}
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    # gravity: True (standing: along −y), False, or a vector [mm/s²] in the femur frame.
    g = (DEFAULT_GRAVITY if gravity is True else (0.0, 0.0, 0.0) if gravity is False
         else tuple(float(x) for x in gravity))
    handles = build(mbs, parts, contacts=contacts, ligament_backend=ligament_backend,
                    gravity=g, assemble=False, contact_coupling=contact_coupling)
    driver = None
    if flexion is not None:
        point, direction = knee.flexion_axis
        driver = add_flexion_driver(mbs, "flexion_driver", handles[FEMUR], handles[TIBIA],
                                    point, direction, flexion)
        handles.add(driver)
        add_driver_sensors(mbs, driver)
    quads = []
    if quadriceps and knee.quadriceps:
        quads = add_follower_forces(mbs, quadriceps_forces(knee, handles))
    if knee.tone:
        quads += add_follower_forces(mbs, tone_forces(knee, handles))
    add_follower_sensors(mbs, handles, quads)
    for body, force in (loads or {}).items():
        mbs.AddLoad(eii.LoadForceVector(name=f"load:{body}", markerNumber=handles[body].marker,
                                        loadVector=[float(x) for x in force], bodyFixed=False))
    fixed_loads = []
    for ext in external_loads:
        h = handles[ext.body]
        # bodyFixed loads need a marker with orientation: a rigid-body marker.
        marker = h.marker if ext.point is None else mbs.AddMarker(eii.MarkerBodyRigid(
            bodyNumber=h.body, localPosition=[float(x) for x in ext.point]))
        item = eii.LoadTorqueVector if ext.torque else eii.LoadForceVector
        fixed_loads.append((mbs.AddLoad(item(
            name=f"external_load:{ext.name}", markerNumber=marker, loadVector=[0.0, 0.0, 0.0],
            bodyFixed=True)), ext.force))
    restraint = (add_shank_rotation_restraint(mbs, knee, handles, shank_rotation_stiffness)
                 if shank_rotation_stiffness > 0 else None)
    joint_damper = None
    if any(c > 0 for c in joint_damping):
        full = np.diag([float(joint_damping[0])] * 3 + [float(joint_damping[1])] * 3)
        joint_damper = (add_joint_damper(mbs, knee, handles, full), full)
    dampers = []
    if settle_damping > 0:
        ground = mbs.AddObject(eii.ObjectGround(name="settle_ground"))
        for h in handles.bodies.values():
            if h.fixed:
                continue
            mg = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground,
                                                      localPosition=list(h.reference_position)))
            dampers.append(mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
                name=f"settle_damper:{h.name}", markerNumbers=[mg, h.marker],
                stiffness=[0.0, 0.0, 0.0], damping=[settle_damping] * 3,
                visualization=eii.VObjectConnectorCartesianSpringDamper(show=False))))
    system = KneeSystem(sc, mbs, knee, handles, driver, quads, contacts,
                        gravity=np.asarray(g, float), settle_dampers=dampers,
                        body_loads=fixed_loads, restraint=restraint,
                        joint_damper=joint_damper)
    system.load_ramp = load_ramp
    if load_ramp is not None:
        start = ligament_lengths(knee)
        system.start_stretch = {lig.name: start[lig.name] - lig.l0 for lig in knee.parts.ligaments
                                if start[lig.name] > lig.l0}
        system.set_ligament_slack(1.0)  # at the start, before the first pre-step hook
    assemble_system(mbs, handles)
    system.update_loads(0.0)  # directions and magnitudes at the start pose

    def pre_step(mbs, t):
        system.update_loads(t)
        go = True
        for hook in system.hooks:
            if hook(system, t) is False:  # a hook that ends the run (its experiment is over)
                go = False
        return go

    mbs.SetPreStepUserFunction(pre_step)
    system.pre_step = pre_step
    return system
