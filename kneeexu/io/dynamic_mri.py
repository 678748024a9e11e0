"""Dynamic-MRI knee kinematics of the Lenhart 2015 subject and the experiments that produced them.

Data: ``../shared/data/jam_healthy_knee`` (Lenhart et al. 2015, Ann Biomed Eng 43:2675;
jam-resources, Apache-2.0). Cyclic knee flexion-extension at 0.5 Hz under three loadings:

================  =====================  ==================================
condition         experiment (input)     measured kinematics
================  =====================  ==================================
``passive``       ``kfec_halfhz.mot``    ``passive_body_transformations.sto``
``inertia``       ``kfec_inertia.mot``   ``inertia_body_transformations.sto``
``elastic``       ``kfec_elastic.mot``   ``elastic_body_transformations.sto``
================  =====================  ==================================

**Experiment files** (``.mot``, 501 rows, 0-5 s, angles in degrees although the header has no
``inDegrees``): ``knee_flex_r`` holds 5 deg for 1 s, then two cycles 25 - 20·cos(π(t - 1)) deg
(5 -> 45 -> 5 deg, period 2 s); ``ankle_flex_r`` -20 deg. The external load is OpenSim's
``ExternalForce`` on body ``tibia_r``, force and point expressed in ``tibia_r`` (as in
jam-resources' ``exampleValidationHealthyKnee.m``): force ``tibia_r_force_v*`` [N], point
``tibia_r_force_p*`` [m], torque ``tibia_r_torque_*`` [N·m] (all zero). ``tibia_r`` is welded to
``tibia_proximal_r`` (kneeexu's ``tibia`` body) 6 mm anterior with the same axes: see
:func:`tibia_r_in_tibia` and :meth:`DynamicMriInput.in_frame`.

**Kinematics files** (``.sto``): per row the 4×4 homogeneous transforms (``<body>_T11`` ..
``<body>_T44``, row-major) of ``femur_distal_r``, ``tibia_proximal_r`` and ``patella_r``: each
maps that body's frame to the MRI image frame (x_image = R·x_body + p, p in metres). These
are the same rigid bodies as kneeexu's Lenhart ``femur``, ``tibia`` and ``patella``
(:data:`kneeexu.knee.geometry.LENHART_BODIES`). The ``time`` column holds the frame number
1..60; the header's ``nRows=48`` is stale (60 rows). The 60 frames are one motion cycle
(period fit: best at 60 frames, frame 60 runs smoothly into frame 1), i.e. one frame per
2 s / 60 = 33.3 ms of the 0.5 Hz cycle.

**Time base** of :func:`read_kinematics`: t = ``peak_time`` + (k - k_peak)·period/n for frame
k (0-based), k_peak being the maximum of the first harmonic of the measured tibiofemoral
flexion (closed form, the least-squares cosine over one cycle), shifted by whole periods so
that the first frame lies in [``peak_time`` - period/2, ``peak_time`` + period/2). With the
defaults the measured maximum flexion falls on the experiment's t = 2 s and all frames lie
within the experiment's 1-5 s cycles, so model outputs of a run driven by the matching
``.mot`` can be compared at the measured times directly.

**Grood–Suntay coordinates** are those of
:func:`kneeexu.experiments.flexion_outputs.kinematics` (same frames, channel names and signs),
built by :func:`model_frames` from the knee geometry's imaging pose and flexion axis, and
applied to the measured body poses (any common image frame: the coordinates are relative).
Zero is the model's imaging pose (smith2019.osim joint defaults), not full extension of the
subject in the scanner.

**Data quality** (checked in ``tests/io/test_dynamic_mri.py``): tibiofemoral poses of all
three files and the patella of ``passive`` and ``inertia`` are smooth and physiological; the
``elastic`` patella is plausible only in frames 1-5 and then tilts up to 175 deg and shifts up
to 63 mm laterally (a tracking failure): :attr:`MeasuredKinematics.plausible` flags such frames
and :meth:`MeasuredKinematics.series` leaves them out.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..kinematics.grood_suntay import JointFrames
from ..units import from_internal, to_internal
from .mot import read_mot

__all__ = ["CONDITIONS", "BODIES", "DynamicMriInput", "MeasuredKinematics", "read_experiment",
           "read_kinematics", "read_condition", "model_frames", "tibia_r_in_tibia",
           "channel_name", "PLAUSIBLE"]

# condition -> (experiment .mot, measured .sto), file names in jam_healthy_knee.
CONDITIONS = {
    "passive": ("kfec_halfhz.mot", "passive_body_transformations.sto"),
    "inertia": ("kfec_inertia.mot", "inertia_body_transformations.sto"),
    "elastic": ("kfec_elastic.mot", "elastic_body_transformations.sto"),
}

# OpenSim body in the .sto -> kneeexu body.
BODIES = {"femur_distal_r": "femur", "tibia_proximal_r": "tibia", "patella_r": "patella"}

# Experiment clock (kfec_*.mot): 1 s hold, then cycles of 2 s whose flexion peaks at 2 s, 4 s.
CYCLE_PERIOD = 2.0  # s
PEAK_TIME = 2.0  # s

# A pose counts as plausible if |adduction| and |internal_rotation| (patella: spin, tilt) stay
# within 20 deg and |lateral| within 15 mm: far outside what a healthy knee does in 0-60 deg.
PLAUSIBLE = {"angle": np.radians(20.0), "lateral": 15.0}

_ANGLE_NAMES = {"tibia": {}, "patella": {"adduction": "spin_medial",
                                         "internal_rotation": "tilt_medial"}}
_ANGLES = ("flexion", "adduction", "internal_rotation")


def channel_name(body: str, coordinate: str) -> str:
    """The channel name flexion_outputs uses, e.g. ('patella', 'adduction') -> patella_spin_medial."""
    return f"{body}_{_ANGLE_NAMES[body].get(coordinate, coordinate)}"


def _column(table, name, path, expected):
    if name not in table.columns:
        raise InputError(f"missing column '{name}'", file=path, key=name, expected=expected)
    return table.columns[name]


def _xyz(table, prefix, path, what, required):
    names = [f"{prefix}{a}" for a in "xyz"]
    present = [n in table.columns for n in names]
    if not any(present) and not required:
        return None
    missing = next(n for n, p in zip(names, present) if not p) if not all(present) else None
    if missing:
        raise InputError(f"missing column '{missing}'", file=path, key=missing,
                         expected=f"{what}: columns {', '.join(names)}")
    return np.column_stack([table.columns[n] for n in names])


# -- experiment ---------------------------------------------------------------------------

@dataclass(frozen=True)
class DynamicMriInput:
    """A dynamic-MRI experiment: prescribed angles and the external load on the shank.

    ``time`` [s] (n,); ``knee_flexion``, ``ankle_flexion`` [rad] (n,), OpenSim's
    ``knee_flex_r`` (flexion positive) and ``ankle_flex_r`` (dorsiflexion positive);
    ``force`` [N], ``torque`` [N·mm] (n, 3) and ``point`` [mm] (n, 3) or None, all expressed in
    body ``frame`` (``tibia_r`` as read: x anterior, y superior along the shank, z lateral). The
    torque is a free moment; the force acts at ``point``.
    """

    source: str
    time: np.ndarray
    knee_flexion: np.ndarray
    ankle_flexion: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    point: np.ndarray | None
    frame: str = "tibia_r"

    def in_frame(self, rotation, translation, frame: str) -> "DynamicMriInput":
        """The load expressed in another frame of the same body, given ``frame``'s pose of the
        current one: x_new = rotation @ x_current + translation [mm] (e.g. :func:`tibia_r_in_tibia`)."""
        r, t = np.asarray(rotation, float), np.asarray(translation, float)
        point = None if self.point is None else self.point @ r.T + t
        return replace(self, force=self.force @ r.T, torque=self.torque @ r.T, point=point,
                       frame=frame)

    def moment_about(self, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Resultant moment [N·mm] (n, 3) of the load about ``origin`` [mm, ``frame``]."""
        if self.point is None:
            return self.torque.copy()
        return self.torque + np.cross(self.point - np.asarray(origin, float), self.force)


def read_experiment(path) -> DynamicMriInput:
    """Read a ``kfec_*.mot`` experiment file (see the module docstring) in internal units.

    Required columns: ``knee_flex_r``, ``ankle_flex_r`` (deg unless the header says
    ``inDegrees=no``) and ``tibia_r_force_vx/vy/vz`` [N]; optional, all three or none:
    ``tibia_r_force_px/py/pz`` [m] and ``tibia_r_torque_x/y/z`` [N·m] (zero when absent).
    """
    path = Path(path)
    table = read_mot(path, strict=False)
    angle_unit = "rad" if table.in_degrees is False else "deg"
    knee = _column(table, "knee_flex_r", path, f"knee flexion [{angle_unit}]")
    ankle = _column(table, "ankle_flex_r", path, f"ankle flexion [{angle_unit}]")
    force = _xyz(table, "tibia_r_force_v", path, "external force on tibia_r [N]", True)
    point = _xyz(table, "tibia_r_force_p", path, "force point in tibia_r [m]", False)
    torque = _xyz(table, "tibia_r_torque_", path, "external torque on tibia_r [N*m]", False)
    return DynamicMriInput(
        source=str(path), time=table.time.copy(),
        knee_flexion=to_internal(knee, angle_unit), ankle_flexion=to_internal(ankle, angle_unit),
        force=to_internal(force, "N"),
        torque=np.zeros_like(force) if torque is None else to_internal(torque, "N*m"),
        point=None if point is None else to_internal(point, "m"))


def tibia_r_in_tibia(osim=None) -> tuple[np.ndarray, np.ndarray]:
    """Pose (rotation, translation [mm]) of OpenSim's ``tibia_r`` in ``tibia_proximal_r`` (=
    kneeexu's tibia body) from the weld joint of ``lenhart2015.osim`` (default: the shared
    copy): identity and (6, 0, 0) mm."""
    from ..paths import jam_knee_dir
    from .osim import read_osim
    from .osim_joints import child_pose_in_parent_body

    path = Path(osim) if osim is not None else jam_knee_dir() / "lenhart2015.osim"
    model = read_osim(path)
    for joint in model.joints.values():
        if joint.parent.body == "tibia_proximal_r" and joint.child.body == "tibia_r":
            return child_pose_in_parent_body(joint)
        if joint.parent.body == "tibia_r" and joint.child.body == "tibia_proximal_r":
            r, t = child_pose_in_parent_body(joint)
            return r.T, -r.T @ t
    raise InputError("no joint between tibia_proximal_r and tibia_r", file=path,
                     expected="a joint with parent and child tibia_proximal_r, tibia_r")


# -- kinematics -----------------------------------------------------------------------------

@dataclass(frozen=True)
class MeasuredKinematics:
    """Measured dynamic-MRI kinematics, internal units.

    ``frame`` (n,): the file's frame numbers; ``time`` [s] (n,) on the experiment clock (module
    docstring); ``phase`` (n,) in [0, 1): cycle fraction since the last flexion minimum of the
    experiment (0 = 5 deg, 0.5 = 45 deg); ``peak_frame``: fitted frame index (0-based, may be
    fractional) of maximum flexion. ``poses``: kneeexu body -> (position [mm] (n, 3),
    rotation body -> image (n, 3, 3)). ``coordinates``: channel name (as
    :func:`kneeexu.experiments.flexion_outputs.collect`) -> values [rad or mm] (n,).
    ``plausible``: body -> (n,) bool (:data:`PLAUSIBLE`); ``notes``: what is off.
    """

    source: str
    frame: np.ndarray
    time: np.ndarray
    phase: np.ndarray
    peak_frame: float
    poses: dict
    coordinates: dict
    plausible: dict
    notes: tuple[str, ...] = field(default=())

    def unit(self, name: str) -> str:
        """Output unit of channel ``name``: deg for angles, mm for translations."""
        return "mm" if name.rsplit("_", 1)[-1] in ("lateral", "anterior", "proximal") else "deg"

    def channels(self) -> list:
        """``time`` and every coordinate as :class:`kneeexu.results.Channel` (deg / mm out)."""
        from ..results import Channel

        return [Channel("time", "s", self.time)] + [
            Channel(k, self.unit(k), v) for k, v in self.coordinates.items()]

    def series(self, mask_implausible: bool = True) -> dict:
        """Coordinates as :class:`kneeexu.residuals.Series` in deg / mm on :attr:`time`, for
        :func:`kneeexu.residuals.compare`; implausible frames are NaN gaps unless asked not to."""
        from ..residuals import Series

        out = {}
        for k, v in self.coordinates.items():
            v = from_internal(v, self.unit(k))
            if mask_implausible:
                v = np.where(self.plausible[k.split("_", 1)[0]], v, np.nan)
            out[k] = Series(k, self.unit(k), self.time, v)
        return out


def model_frames(geometry=None) -> dict[str, JointFrames]:
    """The Grood–Suntay frames of :func:`kneeexu.experiments.flexion_outputs.kinematics` for a
    knee geometry (default: the Lenhart 2015 knee): tibia about the flexion axis through its
    point, patella about the flexion direction through the patella origin, both aligned with
    the femur at the imaging pose. ``geometry`` needs ``reference_poses`` and ``flexion_axis``."""
    if geometry is None:
        from ..knee.geometry import lenhart2015

        geometry = lenhart2015()
    poses = {b: (np.asarray(p.translation, float), np.asarray(p.rotation, float))
             for b, p in geometry.reference_poses.items()}
    point, direction = (np.asarray(v, float) for v in geometry.flexion_axis)
    femur = poses["femur"]
    return {"tibia": JointFrames.about_flexion_axis(femur, poses["tibia"], point, direction),
            "patella": JointFrames.about_flexion_axis(femur, poses["patella"],
                                                      poses["patella"][0], direction)}


def _transforms(table, path, body):
    cols = [[_column(table, f"{body}_T{i}{j}", path, f"the 4x4 transform of {body}, "
                     f"columns {body}_T11 .. {body}_T44") for j in range(1, 5)] for i in range(1, 5)]
    t = np.moveaxis(np.array(cols, float), 2, 0)  # (n, 4, 4)
    if not np.all(np.isfinite(t)):
        raise InputError(f"non-finite value in the transform of {body}", file=path,
                         key=f"{body}_T11..T44", expected="finite numbers")
    r = t[:, :3, :3]
    err = np.abs(np.swapaxes(r, 1, 2) @ r - np.eye(3)).max(axis=(1, 2))
    bad = np.flatnonzero((err > 1e-4) | (np.linalg.det(r) < 0)
                         | (np.abs(t[:, 3] - [0, 0, 0, 1]).max(axis=1) > 1e-9))
    if len(bad):
        raise InputError(f"row {bad[0] + 1}: {body} transform is not a rigid motion", file=path,
                         key=f"{body}_T11..T44",
                         expected="an orthonormal rotation (det +1) and last row 0 0 0 1")
    return to_internal(t[:, :3, 3], "m"), r.copy()


def _peak_frame(k: np.ndarray, flexion: np.ndarray, n_cycle: float) -> float:
    """Frame index where the first harmonic (period ``n_cycle`` frames) of ``flexion`` peaks."""
    z = np.sum(flexion * np.exp(-2j * np.pi * k / n_cycle))
    return float((-np.angle(z) * n_cycle / (2 * np.pi)) % n_cycle)


def read_kinematics(path, frames: dict[str, JointFrames] | None = None, *,
                    frames_per_cycle: int | None = None, period: float = CYCLE_PERIOD,
                    peak_time: float = PEAK_TIME) -> MeasuredKinematics:
    """Read a ``*_body_transformations.sto`` into poses [mm], time [s] and Grood–Suntay
    coordinates (see the module docstring).

    ``frames``: {"tibia": JointFrames, "patella": JointFrames} in the kneeexu body frames
    (default :func:`model_frames` of the Lenhart knee). ``frames_per_cycle`` (default: the
    number of rows) frames span one ``period`` [s]; the fitted flexion peak is put at
    ``peak_time`` [s].
    """
    path = Path(path)
    table = read_mot(path, strict=False)  # the JAM files say nRows=48 but hold 60 rows
    frame = table.time.copy()
    if (len(frame) < 3 or not np.allclose(frame, np.round(frame))
            or not np.all(np.diff(frame) > 0)):
        raise InputError("the time column must hold increasing frame numbers", file=path,
                         key="time", expected="integers 1, 2, ... (at least 3 frames)")
    n_cycle = float(frames_per_cycle or len(frame))
    poses = {ours: _transforms(table, path, body) for body, ours in BODIES.items()}
    frames = model_frames() if frames is None else frames

    coords, plausible = {}, {}
    pf, rf = poses["femur"]
    for body in ("tibia", "patella"):
        q = frames[body].coordinates(pf, rf, *poses[body]).as_dict()
        for k, v in q.items():
            coords[channel_name(body, k)] = v
        plausible[body] = ((np.abs(q["adduction"]) <= PLAUSIBLE["angle"])
                           & (np.abs(q["internal_rotation"]) <= PLAUSIBLE["angle"])
                           & (np.abs(q["lateral"]) <= PLAUSIBLE["lateral"]))

    k = frame - frame[0]
    k_peak = _peak_frame(k, coords["tibia_flexion"], n_cycle)
    dt = period / n_cycle
    # The first frame's time: congruent to peak_time - k_peak·dt, in [peak - T/2, peak + T/2).
    t0 = peak_time - period / 2 + (period / 2 - k_peak * dt) % period
    time = t0 + k * dt
    phase = ((time - peak_time) / period + 0.5) % 1.0

    notes = []
    for body, ok in plausible.items():
        if not ok.all():
            bad = frame[~ok].astype(int)
            notes.append(f"{path.name}: {body} pose implausible in {len(bad)} of {len(ok)} frames "
                         f"({bad[0]}..{bad[-1]}): |angles| > 20 deg or |lateral| > 15 mm "
                         f"(a tracking failure, not knee motion)")
    return MeasuredKinematics(str(path), frame, time, phase, k_peak, poses, coords, plausible,
                              tuple(notes))


def read_condition(condition: str, data_dir=None, frames=None):
    """(experiment, kinematics) of one of :data:`CONDITIONS` from ``data_dir`` (default the
    shared jam_healthy_knee folder)."""
    from ..paths import jam_knee_dir

    if condition not in CONDITIONS:
        raise InputError(f"unknown dynamic-MRI condition '{condition}'", key="condition",
                         expected="one of " + ", ".join(CONDITIONS), got=condition)
    d = Path(data_dir) if data_dir is not None else jam_knee_dir()
    mot, sto = CONDITIONS[condition]
    return read_experiment(d / mot), read_kinematics(d / sto, frames)
