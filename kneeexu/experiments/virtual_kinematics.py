"""Measured knee kinematics from a virtual lab: a truth run's tibia path, filmed as markers.

The truth model (a :class:`~.flexion_model.FlexionModel` run, with effects the fitted model is
not told about) moves the tibia; localizer clusters on femur and tibia are recorded by
:func:`kneeexu.virtual_lab.record` with noise, dropouts and soft-tissue artifact, written as TRC
and read back; gaps are bridged, each localizer is fitted per frame to its markers as the model
knows them (its nominal placement), and the tibia's pose in the femur frame gives the
Grood–Suntay channels the model predicts (same frames as
:func:`.flexion_outputs.kinematics`). Frames the fit cannot do stay NaN.

Artifacts beyond the lab's: ``clock_offset`` [s] is added to the measurement clock;
``wobble`` (amplitude [mm], frequency [Hz]) drives the skin artifact with a sinusoid instead of
the flexion (soft tissue ringing: no effect in the library makes it).
"""

from __future__ import annotations

import dataclasses

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.trc import read_trc
from ..kinematics.grood_suntay import JointFrames
from ..residuals import Series
from ..scenario.schema import LabRealism
from ..virtual_lab import Realism, record
from ..virtual_lab.gaps import bridge_gaps
from ..virtual_lab.rigid_fit import fit_track
from . import laxity_motion as lm
from .laxity_calibration import tibia_reference

CHANNEL_UNITS = {"flexion": "rad", "adduction": "rad", "internal_rotation": "rad",
                 "lateral": "mm", "anterior": "mm", "proximal": "mm"}


# The scenario's lab settings (kneeexu.scenario.schema.LabRealism); here with a milder skin
# artifact and no misplaced localizers (the loop's tests hide effects, not misplacement).
DEFAULT_LAB = LabRealism(skin_artifact=0.5, misplacement=0.0, misplacement_angle=0.0, seed=11)
# The residual loop's nothing-hidden controls: the same lab, these seeds (a case filmed with
# one of them would share its artefact with a control).
CONTROL_SEEDS = tuple(range(1001, 1013))


def measure(knee, time, rotation, position, out_dir: Path, *, lab: LabRealism = DEFAULT_LAB,
            clock_offset: float = 0.0, wobble: tuple[float, float] | None = None,
            stem: str = "kinematics") -> dict[str, Series]:
    """Tibial Grood–Suntay channels (internal units, ``tibia_<name>``) measured by the virtual
    lab from the tibia's path (``time`` (N,) [s], ``rotation`` (N, 3, 3), ``position`` (N, 3)
    [mm], femur frame) of ``knee``; the TRC and truth JSON go to ``out_dir``. ``lab``: rate,
    noise, dropouts, skin artifact, gap bridging and seed are used; misplaced localizers are
    not modelled here and refused, as is a low-pass filter (the loop's noise estimate wants
    the raw frames): its ``filter_cutoff`` is ignored."""
    if lab.misplacement > 0 or lab.misplacement_angle > 0:
        raise InputError("virtual kinematics do not misplace localizers", key="lab.misplacement",
                         expected="0 mm and 0 deg", got=(lab.misplacement,
                                                         lab.misplacement_angle))
    time = np.asarray(time, float)
    femur_loc, tibia_loc = lm.nominal_localizers(tibia_reference(knee))
    n = len(time)
    poses = {"femur": (np.repeat(np.eye(3)[None], n, axis=0), np.zeros((n, 3))),
             "tibia": (np.asarray(rotation, float), np.asarray(position, float))}
    skin, driver = lab.skin_artifact, None
    if wobble is not None:
        skin, f = wobble
        driver = np.sin(2.0 * np.pi * f * (time - time[0]))
    elif skin > 0:
        # Skin slides with the flexion: the driver runs −1 (extended) … 1 (most flexed).
        flex = _flexion(knee, poses["tibia"])
        span = max(float(np.ptp(flex)), 1e-9)
        driver = 2.0 * (flex - flex.min()) / span - 1.0
    realism = Realism(noise_sd=lab.noise_sd, dropout_rate=lab.dropout_rate,
                      dropout_duration=lab.dropout_duration, skin_artifact=skin, seed=lab.seed)
    rec = record(time, poses, [femur_loc, tibia_loc], rate=lab.rate, realism=realism,
                 driver=driver, out_dir=out_dir, stem=stem, formats=("trc",))
    data, _ = bridge_gaps(read_trc(rec.paths["trc"]), max_gap=lab.max_gap)
    rf, pf, _, okf = fit_track(femur_loc.local(), _track(data, femur_loc))
    rt, pt, _, okt = fit_track(tibia_loc.local(), _track(data, tibia_loc))
    ok = okf & okt
    # Tibia in the femur frame, from the two fitted localizer poses.
    r_rel = np.einsum("nji,njk->nik", rf[ok], rt[ok])
    p_rel = np.einsum("nji,nj->ni", rf[ok], pt[ok] - pf[ok])
    coords = _frames(knee).coordinates(np.zeros(3), np.eye(3), p_rel, r_rel).as_dict()
    out = {}
    for k, v in coords.items():
        full = np.full(len(data.time), np.nan)
        full[ok] = v
        out[f"tibia_{k}"] = Series(f"tibia_{k}", CHANNEL_UNITS[k],
                                   data.time + float(clock_offset), full)
    return out


def _frames(knee) -> JointFrames:
    point, direction = (np.asarray(v, float) for v in knee.flexion_axis)
    tib = knee.parts.body("tibia")
    return JointFrames.about_flexion_axis(
        (np.zeros(3), np.eye(3)), (np.asarray(tib.position, float),
                                    np.asarray(tib.rotation, float)), point, direction)


def _flexion(knee, tibia_pose) -> np.ndarray:
    r, p = tibia_pose
    return _frames(knee).coordinates(np.zeros(3), np.eye(3), p, r).flexion


def _track(data, localizer) -> np.ndarray:
    return np.stack([data.marker(n) for n in localizer.names], axis=1)


def controls(knee, time, rotation, position, out_dir: Path, *, lab: LabRealism = DEFAULT_LAB,
             seeds=CONTROL_SEEDS) -> list[dict[str, Series]]:
    """Nothing-hidden controls for the residual loop: the lab ``lab`` filming the baseline
    model's own motion (``time``, ``rotation``, ``position`` as :func:`measure`) once per
    seed, each channel set as :func:`measure` returns it. They set the loop's floor and its
    uncertainty (docs/residual_loop_rules.md)."""
    if lab.seed in seeds:
        raise InputError("the lab's seed is one of the controls' seeds", key="lab.seed",
                         expected=f"a seed outside {min(seeds)}..{max(seeds)}", got=lab.seed)
    return [measure(knee, time, rotation, position, Path(out_dir) / f"control_{s}",
                    lab=dataclasses.replace(lab, seed=s), stem=f"control_{s}") for s in seeds]
