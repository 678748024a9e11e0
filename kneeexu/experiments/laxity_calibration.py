"""The whole laxity chain: a virtual lab records a laxity test on a truth knee, the calibration
reads the files back and finds the zero-load lengths from the markers alone.

Truth knee: the model's knee with zero-load lengths the calibration does not see. The source's
premise is that the examiner moves the relaxed knee to the edge of its envelope, where the
bundles take up their slack but carry little load. The truth knee is therefore defined as one
whose every tibiofemoral bundle carries about the calibration target (target_fraction ×
threshold, within the band [(target_fraction − BAND)·threshold, threshold)) at its longest
during the examiner's motion: :func:`truth_knee_l0` finds it with the exact marker paths (no
noise, gaps, artifact or misplacement), and only the noisy files go to the calibration. The
recovery error then measures what the lab's realism costs, per bundle; the band alone allows
about 0.2 mm (Blankevoort toe region, k ≥ 2000 N, 35 → 50 N on a 50 mm bundle).

Recording: the markers sit on the localizers, which the examiner moves (the bone follows through
the soft tissue the marker bushings stand for); the true localizers are misplaced against the
ones the model knows (a random rigid offset of ``misplacement`` mm and ``misplacement_angle``),
skin artifact follows the flexion, noise and dropouts are added, and the lab writes TRC and C3D.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..calibration import SimulationPeaks, calibrate
from ..io.trc import read_trc
from ..knee.model import KneeModel
from ..io.markers import low_pass
from ..virtual_lab.gaps import bridge_gaps
from ..virtual_lab.lab import record
from ..virtual_lab.localizer import misplaced
from ..virtual_lab.realism import Realism
from . import laxity_motion as lm
from .functional_axis import align_to_axis, functional_axis
from .laxity import laxity_parts, localizer_equilibrium, markers_in_femur_frame, replay


# Bundles under (target_fraction - BAND) x threshold are shortened to the target ("tighten"):
# with the target at 0.8, every bundle ends between 35 and 50 N.
BAND = 0.1


def tibia_reference(knee: KneeModel):
    tib = knee.parts.body("tibia")
    return np.asarray(tib.rotation, float), np.asarray(tib.position, float)


def _random_offset(rng, size: float):
    v = rng.normal(size=3)
    return size * v / np.linalg.norm(v)


def true_localizers(knee: KneeModel, lab):
    """The localizers as strapped on in the lab: the nominal ones misplaced at random (seeded)."""
    rng = np.random.default_rng(lab.seed)
    out = []
    for loc in lm.nominal_localizers(tibia_reference(knee)):
        out.append(misplaced(loc, _random_offset(rng, lab.misplacement),
                             np.degrees(_random_offset(rng, lab.misplacement_angle))))
    return tuple(out)


@dataclass
class VirtualTest:
    """A recorded laxity test: model-clock time [s], the exact tibia localizer marker paths in
    the femur frame [mm] (N, 4, 3), the true localizers, the lab recording and its files."""

    time: np.ndarray
    exact_tibia_markers: np.ndarray
    localizers: tuple
    recording: object


def virtual_laxity_test(knee: KneeModel, cfg, out_dir: Path, stem: str = "laxity") -> VirtualTest:
    """Run the examiner's motion and record it as a lab would (TRC, C3D, truth JSON)."""
    motion, lab = cfg.examiner, cfg.lab
    t = np.arange(0.0, lm.total_time(motion) + 0.5 / lab.rate, 1.0 / lab.rate)
    tib_in_femur = lm.examiner_path(t, motion, knee.flexion_axis, tibia_reference(knee))
    femur_lab = lm.femur_in_lab(t, motion)
    femur_loc, tibia_loc = true_localizers(knee, lab)
    poses = {"femur": femur_lab, "tibia": lm.compose(femur_lab, tib_in_femur)}
    realism = Realism(noise_sd=lab.noise_sd, dropout_rate=lab.dropout_rate,
                      dropout_duration=lab.dropout_duration, skin_artifact=lab.skin_artifact,
                      seed=lab.seed)
    driver = 2.0 * lm.flexion_of(t, motion) / motion.max_flexion - 1.0
    rec = record(t, poses, [femur_loc, tibia_loc], rate=lab.rate, realism=realism,
                 driver=driver, out_dir=out_dir, stem=stem)
    r, p = tib_in_femur
    exact = np.einsum("nij,mj->nmi", r, tibia_loc.local()) + p[:, None, :]
    return VirtualTest(t, exact, (femur_loc, tibia_loc), rec)


@dataclass
class PreparedMarkers:
    """What the calibration replays: time [s], tibia markers in the femur frame [mm] (N, 4, 3),
    the tibia localizer after the equilibrium [mm, tibia frame], the equilibrium report and the
    gap report."""

    time: np.ndarray
    tibia_markers: np.ndarray
    tibia_local: np.ndarray
    equilibrium: dict
    gaps: list


def prepare_markers(knee: KneeModel, path: Path, cfg) -> PreparedMarkers:
    """Read a laxity recording (TRC), bridge short gaps, low-pass the markers, express the tibia
    markers in the femur frame (aligned on the model's flexion axis if the scenario says so,
    :mod:`.functional_axis`) and find the tibia localizer's equilibrium placement from the
    mean marker positions over the rest at the start."""
    data, gaps = bridge_gaps(read_trc(path), max_gap=cfg.lab.max_gap)
    data = dataclasses.replace(data, positions=low_pass(data.positions, data.rate,
                                                        cfg.lab.filter_cutoff))
    femur_loc, tibia_loc = lm.nominal_localizers(tibia_reference(knee))
    femur_obs = np.stack([data.marker(n) for n in femur_loc.names], axis=1)
    tibia_obs = np.stack([data.marker(n) for n in tibia_loc.names], axis=1)
    in_femur = markers_in_femur_frame(femur_loc.local(), femur_obs, tibia_obs, femur_loc.names)
    r0, p0 = tibia_reference(knee)
    t = data.time - data.time[0]
    rest = t <= cfg.examiner.rest
    axis_info = None
    if cfg.align_flexion_axis:
        observed = functional_axis(in_femur, tibia_loc.local(), rest)
        in_femur = align_to_axis(in_femur, observed, knee.flexion_axis)
        axis_info = {"point": observed[0].tolist(), "direction": observed[1].tolist()}
    with np.errstate(all="ignore"):  # a marker unseen during the whole rest stays NaN
        still = np.nanmean(in_femur[rest], axis=0)
    at_rest = (still - p0) @ r0  # femur frame -> tibia body frame at the imaging pose
    local, info = localizer_equilibrium(tibia_loc.local(), at_rest, cfg.bushings)
    info["functional_axis_before_alignment"] = axis_info
    return PreparedMarkers(t, in_femur, local, info,
                           [g._asdict() for g in gaps])


def simulator(knee: KneeModel, time_s, markers, local, cfg, log: list | None = None):
    """``simulate(l0) -> SimulationPeaks`` for :func:`kneeexu.calibration.calibrate`."""
    def simulate(l0: dict) -> SimulationPeaks:
        run = replay(knee, l0, time_s, markers, local, cfg.bushings, step=cfg.step)
        if log is not None:
            log.append(run)
        force, length = run.peaks()
        return SimulationPeaks(force, length, run.completed, run.time_reached, run.wall_time)
    return simulate


def bundle_constants(knee: KneeModel):
    """(imaging length, stiffness, eps1) per tibiofemoral bundle."""
    ligs = laxity_parts(knee).ligaments
    return ({g.name: float(g.l0) for g in ligs}, {g.name: float(g.stiffness) for g in ligs},
            {g.name: float(g.eps1) for g in ligs})


def truth_knee_l0(knee: KneeModel, test: VirtualTest, cfg, progress=None):
    """The truth knee's l₀ [mm]: every bundle at the target force at its longest, exact paths."""
    l0, k, e1 = bundle_constants(knee)
    simulate = simulator(knee, test.time, test.exact_tibia_markers, test.localizers[1].local(),
                         cfg)
    return calibrate(simulate, l0, k, e1, method="force_law", threshold=cfg.threshold,
                     target_fraction=cfg.target_fraction, max_iterations=cfg.max_iterations,
                     tighten=True, tighten_below=cfg.target_fraction - BAND,
                     progress=progress)


def run_methods(knee: KneeModel, prepared: PreparedMarkers, cfg, methods=None, *, tighten=False,
                progress=print) -> dict:
    """Calibrate with each method on the same prepared markers: method -> (result, runs)."""
    l0, k, e1 = bundle_constants(knee)
    out = {}
    for method in methods or cfg.methods:
        runs: list = []
        simulate = simulator(knee, prepared.time, prepared.tibia_markers, prepared.tibia_local,
                             cfg, runs)
        started = time.perf_counter()
        result = calibrate(simulate, l0, k, e1, method=method, threshold=cfg.threshold,
                           target_fraction=cfg.target_fraction,
                           max_iterations=cfg.max_iterations,
                           tighten=tighten and method == "force_law",
                           tighten_below=cfg.target_fraction - BAND, progress=progress)
        out[method] = (result, runs, time.perf_counter() - started)
    return out


def recovery_table(truth: dict, found: dict) -> list[dict]:
    """Per bundle: truth l₀, recovered l₀ [mm], error [mm] and [%]."""
    return [{"bundle": b, "truth_l0": truth[b], "recovered_l0": found[b],
             "error_mm": found[b] - truth[b], "error_percent": 100 * (found[b] / truth[b] - 1)}
            for b in truth]


def write_json(path: Path, obj) -> Path:
    path.write_text(json.dumps(obj, indent=2, default=float) + "\n")
    return path
