"""Replay a recorded laxity test on the tibiofemoral knee (the source's chapter 2).

What runs: femur fixed (the femur frame is the global frame), tibia free in 6 DOF, the
tibiofemoral ligament bundles (both ends on femur or tibia: cruciates, collaterals) and the
medial/lateral tibiofemoral contacts; no patella, no menisci (the source calibrates these 12
bundles). Gravity off: the examiner carries the leg.

How the markers drive it (the source's bushings, Table 2.1):

1. The femur markers give the femur's pose in the lab at every frame (least-squares fit of the
   localizer as the model knows it); every tibia marker is expressed in the femur frame.
2. Equilibrium (:func:`localizer_equilibrium`): over the rest at the start (mean marker
   positions), with the tibia at its imaging pose, the tibia localizer takes the pose where its
   body bushing (80 N/mm, rotational part) and four marker bushings (100 N/mm) balance. The source finds it by 10 s of damped dynamics;
   that rest state is the minimum of the springs' energy, found here directly by least squares.
   The localizer is then fixed to the tibia there.
3. Recorded motion: each localizer marker on the tibia is pulled towards its recorded position
   by a soft bushing (10 N/mm, 1 N·s/mm; no torque) whose anchor moves with the record, the
   damper acting on the velocity relative to the marker (:mod:`kneeexu.mbs.marker_bushings`).

Ligament lengths and forces come from the builder's sensors; :func:`peaks` gives each bundle's
maximum force and length over the run for the calibration.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from types import MappingProxyType

import exudyn as exu
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..mbs import SimulationFailed, assemble_system, build, run_dynamic, solver_settings
from ..mbs.marker_bushings import MarkerAnchors, add_marker_bushings
from ..errors import InputError
from ..kinematics.grood_suntay import JointFrames
from ..knee.model import KneeModel
from ..parts import Parts
from ..virtual_lab.rigid_fit import fit_track

FEMUR, TIBIA = "femur", "tibia"


def laxity_parts(knee: KneeModel, l0: dict | None = None) -> Parts:
    """The tibiofemoral subsystem of ``knee``; ``l0`` [mm] replaces bundles' zero-load lengths."""
    keep = {FEMUR, TIBIA}
    l0 = dict(l0 or {})
    parts = knee.parts
    ligaments = tuple(dataclasses.replace(g, l0=float(l0.get(g.name, g.l0)))
                      for g in parts.ligaments if {g.body_a, g.body_b} <= keep)
    unknown = sorted(set(l0) - {g.name for g in ligaments})
    if unknown:
        raise InputError("zero-load lengths given for bundles the laxity model does not have",
                         key="l0", expected="tibiofemoral bundles: "
                         + ", ".join(g.name for g in ligaments), got=unknown)
    return Parts(bodies=tuple(b for b in parts.bodies if b.name in keep),
                     ligaments=ligaments,
                     contact_pairs=tuple(c for c in parts.contact_pairs
                                         if {c.body_a, c.body_b} <= keep))


def tibiofemoral_knee(knee: KneeModel, l0: dict | None = None) -> KneeModel:
    """``knee`` reduced to its tibiofemoral subsystem (:func:`laxity_parts`): no patella,
    menisci or quadriceps (muscle tone only on the tibia); the knee the residual-loop tests
    simulate."""
    parts = laxity_parts(knee, l0)
    used = {c.contact for c in parts.contact_pairs}
    names = {g.name for g in parts.ligaments}
    groups = {b: tuple(m for m in ms if m in names) for b, ms in knee.bundle_groups.items()}
    return dataclasses.replace(
        knee, name=f"{knee.name} (tibiofemoral)", parts=parts,
        contacts=MappingProxyType({k: v for k, v in knee.contacts.items() if k in used}),
        quadriceps=(), tone=tuple(t for t in knee.tone if t.body == TIBIA),
        bundle_groups=MappingProxyType({b: ms for b, ms in groups.items() if ms}),
        wedges=MappingProxyType({}), patellofemoral_contact=None, patellar_element_areas=None,
        meniscus_joints=MappingProxyType({}), meniscal_contacts=MappingProxyType({}),
        tibia_carried=(TIBIA,),
        bundle_imaging_lengths=MappingProxyType({k: v for k, v in
                                                 knee.bundle_imaging_lengths.items()
                                                 if k in groups and groups[k]}))


def tibiofemoral_bundles(knee: KneeModel) -> list[str]:
    return [g.name for g in laxity_parts(knee).ligaments]


def markers_in_femur_frame(femur_local, femur_observed, tibia_observed, names=None):
    """Tibia markers (N, M, 3) [mm] expressed in the femur frame, from the femur localizer's
    per-frame fit. Frames with fewer than 3 femur markers visible come out NaN."""
    r, p, _, ok = fit_track(femur_local, femur_observed, names)
    out = np.einsum("nji,nmj->nmi", r, tibia_observed - p[:, None, :])
    out[~ok] = np.nan
    return out


def localizer_equilibrium(local, observed, bushings) -> tuple[np.ndarray, dict]:
    """Marker positions (M, 3) [mm, body frame] of a localizer after the equilibrium phase:
    the rigid placement (rotation about the cluster centroid, translation) minimising the energy
    of the body–localizer bushing and of the equilibrium marker bushings pulling its markers
    towards ``observed`` (M, 3) [mm, body frame, NaN = not seen]. Also returns the placement
    (translation [mm], rotation [rad]) and the marker residuals [mm]."""
    local = np.asarray(local, float)
    seen = np.all(np.isfinite(observed), axis=1)
    if seen.sum() < 3:
        raise InputError("fewer than 3 localizer markers seen during the rest",
                         key="markers", expected="3 or more visible markers for the equilibrium")
    c = local.mean(axis=0)
    kb, kr = np.sqrt(bushings.body_stiffness), np.sqrt(bushings.body_rotational_stiffness)
    km = np.sqrt(bushings.equilibrium_marker_stiffness)

    def placed(x):
        return Rotation.from_rotvec(x[:3]).apply(local - c) + c + x[3:]

    def residual(x):
        return np.concatenate([kr * x[:3], kb * x[3:],
                               km * (placed(x)[seen] - observed[seen]).ravel()])

    sol = least_squares(residual, np.zeros(6), method="lm", xtol=1e-12, ftol=1e-12)
    moved = placed(sol.x)
    info = {"translation": sol.x[3:].tolist(), "rotation": sol.x[:3].tolist(),
            "marker_residual": np.linalg.norm(moved[seen] - observed[seen], axis=1).tolist()}
    return moved, info


@dataclass
class LaxityRun:
    """One replay: time [s], per bundle length [mm] and force [N] series, the tibia's
    Grood–Suntay coordinates (dict of arrays, rad / mm), whether it completed, the time reached
    [s] and the wall time [s]."""

    time: np.ndarray
    length: dict
    force: dict
    kinematics: dict
    completed: bool
    time_reached: float
    wall_time: float
    message: str = ""

    def peaks(self) -> tuple[dict, dict]:
        """(peak force [N], peak length [mm]) per bundle over what was computed."""
        return ({k: float(np.max(v)) if len(v) else 0.0 for k, v in self.force.items()},
                {k: float(np.max(v)) if len(v) else 0.0 for k, v in self.length.items()})


def replay(knee: KneeModel, l0: dict | None, time_s, tibia_markers, tibia_local, bushings, *,
           step: float, record_period: float | None = None, newton_rel_tol: float = 1e-6,
           max_halvings: int = 2) -> LaxityRun:
    """Drive the tibiofemoral knee with ``tibia_markers`` (N, M, 3) [mm, femur frame] at
    ``time_s`` (N,) [s] through marker bushings on the localizer points ``tibia_local`` (M, 3)
    [mm, tibia frame]. A failed run returns what it computed (completed False)."""
    time_s = np.asarray(time_s, float)
    parts = laxity_parts(knee, l0)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    contacts = {c.contact: knee.contacts[c.contact] for c in parts.contact_pairs}
    handles = build(mbs, parts, contacts=contacts, gravity=(0.0, 0.0, 0.0), assemble=False,
                    contact_coupling="batched")
    tibia = handles[TIBIA]
    attachments = [(str(j), tibia, point) for j, point in enumerate(np.asarray(tibia_local, float))]
    springs = add_marker_bushings(mbs, attachments, bushings.marker_stiffness,
                                  bushings.marker_damping, first=tibia_markers[0])
    assemble_system(mbs, handles)
    anchors = MarkerAnchors(mbs, springs, time_s, np.asarray(tibia_markers, float))

    def pre_step(mbs, t):
        anchors(t)
        return True

    mbs.SetPreStepUserFunction(pre_step)
    span = float(time_s[-1] - time_s[0])
    n = max(1, int(round(span / step)))
    settings = solver_settings(time_s[-1], span / n, start_time=time_s[0],
                               newton_rel_tol=newton_rel_tol,
                               record_period=record_period or 10 * span / n)
    started = time.perf_counter()
    try:
        report = run_dynamic(mbs, settings, handles, max_halvings=max_halvings)
        data, completed, reached, message = report.sensor_data, True, float(time_s[-1]), "ok"
    except SimulationFailed as exc:
        data, completed, reached, message = exc.sensor_data, False, exc.time_reached, str(exc)
    wall = time.perf_counter() - started
    return _collect(knee, parts, data, completed, reached, wall, message)


def _collect(knee, parts, data, completed, reached, wall, message) -> LaxityRun:
    names = [g.name for g in parts.ligaments]
    t = data[f"{names[0]}/length"][:, 0] if names else np.zeros(0)
    length = {g: data[f"{g}/length"][:, 1] for g in names}
    force = {g: data[f"{g}/force"][:, 1] for g in names}
    pos, rot = data[f"{TIBIA}/position"], data[f"{TIBIA}/rotation"]
    kin = {}
    if len(pos):
        tib = parts.body(TIBIA)
        point, direction = knee.flexion_axis
        frames = JointFrames.about_flexion_axis(
            (np.zeros(3), np.eye(3)), (np.asarray(tib.position), np.asarray(tib.rotation)),
            point, direction)
        gs = frames.coordinates(np.zeros(3), np.eye(3), pos[:, 1:4],
                                rot[:, 1:10].reshape(-1, 3, 3)).as_dict()
        kin = {key: np.asarray(v) for key, v in gs.items()}
    return LaxityRun(t, length, force, kin, completed, reached, wall, message)
