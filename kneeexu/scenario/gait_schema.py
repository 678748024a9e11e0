"""What a scenario's gait experiments may say (``experiment: {kind: gait_ik, ...}``).

Defaults are the source's where it gives a value (marker bushings 10 N/mm, 1 N·s/mm; gaps
bridged up to 200 ms), ours where it does not.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Literal, Optional


def _q(unit: str, **bounds) -> dict:
    return {"unit": unit, **bounds}


@dataclass(frozen=True)
class MarkerMap:
    """How the trial's markers meet the model's. ``aliases``: model marker → name in the trial;
    ``ignore``: trial markers left out on purpose; ``unused``: model markers not driven;
    ``register``: trial marker → model segment, for markers the model's set does not have (a
    thigh cluster): placed where the static pose sees them, after the static fit, which they
    take no part in; then driven like the others. Needs a static trial or window."""

    aliases: dict[str, str] = field(default_factory=lambda: MappingProxyType({}))
    ignore: tuple[str, ...] = ()
    unused: tuple[str, ...] = ()
    register: dict[str, str] = field(default_factory=lambda: MappingProxyType({}))


@dataclass(frozen=True)
class NormativeWalk:
    """The walk the embedded default films (:mod:`kneeexu.body.normative_gait`)."""

    cycle_time: float = field(default=1.1, metadata=_q("s", positive=True))
    cycles: float = field(default=2.0, metadata={"positive": True})
    # The stance foot's skin bushings and floor contact deflect under body weight; filmed feet
    # held at the unloaded height would leave the weight on the marker bushings.
    sink: float = field(default=3.0, metadata=_q("mm", nonnegative=True))


@dataclass(frozen=True)
class VirtualLab:
    """The virtual lab that films the normative walk (rate, camera noise, dropouts)."""

    rate: float = field(default=200.0, metadata=_q("Hz", positive=True))
    noise_sd: float = field(default=0.3, metadata=_q("mm", nonnegative=True))
    dropout_rate: float = field(default=0.1, metadata=_q("1/s", nonnegative=True))
    dropout_duration: float = field(default=0.05, metadata=_q("s", positive=True))
    seed: int = 5


@dataclass(frozen=True)
class GaitIK:
    """Marker-driven inverse kinematics through bushings, as the source. ``trial``: a TRC or
    C3D file; none: the normative walk filmed by the virtual lab. ``lowpass``: zero-lag
    Butterworth cutoff for the markers (none: unfiltered)."""

    trial: Optional[Path] = field(default=None, metadata={"exists": True})
    # A standing static trial (TRC/C3D): the scale step fits segment scale factors and moves
    # the model's markers to it before the IK (kneeexu.body.scale); none: no scaling.
    static: Optional[Path] = field(default=None, metadata={"exists": True})
    # A window [start, end] of the trial itself as the static pose, for a subject filmed with
    # no static trial: a moment of single support with the stance knee near extension.
    static_window: Optional[tuple[float, ...]] = field(default=None, metadata=_q("s"))
    # With a static window: the left leg's registered markers are placed in this window of
    # the trial instead (the left leg's own single support); none: the static window.
    left_window: Optional[tuple[float, ...]] = field(default=None, metadata=_q("s"))
    # false: the static fit finds the pose only and moves the markers; the segments keep the
    # body's proportions (a marker set that does not show the bones' lengths).
    scale: bool = True
    # The trial's lab axes: which of the file's axes points up and which points forward (the
    # way the subject walks). The model's are y up, x forward, z to the right; a C3D lab is
    # often z up. Markers are turned into the model's axes as they are read.
    lab_up: Literal["x", "y", "z", "-x", "-y", "-z"] = "y"
    lab_forward: Literal["x", "y", "z", "-x", "-y", "-z"] = "x"
    # Another tool's IK of the same trial (.mot, degrees), plotted and compared beside ours by
    # coordinate name (subject01: OpenSim's own result).
    reference: Optional[Path] = field(default=None, metadata={"exists": True})
    # The trial's force plates (.mot) and the ExternalLoads file assigning them to the feet:
    # the measured force per foot, written beside the predicted one on the IK's clock. A C3D
    # (the trial itself) needs no ExternalLoads: each loaded span of a plate goes to the foot
    # whose markers lie nearest its centre of pressure (kneeexu.io.grf.plate_foot_loads).
    grf: Optional[Path] = field(default=None, metadata={"exists": True})
    external_loads: Optional[Path] = field(default=None, metadata={"exists": True})
    # An instrumented implant's measured tibial contact loads (a *_contact_loads.csv,
    # kneeexu.io.implant_loads): the forward dynamics' tray-frame forces are scored against
    # them (an implant knee only: geometry.knee gc4_jw).
    implant_loads: Optional[Path] = field(default=None, metadata={"exists": True})
    # A C3D trial's EMG channels and the model muscles each electrode sees ("+" sums several):
    # the forward dynamics writes their on/off timing side by side (emg_timing.*).
    emg: dict[str, str] = field(default_factory=lambda: MappingProxyType({}))
    # The subject's mass: the scaled segments' masses are scaled to it (none: the model's × s³).
    subject_mass: Optional[float] = field(default=None, metadata=_q("t", positive=True))
    walk: NormativeWalk = field(default_factory=NormativeWalk)
    lab: VirtualLab = field(default_factory=VirtualLab)
    marker_map: MarkerMap = field(default_factory=MarkerMap)
    marker_stiffness: float = field(default=10.0, metadata=_q("N/mm", positive=True))
    marker_damping: float = field(default=1.0, metadata=_q("N*s/mm", nonnegative=True))
    max_gap: float = field(default=0.2, metadata=_q("s", nonnegative=True))
    lowpass: Optional[float] = field(default=12.0, metadata=_q("Hz", positive=True))
    start_time: Optional[float] = field(default=None, metadata=_q("s", nonnegative=True))
    end_time: Optional[float] = field(default=None, metadata=_q("s", positive=True))
    step: float = field(default=1e-3, metadata=_q("s", positive=True))
    record_rate: float = field(default=100.0, metadata=_q("Hz", positive=True))
    floor: bool = True
    # An anthropometric body on a measured trial: its skin parts moved to where their lowest
    # reach over the trial is this far below the floor (none: where the body builds them).
    # Markers on shoes, or placed higher than the model's, otherwise leave the feet afloat.
    skin_sink: Optional[float] = field(default=None, metadata=_q("mm", nonnegative=True))
    gravity: bool = True
    # Before the trial's first frame: the fitted first pose runs on at its fitted rate while
    # the floor, gravity and quadriceps tone ramp in from 0; not part of the output.
    lead_in: float = field(default=0.1, metadata=_q("s", nonnegative=True))


@dataclass(frozen=True)
class JointPIDGains:
    """The source's joint torque PID, the same on every torque-driven revolute (thesis §3:
    P 30000, I 1000, D 0.01, no units given; ours assume its mm–N–degree model's). Its Simulink
    derivative filter (N = 100 1/s) is not modelled: see :mod:`kneeexu.mbs.joint_pid`."""

    p: float = field(default=30000.0 / 0.017453292519943295, metadata=_q("N*mm/rad",
                                                                           positive=True))
    i: float = field(default=1000.0 / 0.017453292519943295, metadata=_q("N*mm/rad/s",
                                                                          nonnegative=True))
    d: float = field(default=0.01 / 0.017453292519943295, metadata=_q("N*mm*s/rad",
                                                                        nonnegative=True))


@dataclass(frozen=True)
class Stabiliser:
    """The pelvis stabiliser in forward dynamics: follows the IK's pelvis path, free vertically."""

    stiffness: float = field(default=100.0, metadata=_q("N/mm", nonnegative=True))
    damping: float = field(default=0.5, metadata=_q("N*s/mm", nonnegative=True))
    rotational_stiffness: float = field(default=1000.0 / 0.017453292519943295,
                                        metadata=_q("N*mm/rad", nonnegative=True))
    rotational_damping: float = field(default=50.0 / 0.017453292519943295,
                                      metadata=_q("N*mm*s/rad", nonnegative=True))


@dataclass(frozen=True)
class Fall:
    """When a forward dynamics has stopped walking: the pelvis turned ``pelvis_angle`` away from
    its IK orientation (the stabiliser holds it with only 1 N·m/deg), or sunk ``pelvis_drop``
    below its IK height (it is free vertically). The run stops there, says so and keeps what it
    computed; 0 switches a check off. A body past either has fallen: the solver can carry it on,
    but what it records after is not a walk."""

    pelvis_angle: float = field(default=0.5235987755982988, metadata=_q("rad", nonnegative=True))
    pelvis_drop: float = field(default=250.0, metadata=_q("mm", nonnegative=True))


@dataclass(frozen=True)
class MuscleGains:
    """The right leg's muscle PIDs on length, scaled from each muscle's maximum isometric force
    (the .osim's, Fmax ≈ 0.6 MPa × PCSA): P = Fmax / full_force_error, I = P / integral_time,
    D = P · derivative_time. The source gives no base gains; ours are chosen so that a
    one-joint muscle of 1 kN at a 40 mm moment arm adds P·r² = 14 N·m/deg about its joint, and
    the two or three acting one way at a joint come near the joint PID's 30 N·m/deg (both legs
    then track alike)."""

    full_force_error: float = field(default=2.0, metadata=_q("mm", positive=True))
    integral_time: float = field(default=30.0, metadata=_q("s", positive=True))
    derivative_time: float = field(default=0.005, metadata=_q("s", nonnegative=True))
    # Co-contraction the length PID does not make: muscle name -> the least force it pulls
    # with, as a share of its maximum (the PID's force is raised to it, never lowered).
    tone: dict[str, float] = field(default_factory=lambda: MappingProxyType({}))
    # Muscle name -> factor on its maximum force (its gains follow, P = Fmax /
    # full_force_error): a muscle the walk holds at its maximum, made stronger to test it.
    strength: dict[str, float] = field(default_factory=lambda: MappingProxyType({}))


@dataclass(frozen=True)
class FeedForward:
    """A feed-forward beside the PIDs (:mod:`kneeexu.experiments.gait_feedforward`): ``none``
    (the source's PIDs alone) or ``inverse_dynamics`` (the moments the IK's motion needs under
    the measured plates, the muscles' share by static optimisation). ``lowpass``: the cut-off
    both the motion and the plates' force are filtered at; ``blend``: the fade where a foot
    stands beside the plates (no feed-forward for the joints above it there); ``to``: which
    controllers take it, the right leg's ``muscles`` (the source's proposal), the torque-
    driven ``joints`` and the ``stabiliser`` (the residual the motion and the plates leave on
    the pelvis, as OpenSim's residual actuators carry it: its torque and its horizontal force,
    no vertical force); ``gain``: the share of it they take."""

    kind: Literal["none", "inverse_dynamics"] = "none"
    to: tuple[Literal["muscles", "joints", "stabiliser"], ...] = ("muscles", "joints")
    lowpass: float = field(default=6.0, metadata=_q("Hz", positive=True))
    blend: float = field(default=0.05, metadata=_q("s", nonnegative=True))
    gain: float = field(default=1.0, metadata=_q("1", nonnegative=True))


@dataclass(frozen=True)
class ForwardDynamics:
    """Forward dynamics after the IK: every revolute torque-driven by the joint PID towards the
    IK's angles, the pelvis on the stabiliser, the floor on, the plates never applied.
    ``right_leg``: ``muscles`` (the source's: the ``muscle_joints`` — the right hip, knee and
    ankle — keep only their passive springs and the right leg's muscles drive them by PID on
    length; the right subtalar and toe joints stay torque-driven, as every other joint) or
    ``torques`` (PID on those joints too; an anatomical knee has no revolute to drive, so it
    needs ``muscles``)."""

    right_leg: Literal["muscles", "torques"] = "muscles"
    muscle_joints: tuple[str, ...] = ("hip_r", "knee_r", "ankle_r")
    muscles: MuscleGains = field(default_factory=MuscleGains)
    joints: JointPIDGains = field(default_factory=JointPIDGains)
    stabiliser: Stabiliser = field(default_factory=Stabiliser)
    fall: Fall = field(default_factory=Fall)
    feedforward: FeedForward = field(default_factory=FeedForward)
    step: float = field(default=1e-3, metadata=_q("s", positive=True))
    record_rate: float = field(default=100.0, metadata=_q("Hz", positive=True))
    # The first part of the run, where the feet settle from the IK's contact to the body's own
    # weight, is left out of the ground-force figures.
    settle: float = field(default=0.1, metadata=_q("s", nonnegative=True))


@dataclass(frozen=True)
class GaitFD(GaitIK):
    """The source's gait simulation: the marker-driven IK, then forward dynamics tracking it."""

    fd: ForwardDynamics = field(default_factory=ForwardDynamics)
