"""The marker-driven IK as a study step: a scenario's body described (and scaled to its static
trial), its trial read (or the normative walk filmed), the IK run and its outputs written. Used
by ``scenarios/gait_ik.py`` and, as the first half of a gait simulation, by
``scenarios/gait_normal.py``."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..body import describe_body, model_markers
from ..body.scale import scale_to_static
from ..errors import InputError
from ..io.c3d import read_c3d_plates
from ..io.grf import foot_loads, plate_foot_loads
from ..io.mot import read_mot
from ..knee import describe_knee
from ..scenario.gait_schema import GaitIK
from ..virtual_lab.localizer import Localizer
from . import gait_ik, gait_markers, gait_outputs
from .gait_feet import lowered_skin, with_trial_skin


@dataclass
class IKStudy:
    """What the IK step leaves for what follows: the body (scaled, with its skin), the knee
    description (None without an anatomical knee), the IK result, the generating walk (embedded
    default), the plates per foot (if any) and the subject's mass [t]."""

    model: object
    knee: object
    result: gait_ik.IKResult
    truth: object
    measured: object
    mass: float
    compare: dict


def run_ik_study(sc, path: Path, out_dir: Path, progress=print) -> IKStudy:
    """Run the IK of scenario ``sc`` (read from ``path``) and write its outputs into ``out_dir``
    (a failed IK also writes failure.txt there)."""
    cfg = sc.experiment
    if sc.body is None or not isinstance(cfg, GaitIK):
        raise InputError("a gait scenario needs a body: section and a gait experiment kind",
                         file=path, key="body / experiment.kind", expected="gait_ik or gait_fd")
    if cfg.trial is None and sc.body.model != "anthropometric":
        # A scenario that changes experiment.kind replaces the whole experiment block, so a
        # trial set in the scenario it extends is gone: say so, not "unknown coordinates".
        raise InputError("no experiment.trial: the embedded normative walk is made for the "
                         "anthropometric body, this body is an .osim model", file=path,
                         key="experiment.trial", expected="a marker trial (.trc/.c3d); a "
                         "scenario that changes experiment.kind must repeat the trial keys")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    model = describe_body(sc.body, name=sc.name)
    localizers = model_markers(model)
    if cfg.static is not None and cfg.static_window is not None:
        raise InputError("a static trial and a static window of the trial: one or the other",
                         file=path, key="experiment.static_window",
                         expected="static or static_window")
    if cfg.static_window is not None and cfg.trial is None:
        raise InputError("a static window needs a trial to take it from", file=path,
                         key="experiment.static_window", expected="experiment.trial")
    if cfg.marker_map.register and cfg.static is None and cfg.static_window is None:
        raise InputError("registered markers are placed by a static pose", file=path,
                         key="experiment.marker_map.register",
                         expected="experiment.static or experiment.static_window")
    if ((cfg.lab_up, cfg.lab_forward) != ("y", "x") and cfg.grf is not None
            and Path(cfg.grf).suffix.lower() != ".c3d"):
        raise InputError("the plates of a .mot are read in OpenSim's axes; turning only the "
                         "markers would set them apart", file=path, key="experiment.grf",
                         expected="lab_up y and lab_forward x with a plates file")
    if cfg.left_window is not None and cfg.static_window is None:
        raise InputError("a left window goes with a static window", file=path,
                         key="experiment.left_window", expected="experiment.static_window")
    if cfg.static is not None or cfg.static_window is not None:
        model, localizers = _static_fit(cfg, model, localizers, progress)
    truth = None
    if cfg.trial is None:
        filmed = gait_markers.film_normative_walk(model, localizers, cfg, out_dir / "lab")
        trial = filmed.recording.paths["trc"]   # read back as a user's trial would be
        truth = filmed.walk
        progress(f"normative walk: stride {filmed.walk.stride:.0f} mm, "
                 f"{filmed.walk.speed / 1000:.2f} m/s, filmed at {cfg.lab.rate:g} Hz -> {trial}")
    else:
        trial = cfg.trial
    data = gait_markers.read_markers(trial, cfg)
    pairing = gait_markers.pair_markers(gait_markers.model_markers(localizers), data,
                                        cfg.marker_map, file=trial)
    targets = gait_markers.prepare_targets(data, pairing.columns, cfg)
    progress(f"{len(pairing.model)} markers driven; "
             f"{len(targets.off)} span(s) switched off; trial markers unused: "
             f"{', '.join(pairing.unmatched_trial) or 'none'}")
    if cfg.skin_sink is not None and sc.body.model == "osim":
        raise InputError("skin_sink is the anthropometric body's; an .osim body's skin "
                         "sinks by body.osim_feet.sink", file=path,
                         key="experiment.skin_sink", expected="body.osim_feet.sink")
    if cfg.floor and sc.body.model == "osim":
        model = with_trial_skin(model, sc.body, pairing, data, cfg, progress)
        progress(model.notes[-1])
    elif cfg.skin_sink is not None:
        if cfg.trial is None:
            raise InputError("skin_sink places the feet on a measured trial's floor", file=path,
                             key="experiment.skin_sink", expected="experiment.trial")
        model = lowered_skin(model, pairing, data, cfg, cfg.skin_sink, progress)
        progress(model.notes[-1])
    knee = describe_knee(sc) if any(j.kind == "knee" for j in model.joints) else None
    result = gait_ik.run(model, pairing, targets, cfg, knee=knee, solver=sc.solver,
                         scenario=sc, progress=progress)
    reference = read_mot(cfg.reference) if cfg.reference is not None else None
    measured = None
    if cfg.grf is not None and Path(cfg.grf).suffix.lower() == ".c3d":
        measured = _c3d_plates(cfg, sc.body, pairing, data)
        progress("plates: " + "; ".join(f"foot {s} on {', '.join(p) or 'none'}"
                                        for s, p in measured.plates.items()))
    elif cfg.grf is not None:
        if cfg.external_loads is None:
            raise InputError("experiment.grf needs the ExternalLoads file assigning its plates",
                             file=path, key="experiment.external_loads")
        measured = foot_loads(cfg.grf, cfg.external_loads)
    mass = (cfg.subject_mass or sum(s.mass for s in model.segments.values())
            if sc.body.model == "osim" else sc.body.mass)
    out = gait_outputs.write_outputs(out_dir, result, truth, body_mass=mass,
                                     reference=reference, measured=measured)
    if not result.completed:
        (out_dir / "failure.txt").write_text(result.message + "\n", encoding="utf-8")
        progress(f"FAILED: {result.message}")
    against = "truth" if truth is not None else "the reference IK"
    for name, (rms, mx) in out["compare"].items():
        progress(f"  {name:18s} RMS {rms:5.2f} deg, max {mx:5.2f} deg vs {against}")
    return IKStudy(model, knee, result, truth, measured, mass, out["compare"])


def _c3d_plates(cfg, body, pairing, data):
    """The C3D's plates per foot, each loaded span given to the foot whose markers (those on
    its rear-foot and toe segments) lie nearest its centre of pressure."""
    feet = {}
    for side in ("r", "l"):
        segments = {f"rear_foot_{side}", f"toes_{side}",
                    body.osim_feet.rear_foot.format(side=side),
                    body.osim_feet.toes.format(side=side)}
        cols = [data.names.index(c) for m, c in zip(pairing.model, pairing.columns)
                if m.segment in segments]
        if not cols:
            raise InputError(f"no marker on the {side} foot to assign the plates by",
                             file=cfg.grf, key="experiment.grf",
                             expected="trial markers driving each foot's segments")
        feet[side] = (data.time, data.positions[:, cols, :])
    return plate_foot_loads(read_c3d_plates(cfg.grf),
                            gait_markers.lab_rotation(cfg.lab_up, cfg.lab_forward), feet)


def _static_fit(cfg, model, localizers, progress):
    """The scale step on the static trial or the trial's static window, then the left leg's
    registered markers placed in the left window (the pose only, on the body just fitted):
    the scaled body and its markers, the unused ones kept as scaled, never driven."""
    source = cfg.static if cfg.static is not None else cfg.trial
    everything = gait_markers.read_markers(source, cfg)
    frames = everything
    if cfg.static_window is not None:
        frames = gait_markers.window(everything, cfg.static_window, file=source,
                                     key="experiment.static_window")
    static = gait_markers.static_positions(frames, cfg.marker_map)
    # An unused marker the static trial does not show takes no part in the fit; one it shows
    # (an epicondyle the walk hides) is fitted and moved as any other.
    unused = set(cfg.marker_map.unused)
    absent = {n for n in unused if n not in static}
    fitted = [Localizer(loc.name, loc.body, {n: loc.markers[n] for n in loc.names
                                             if n not in absent})
              for loc in localizers if set(loc.names) - absent]
    register = dict(cfg.marker_map.register)
    on_left = {n: seg for n, seg in register.items() if seg.endswith("_l")}
    if cfg.left_window is not None:
        register = {n: seg for n, seg in register.items() if n not in on_left}
    fit = scale_to_static(model, fitted, static, cfg.subject_mass, file=source,
                          register=register, fit_factors=cfg.scale)
    if cfg.left_window is not None and on_left:
        second = gait_markers.static_positions(
            gait_markers.window(everything, cfg.left_window, file=source,
                                key="experiment.left_window"), cfg.marker_map)
        # The pose there from the aliased markers only, as in the first window: the clusters
        # registered there (the right leg's, now in swing) would pull the fit, which starts
        # from the build pose, into a wrong minimum (23 mm RMS over the trial, measured).
        aliased = [Localizer(loc.name, loc.body, {n: loc.markers[n] for n in loc.names
                                                  if n not in register})
                   for loc in fit.localizers if set(loc.names) - set(register)]
        other = scale_to_static(fit.body, aliased, second, file=source, register=on_left,
                                fit_factors=False)
        placed = [Localizer(f"{loc.name}_left_window", loc.body,
                            {n: loc.markers[n] for n in loc.names if n in on_left})
                  for loc in other.localizers if set(loc.names) & set(on_left)]
        fit = dataclasses.replace(fit, localizers=fit.localizers + placed)
        progress(f"left leg's markers placed at {cfg.left_window[0]:g}-"
                 f"{cfg.left_window[1]:g} s (the pose fitted there: marker RMS "
                 f"{other.rms:.1f} mm)")
    kept = [Localizer(f"{loc.name}_unused", loc.body,
                      {n: tuple(fit.factors.get(loc.body, 1.0) * np.asarray(loc.markers[n]))
                       for n in loc.names if n in absent})
            for loc in localizers if set(loc.names) & absent]
    what = (source.name if cfg.static is not None else
            f"{source.name} {cfg.static_window[0]:g}-{cfg.static_window[1]:g} s")
    progress(f"scaled to {what}: marker RMS {fit.rms:.1f} mm before moving "
             f"the markers; factors " + ", ".join(f"{k} {v:.3f}"
                                                  for k, v in fit.factors.items()))
    return fit.body, fit.localizers + kept
