"""What a gait IK run writes: joint angles (.mot, opens in OpenSim), marker residuals, the
pelvis (stabiliser) path and the feet's floor forces (CSV with units), PNG plots, a summary."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .. import plots
from ..errors import InputError
from ..io.grf import resampled
from ..io.mot import Table, write_mot
from ..kinematics.grood_suntay import ANGLES
from ..residuals.compare import Series, align, metrics
from ..results import Channel, write_table
from ..virtual_lab.gaps import true_runs

# The plotted coordinates, by the anthropometric body's names and OpenSim's (gait2354, Lenhart).
SAGITTAL = ("hip_{s}_flexion", "knee_{s}", "knee_{s}_flexion", "ankle_{s}", "mtp_{s}",
            "hip_flexion_{s}", "knee_angle_{s}", "ankle_angle_{s}", "hip_flex_{s}",
            "knee_flex_{s}", "ankle_flex_{s}")
# The IK must stand on the floor this long inside a span for it to be a step beside the plates;
# a forward-dynamics foot that drags in swing (the IK's in the air) stays an error.
MIN_IK_STEP = 0.05  # s


def pelvis_columns(rotation, position) -> dict:
    """OpenSim's pelvis coordinates: tilt, list, rotation (Cardan z-x-y, degrees) and
    translations (m)."""
    zxy = Rotation.from_matrix(rotation).as_euler("ZXY", degrees=True)
    return {"pelvis_tilt": zxy[:, 0], "pelvis_list": zxy[:, 1], "pelvis_rotation": zxy[:, 2],
            "pelvis_tx": position[:, 0] / 1000.0, "pelvis_ty": position[:, 1] / 1000.0,
            "pelvis_tz": position[:, 2] / 1000.0}


def angle_table(name: str, time, coordinates: dict, rotation, position) -> Table:
    cols = pelvis_columns(rotation, position)
    cols.update({k: np.degrees(v) for k, v in coordinates.items()})
    return Table(np.asarray(time, float), cols, in_degrees=True, header={"name": name})


def foot_forces(sensor_data: dict) -> dict:
    """Floor force [N] on each foot (sum over its skin parts), global, at the record times."""
    out = {}
    for side in ("r", "l"):
        keys = [k for k in sensor_data
                if k.startswith("skin_") and k.endswith(f"_{side}:floor/force_b")]
        if keys:
            out[side] = sum(sensor_data[k][:, 1:] for k in keys)
    return out


def ik_floor_forces(ik) -> dict:
    """side → (time [s], vertical floor force [N]) of an IK result's own floor contact; empty
    if its body stood on no floor."""
    key = next((k for k in ik.sensor_data if k.endswith(":floor/force_b")), None)
    if key is None:
        return {}
    t = ik.sensor_data[key][:, 0]
    return {side: (t, f[:, 1]) for side, f in foot_forces(ik.sensor_data).items()}


def _rms_seen(residuals, axis: int) -> np.ndarray:
    """RMS [mm] over the seen (finite) residuals along ``axis``; NaN where none was seen (a
    frame with every marker in a gap, a marker never seen), without numpy's empty-mean warning."""
    r = np.asarray(residuals, float)
    seen = np.isfinite(r)
    count = seen.sum(axis=axis)
    total = np.where(seen, r, 0.0) ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, np.sqrt(total.sum(axis=axis) / count), np.nan)


def contact_events(time, vertical, threshold: float = 20.0) -> list[tuple[float, str]]:
    """(time [s], "on"/"off") where ``vertical`` [N] crosses ``threshold`` (the plates'
    default), at the first sample past the crossing."""
    on = np.asarray(vertical) > threshold
    return [(float(time[i + 1]), "on" if on[i + 1] else "off")
            for i in np.flatnonzero(np.diff(on.astype(int)))]


def against_plates(time, ours, plates) -> tuple[float, float]:
    """(RMS of ours − plates, R²) of one force channel on one clock, the plates' NaN (outside
    their record) left out (:mod:`kneeexu.residuals.compare`); NaN when < 3 samples overlap."""
    try:
        m = metrics(align(Series("predicted", "N", time, ours), Series("plates", "N", time, plates)))
    except InputError:
        return float("nan"), float("nan")
    return m.rms, m.r2


def off_plate_spans(time, plates_vertical, ik_vertical, fd_vertical=None,
                    threshold: float = 20.0) -> list[tuple[float, float]]:
    """(first, last) time [s] of each span in which the foot stood on the floor, by the IK's
    contact (``ik_vertical``) or the predicted one (``fd_vertical``), while its plates
    (``plates_vertical``, NaN outside their record) read nothing through the whole span and the
    IK stood for at least :data:`MIN_IK_STEP`; all vertical forces [N] on the clock ``time``."""
    t = np.asarray(time, float)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    plate_on = np.nan_to_num(np.asarray(plates_vertical, float)) > threshold
    ik_on = np.asarray(ik_vertical, float) > threshold
    floor = ik_on | (np.asarray(fd_vertical, float) > threshold if fd_vertical is not None
                     else False)
    spans = []
    for a, b in true_runs(floor):
        if not plate_on[a:b + 1].any() and np.count_nonzero(ik_on[a:b + 1]) * dt >= MIN_IK_STEP:
            spans.append((float(t[a]), float(t[b])))
    return spans


def measured_only(time, force, spans) -> np.ndarray:
    """A copy of ``force`` (N, 3) with NaN over ``spans`` [s] (:func:`off_plate_spans`), which
    every score then leaves out."""
    out = np.array(force, float)
    t = np.asarray(time, float)
    for a, b in spans:
        out[(t >= a) & (t <= b)] = np.nan
    return out


def _event_lines(t, feet, plates, body_mass) -> list[str]:
    """Per foot: contact events of the IK's floor against the plates', and the vertical
    force's RMS difference in body weights, steps beside the plates left out."""
    lines = []
    for s, f in feet.items():
        if s not in plates.force:
            continue
        beside = off_plate_spans(t, plates.force[s][:, 1], f[:, 1])
        g = measured_only(t, plates.force[s], beside)[:, 1]
        ours, theirs = contact_events(t, f[:, 1]), contact_events(t, plates.force[s][:, 1])
        pairs = []
        for tt, kind in theirs:
            near = [u for u, k in ours if k == kind]
            if near:
                u = min(near, key=lambda u: abs(u - tt))
                pairs.append(f"{kind} {1000 * (u - tt):+.0f} ms")
            else:
                pairs.append(f"{kind} at {tt:.3f} s not found")
        rms = against_plates(t, f[:, 1], g)[0] / (body_mass * 9810.0)
        lines.append(f"- foot {s} against its plates: contact events (20 N) "
                     + (", ".join(pairs) or "none on the plates")
                     + (f"; vertical force RMS difference {rms:.2f} BW" if np.isfinite(rms)
                        else "; no sample the plates measured")
                     + ", peak "
                     f"{np.max(f[:, 1]) / (body_mass * 9810.0):.2f} BW (plates "
                     f"{np.nanmax(plates.force[s][:, 1]) / (body_mass * 9810.0):.2f})"
                     + "".join(f"; on the floor beside the plates at {a:.2f}–{b:.2f} s, left "
                               "out" for a, b in beside))
    return lines


def write_knee_kinematics(run_dir: Path, time, knee: dict) -> Path:
    """knee_kinematics.csv: each knee body's Grood–Suntay coordinates (deg, mm)."""
    cols = [Channel("time", "s", time)]
    for body, coords in knee.items():
        for k, v in coords.items():
            cols.append(Channel(f"{body}_{k}", "deg" if k in ANGLES else "mm", v))
    return write_table(Path(run_dir) / "knee_kinematics.csv", cols)


def write_outputs(run_dir: Path, result, truth=None, body_mass: float | None = None,
                  reference=None, measured=None) -> dict:
    """Write every output; ``truth``: the generating walk (embedded default) to compare with;
    ``reference``: another IK of the trial (a :class:`~kneeexu.io.mot.Table` in degrees);
    ``measured``: the plates' force per foot (:class:`~kneeexu.io.grf.FootLoads`)."""
    run_dir = Path(run_dir)
    paths = {}
    t = result.time
    paths["angles"] = write_mot(run_dir / "joint_angles.mot", angle_table(
        "joint_angles", t, result.coordinates, result.pelvis_rotation, result.pelvis_position))
    if result.muscle_lengths:
        # OpenSim's storage of muscle lengths, in metres (its unit), one column per muscle.
        paths["muscles"] = write_mot(run_dir / "muscle_lengths.sto", Table(
            t, {k: v / 1000.0 for k, v in result.muscle_lengths.items()}, in_degrees=False,
            header={"name": "muscle_lengths", "Units": "m"}))
    rows = [Channel("time", "s", t)] + [Channel(f"residual_{n}", "mm", result.residuals[:, j])
                                        for j, n in enumerate(result.marker_names)]
    paths["residuals"] = write_table(run_dir / "marker_residuals.csv", rows)
    rot = Rotation.from_matrix(result.pelvis_rotation).as_rotvec()
    paths["pelvis"] = write_table(run_dir / "stabiliser_path.csv", [
        Channel("time", "s", t), *[Channel(f"pelvis_{a}", "mm", result.pelvis_position[:, i])
                                   for i, a in enumerate("xyz")],
        *[Channel(f"pelvis_rotvec_{a}", "rad", rot[:, i]) for i, a in enumerate("xyz")]])
    feet = foot_forces(result.sensor_data)
    plates = None
    if measured is not None:
        plates = resampled(measured, t)
        paths["measured_feet"] = write_table(run_dir / "measured_foot_forces.csv", [
            Channel("time", "s", t)] + [Channel(f"foot_{s}_{a}", "N", f[:, i])
                                        for s, f in plates.force.items()
                                        for i, a in enumerate("xyz")])
    if feet or plates is not None:
        series = {}
        for s, f in feet.items():
            series[f"{s} vertical (IK floor)"] = f[:, 1]
        if plates is not None:
            for s, f in plates.force.items():
                series[f"{s} vertical (plates)"] = f[:, 1]
        plots.lines(run_dir / "foot_forces.png", t, series, xlabel="time [s]",
                    ylabel="force [N]", title="vertical floor force per foot")
    if feet:
        paths["feet"] = write_table(run_dir / "foot_forces.csv", [Channel("time", "s", t)] + [
            Channel(f"foot_{s}_{a}", "N", f[:, i]) for s, f in feet.items()
            for i, a in enumerate("xyz")])
    if result.knee:
        paths["knee"] = write_knee_kinematics(run_dir, t, result.knee)
        plots.panels(run_dir / "knee_kinematics.png", {
            f"{body} {k}": {"IK": (t, np.degrees(v) if k in ANGLES else v)}
            for body, coords in result.knee.items() for k, v in coords.items()},
            xlabel="time [s]", ylabel="deg / mm",
            title="anatomical knee: Grood–Suntay coordinates relative to the femur")
    groups, compare = {}, {}
    for side in ("r", "l"):
        for pattern in SAGITTAL:
            name = pattern.format(s=side)
            if name not in result.coordinates:
                continue
            series = {"IK": (t, np.degrees(result.coordinates[name]))}
            if reference is not None and name in reference.columns:
                series["reference"] = (reference.time, reference.column(name))
                inside = (reference.time >= t[0]) & (reference.time <= t[-1])
                d = (np.interp(reference.time[inside], t, np.degrees(result.coordinates[name]))
                     - reference.column(name)[inside])
                compare[name] = (float(np.sqrt(np.mean(d ** 2))), float(np.abs(d).max()))
            if truth is not None and name in truth.angles:
                ref = np.interp(t, truth.time, truth.angles[name])
                series["truth"] = (t, np.degrees(ref))
                d = np.degrees(result.coordinates[name] - ref)
                compare[name] = (float(np.sqrt(np.mean(d ** 2))), float(np.abs(d).max()))
            groups[name] = series
    paths["angles_png"] = plots.panels(
        run_dir / "joint_angles.png", groups, xlabel="time [s]", ylabel="angle [deg]",
        title="joint angles: IK" + (" vs the generating truth" if truth is not None else "")
        + (" vs the reference IK" if reference is not None else ""))
    rms = _rms_seen(result.residuals, axis=0)
    order = np.argsort(np.nan_to_num(rms, nan=-1.0))[::-1]
    paths["residuals_png"] = plots.lines(
        run_dir / "marker_residuals.png", {"RMS over markers": t},
        {"RMS over markers": _rms_seen(result.residuals, axis=1)},
        xlabel="time [s]", ylabel="marker residual [mm]",
        title="marker residuals; worst: " + ", ".join(
            f"{result.marker_names[j]} {rms[j]:.1f}" for j in order[:4]))
    lines = [f"# Gait IK: {'completed' if result.completed else 'FAILED'}", "",
             f"- solved {t[0]:.3f}–{t[-1]:.3f} s in {result.wall:.1f} s wall "
             f"({result.steps} steps, {result.newton_iterations} Newton iterations)",
             *([f"- solver: {result.solver_line}"] if result.solver_line else []),
             f"- start pose (least squares, frame 0): marker RMS {result.start_fit.rms:.2f} mm",
             f"- marker residual: RMS {np.sqrt(np.nanmean(result.residuals ** 2)):.2f} mm, "
             f"max {np.nanmax(result.residuals):.2f} mm over {len(result.marker_names)} markers"]
    if feet and body_mass:
        w = body_mass * 9810.0
        total = sum(f[:, 1] for f in feet.values())
        lines.append(f"- floor force, vertical, both feet: mean {np.mean(total) / w:.2f} BW "
                     f"(1.00 BW in a steady walk), peak {np.max(total) / w:.2f} BW")
    if plates is not None and body_mass:
        w = body_mass * 9810.0
        lines.append("- plates, vertical peak per foot: " + ", ".join(
            f"{s} {np.nanmax(f[:, 1]) / w:.2f} BW ({', '.join(measured.plates[s])})"
            for s, f in plates.force.items()))
        lines += _event_lines(t, feet, plates, body_mass)
    if compare:
        against = "truth" if truth is not None else "reference"
        lines += ["", f"| coordinate | RMS vs {against} [deg] | max [deg] |", "|---|---|---|"]
        lines += [f"| {k} | {a:.2f} | {b:.2f} |" for k, (a, b) in compare.items()]
    lines += ["", *[f"- {n}" for n in result.notes]]
    if not result.completed:
        lines += ["", "## Failure", "", result.message]
    (run_dir / "summary.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    paths["summary"] = run_dir / "summary.md"
    return {"paths": paths, "compare": compare}
