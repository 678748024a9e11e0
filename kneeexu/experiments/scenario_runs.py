"""One scenario run per experiment kind, as the scenario scripts and the sweeps both run it.

Each function takes a validated scenario, the file it came from and its run folder (the
resolved scenario already written there), writes the kind's outputs and returns its headline
figures: ``[Figure(name, value, unit)]`` in output units, the numbers a sweep tabulates and
plots over its swept values. A run that fails inside keeps what it computed where its kind
keeps it (``failure.txt`` and the data until then) and still returns its figures, with
``completed`` 0.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..units import from_internal


@dataclass(frozen=True)
class Figure:
    name: str
    value: float
    unit: str


def passive_flexion(sc, path: Path, run_dir: Path, progress=print) -> list[Figure]:
    from ..knee import describe_knee
    from ..mbs.solver import SimulationFailed
    from . import flexion_outputs, passive_targets
    from . import passive_flexion as pf

    knee = describe_knee(sc)
    try:
        result = pf.run(knee, sc, progress=progress, run_dir=run_dir)
    except SimulationFailed as exc:  # the run wrote its data so far: say how far it got
        exc.figures = [Figure("completed", 0.0, "1")] + _flexion_ranges(
            run_dir / "passive_flexion.csv")
        raise
    out = flexion_outputs.collect(result)
    flexion_outputs.write_outputs(run_dir, out, sc.name)
    ch = {c.name: c.values for c in out.channels}
    figures = [Figure("completed", 1.0, "1")]  # a failed flexion raises, its data kept
    figures += _flexion_ranges(run_dir / "passive_flexion.csv")
    if np.degrees(np.max(ch["flexion_prescribed"], initial=0.0)) >= 90.0 - 1e-6:
        figures += [Figure(c.name, c.value, c.unit) for c in passive_targets.evaluate(ch)]
    return figures


def _flexion_ranges(csv: Path) -> list[Figure]:
    """How far a flexion got, and each tibial coordinate's range after the settle: what a
    sweep compares between points, finished or failed."""
    from ..results import read_table

    if not csv.is_file():
        return []
    table = read_table(csv)
    time_s = table["time"][1]
    flexion_unit, flexion = table["flexion_prescribed"]
    # After the settle: from where the prescribed flexion first moves (the whole run if never)
    moving = np.flatnonzero(np.abs(flexion) > 1e-9)
    after = slice(max(int(moving[0]) - 1, 0) if len(moving) else 0, None)
    figures = [Figure("time_reached", float(time_s[-1]), "s"),
               Figure("flexion_reached", float(np.max(flexion)), flexion_unit)]
    for name in ("tibia_internal_rotation", "tibia_adduction", "tibia_lateral",
                 "tibia_anterior"):
        if name in table:
            unit, v = table[name]
            figures += [Figure(f"{name}_max", float(np.max(v[after])), unit),
                        Figure(f"{name}_min", float(np.min(v[after])), unit)]
    return figures


def laxity_envelope(sc, path: Path, run_dir: Path, progress=print) -> list[Figure]:
    from ..knee import describe_knee
    from ..scenario.laxity_schema import LaxityEnvelope
    from . import laxity_envelope as le
    from . import laxity_envelope_outputs as leo

    if not isinstance(sc.experiment, LaxityEnvelope):
        raise InputError("this runs laxity envelopes", file=path, key="experiment.kind",
                         expected="laxity_envelope")
    t0 = time.perf_counter()
    knee = describe_knee(sc)
    results = le.run(knee, sc, progress=progress, run_dir=run_dir)
    comparisons = leo.write_outputs(
        run_dir, results, name=sc.name, knee=f"{knee.source} ({knee.name})", exp=sc.experiment,
        wall_time=time.perf_counter() - t0)
    judged = [c for c in comparisons if c.inside is not None]
    figures = [Figure("runs_completed", float(sum(r.completed for r in results)), "1"),
               Figure("runs", float(len(results)), "1"),
               Figure("corridors_inside", float(sum(bool(c.inside) for c in judged)), "1"),
               Figure("corridors_judged", float(len(judged)), "1")]
    for c in comparisons:
        k = c.corridor
        sign = "+" if k.direction > 0 else "-"
        unit = leo.UNIT[k.kind]
        name = f"{k.kind}{sign}_{math.degrees(k.flexion):.0f}deg_{k.measure}"
        value = from_internal(c.ours, unit) if math.isfinite(c.ours) else math.nan
        figures.append(Figure(name, float(value), unit))
    return figures


def gait_ik(sc, path: Path, run_dir: Path, progress=print) -> list[Figure]:
    from .gait_ik_study import run_ik_study

    if type(sc.experiment).__name__ != "GaitIK":
        raise InputError("this runs experiment kind gait_ik", file=path,
                         key="experiment.kind", got=type(sc.experiment).__name__)
    ik = run_ik_study(sc, path, run_dir, progress)
    # RMS against the walk's truth (embedded default) or the trial's reference IK.
    return [Figure("completed", float(ik.result.completed), "1")] + [
        Figure(f"ik_rms_{k}", float(rms), "deg") for k, (rms, _) in ik.compare.items()]


def gait_fd(sc, path: Path, run_dir: Path, progress=print) -> list[Figure]:
    from . import gait_fd as fd_run
    from .gait_fd_outputs import write_fd_outputs
    from .gait_ik_study import run_ik_study

    if type(sc.experiment).__name__ != "GaitFD":
        raise InputError("this runs experiment kind gait_fd", file=path,
                         key="experiment.kind", got=type(sc.experiment).__name__)
    # What is scored after the forward dynamics is read and checked before it.
    implant = _implant_loads(sc, path)
    emg = _emg_channels(sc, path)
    if sc.experiment.fd.feedforward.kind != "none" and sc.experiment.grf is None:
        raise InputError("an inverse-dynamics feed-forward needs the trial's plates", file=path,
                         key="experiment.fd.feedforward.kind",
                         expected="none, or experiment.grf", got=sc.experiment.fd.feedforward.kind)
    t0 = time.perf_counter()
    ik = run_ik_study(sc, path, run_dir / "ik", progress)
    progress(f"IK done in {time.perf_counter() - t0:.1f} s; forward dynamics:")
    fd = fd_run.run(ik.model, ik.result, sc.experiment.fd, knee=ik.knee, solver=sc.solver,
                    progress=progress, measured=ik.measured)
    cycle = sc.experiment.walk.cycle_time if sc.experiment.trial is None else None
    out = write_fd_outputs(run_dir, fd, ik.result, body_mass=ik.mass,
                           settle=sc.experiment.fd.settle, measured=ik.measured,
                           cycle_time=cycle, implant_loads=implant)
    if emg is not None:
        _emg_timing(run_dir, fd, emg, sc.experiment, path, progress)
    if not fd.completed:
        (run_dir / "failure.txt").write_text(fd.message + "\n", encoding="utf-8")
        progress(f"FAILED: {fd.message}")
    for name, (rms, mx) in out["tracking"].items():
        if rms > 1.0:
            progress(f"  {name:18s} FD − IK RMS {rms:5.2f} deg, max {mx:5.2f} deg")
    progress(f"FD {fd.wall:.1f} s wall; done in {time.perf_counter() - t0:.1f} s -> "
             f"{run_dir / 'summary.md'}")
    weight = ik.mass * 9810.0
    analysed = fd.time >= fd.time[0] + sc.experiment.fd.settle
    vertical = sum(f[:, 1] for f in fd.feet.values()) if fd.feet else np.zeros_like(fd.time)
    figures = [Figure("completed", float(fd.completed), "1"),
               Figure("fell", float(fd.fell_at is not None), "1"),
               Figure("solved_until", float(fd.time[-1]), "s"),
               Figure("fd_wall", float(fd.wall), "s"),
               Figure("grf_vertical_mean", float(np.mean(vertical[analysed]) / weight), "BW"),
               Figure("stabiliser_mean", float(np.mean(np.linalg.norm(
                   fd.stabiliser_force[analysed], axis=1))), "N")]
    figures += [Figure(f"fd_ik_rms_{k}", rms, "deg") for k, (rms, _) in out["tracking"].items()]
    figures += [Figure(f"grf_rms_{k.replace(' ', '_')}", rms, "BW")
                for k, (rms, _) in out["grf"].items()]
    figures += [Figure(f"grf_stance_rms_{k.replace(' ', '_')}", rms, "BW")
                for k, (rms, _) in out["grf_stance"].items()]
    if out["plate_weight"] is not None:
        # The plates' weight of the subject over the model's: 1 where they agree.
        figures.append(Figure("plates_weight_ratio",
                              out["plate_weight"].weight / weight, "1"))
    # Each foot's first whole stance on the plates, per phase; its toe-off against theirs.
    seen = set()
    for r in out["grf_phases"]:
        key = (r["foot"], r["phase"], r["component"])
        if key not in seen:
            seen.add(key)
            figures.append(Figure(f"grf_rms_{r['foot']}_{r['phase'].replace(' ', '_')}_"
                                  f"{r['component']}", float(r["rms"]), "BW"))
    figures += [Figure(f"toe_off_error_{s}", float(dt), "s") for s, dt in out["toe_off"].items()]
    figures += [Figure(k, float(x), unit) for k, (x, unit) in out["knee"].items()]
    return figures


def _implant_loads(sc, path: Path):
    """The implant's measured loads a gait FD scores its right knee against, or None."""
    cfg = sc.experiment
    if cfg.implant_loads is None:
        return None
    from ..io.implant_loads import read_contact_loads

    if sc.geometry.knee != "gc4_jw" or sc.body is None or sc.body.knees.right != "anatomical":
        raise InputError("measured implant loads need the implant knee as the right knee",
                         file=path, key="experiment.implant_loads",
                         expected="geometry.knee: gc4_jw and body.knees.right: anatomical",
                         got=sc.geometry.knee)
    return read_contact_loads(cfg.implant_loads)


def _emg_channels(sc, path: Path):
    """(the trial's analog channels, EMG channel -> model muscle names), or None."""
    cfg = sc.experiment
    if not cfg.emg:
        return None
    from ..io.c3d import read_c3d_analogs

    if cfg.trial is None or cfg.trial.suffix.lower() != ".c3d":
        raise InputError("EMG timing reads a C3D trial's analog channels", file=path,
                         key="experiment.emg", expected="experiment.trial: a .c3d file")
    if cfg.fd.right_leg != "muscles":
        raise InputError("EMG timing needs the model's muscle forces", file=path,
                         key="experiment.emg", expected="experiment.fd.right_leg: muscles")
    analogs = read_c3d_analogs(cfg.trial)
    missing = sorted(k for k in cfg.emg if k not in analogs.channels)
    if missing:
        raise InputError(f"no analog channel {', '.join(missing)} in the trial",
                         file=cfg.trial, key="experiment.emg",
                         expected="some of " + ", ".join(analogs.channels))
    mapping = {k: tuple(n.strip() for n in v.split("+")) for k, v in cfg.emg.items()}
    return analogs, mapping


def _emg_timing(run_dir: Path, fd, emg, cfg, path: Path, progress=print) -> None:
    """The trial's EMG on/off timing beside the model's muscle forces (after the settle),
    appended to the summary."""
    from .emg_timing import write_timing

    analogs, mapping = emg
    after = fd.time >= fd.time[0] + cfg.fd.settle
    _, lines = write_timing(run_dir, analogs, mapping, fd.time[after],
                            {k: np.asarray(v)[after] for k, v in fd.muscle_forces.items()})
    with open(run_dir / "summary.md", "a", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    progress(f"EMG timing of {len(mapping)} channels -> {run_dir / 'emg_timing.png'}")


def patellar_indices(sc, path: Path, run_dir: Path, progress=print) -> list[Figure]:
    from . import patellar_indices as pi

    res = pi.run(sc, path, progress=progress)
    pi.write_outputs(run_dir, res, sc, path)
    return pi.figures(res)


# Experiment kind (the scenario's experiment class) -> its run.
RUNS = {"PassiveFlexion": passive_flexion, "LaxityEnvelope": laxity_envelope,
        "GaitIK": gait_ik, "GaitFD": gait_fd, "PatellarIndices": patellar_indices}


def run_for(sc, path: Path):
    """The run of ``sc``'s experiment kind, or a clear error naming the kind."""
    kind = type(sc.experiment).__name__
    if kind not in RUNS:
        raise InputError("this experiment kind cannot run here (scenario runs exist for "
                         "passive_flexion, laxity_envelope, gait_ik, gait_fd and "
                         "patellar_indices)",
                         file=path, key="experiment.kind", got=kind)
    return RUNS[kind]
