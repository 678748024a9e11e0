"""What a forward-dynamics gait run writes: joint angles (.mot, IK beside FD), the predicted
ground reaction force per foot and component (CSV in N and body weights, PNG with the residual
against the plates underneath when there are plates), the stabiliser's loads, with an anatomical
knee its kinematics and loads (:mod:`.gait_knee_loads`), a summary."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import plots
from ..body import normative_grf
from ..io.grf import resampled
from ..io.mot import Table, write_mot
from ..results import Channel, write_table
from . import grf_phases
from .gait_feedforward import write_feedforward
from .gait_knee_loads import gait_phase, write_knee_loads
from .invivo import stance_span, write_invivo
from .plate_weight import plate_weight
from .gait_outputs import (SAGITTAL, against_plates, angle_table, contact_events,
                           ik_floor_forces, measured_only, off_plate_spans,
                           write_knee_kinematics)

AXES = {"x": "anterior", "y": "vertical", "z": "lateral"}


def normative_lines(t, feet: dict, weight: float, cycle_time: float, after: float) -> list[str]:
    """Each foot's first stance after ``after`` [s] beside the published normative keypoints
    (:mod:`kneeexu.body.normative_grf`), its cycle from that heel strike (20 N)."""
    lines = []
    for s, f in feet.items():
        on = [x for x, k in contact_events(t, f[:, 1]) if k == "on" and x >= after]
        if not on:
            lines.append(f"- foot {s}: no heel strike after {after:.3f} s to compare")
            continue
        pct = 100.0 * (t - on[0]) / cycle_time
        inside = (pct >= 0.0) & (pct <= 100.0)
        for comp, i in (("vertical", 1), ("anteroposterior", 0)):
            for c in normative_grf.compare(pct[inside], f[inside, i] / weight, comp):
                k = c.keypoint
                verdict = ("" if c.holds is None else (" holds" if c.holds else " does NOT hold"))
                lines.append(f"| {s} | {comp} {k.name} | {k.relation} {k.value:.2f} | "
                             f"{c.predicted:.2f} |{verdict} | {k.source} |")
    if lines and lines[0].startswith("|"):
        lines = ["", "| foot | keypoint | published [BW] | ours [BW] | bound | source |",
                 "|---|---|---|---|---|---|"] + lines
    return lines


def write_fd_outputs(run_dir: Path, fd, ik, *, body_mass: float, settle: float,
                     measured=None, cycle_time: float | None = None,
                     implant_loads=None) -> dict:
    """Write the run's outputs into ``run_dir``; ``ik`` the IK result it tracked, ``measured``
    the plates per foot (:class:`~kneeexu.io.grf.FootLoads`) if the trial has them; without
    plates and with the walk's ``cycle_time`` [s], the published normative keypoints;
    ``implant_loads`` (:class:`~kneeexu.io.implant_loads.TrayLoads`): the implant's measured
    contact force, scored against the right knee's (:mod:`.invivo`)."""
    run_dir = Path(run_dir)
    paths = {}
    t = fd.time
    weight = body_mass * 9810.0
    rot = fd.sensor_data  # the pelvis's own recorded path, for the .mot's pelvis columns
    pelvis_r = rot["pelvis/rotation"][:, 1:].reshape(-1, 3, 3) if "pelvis/rotation" in rot else None
    pelvis_p = rot["pelvis/position"][:, 1:] if "pelvis/position" in rot else None
    if pelvis_r is not None:
        paths["angles"] = write_mot(run_dir / "fd_joint_angles.mot", angle_table(
            "fd_joint_angles", t, fd.coordinates, pelvis_r, pelvis_p))
    track = {}
    groups = {}
    for name in fd.coordinates:
        ref = np.interp(t, ik.time, ik.coordinates[name])
        d = np.degrees(fd.coordinates[name] - ref)
        track[name] = (float(np.sqrt(np.mean(d ** 2))), float(np.abs(d).max()))
    for side in ("r", "l"):
        for pattern in SAGITTAL:
            name = pattern.format(s=side)
            if name in fd.coordinates:
                groups[name] = {"IK": (ik.time, np.degrees(ik.coordinates[name])),
                                "FD": (t, np.degrees(fd.coordinates[name]))}
    paths["angles_png"] = plots.panels(run_dir / "joint_angles_ik_fd.png", groups,
                                       xlabel="time [s]", ylabel="angle [deg]",
                                       title="joint angles: IK (the reference) and FD")
    plates = resampled(measured, t) if measured is not None else None
    beside, measured_force = {}, {}
    if plates is not None:
        # A step beside the plates is not a zero the plates measured (off_plate_spans).
        on_ik = ik_floor_forces(ik)
        for s, f in fd.feet.items():
            if s in plates.force:
                ik_v = np.interp(t, *on_ik[s]) if s in on_ik else np.zeros_like(t)
                beside[s] = off_plate_spans(t, plates.force[s][:, 1], ik_v, f[:, 1])
                measured_force[s] = measured_only(t, plates.force[s], beside[s])
    weighed = (plate_weight(t, {s: g[:, 1] for s, g in plates.force.items()}, beside)
               if plates is not None else None)
    cols = [Channel("time", "s", t)]
    for s, f in fd.feet.items():
        for i, a in enumerate("xyz"):
            cols += [Channel(f"foot_{s}_{a}", "N", f[:, i]),
                     Channel(f"foot_{s}_{a}_bw", "1", f[:, i] / weight)]   # body weights
    paths["grf"] = write_table(run_dir / "ground_reaction.csv", cols)
    groups, residuals, figures = {}, {}, {}
    analysed = t >= t[0] + settle
    for s, f in fd.feet.items():
        for i, a in ((1, "y"), (0, "x"), (2, "z")):
            key = f"{s} {AXES[a]}"
            series = {"FD": (t, f[:, i] / weight)}
            if s in measured_force:
                g = measured_force[s][:, i] / weight
                series["plates"] = (t, g)
                residuals[f"{key} residual"] = {"FD − plates": (t, f[:, i] / weight - g)}
                rms, r2 = against_plates(t[analysed], f[analysed, i],
                                         measured_force[s][analysed, i])
                figures[key] = (rms / weight, r2)
            groups[key] = series
    phase_rows, toe_lines, toe_off, stance = [], [], {}, {}
    if plates is not None:
        # Per stance phase, toe-off apart: where the source's force was worst.
        pl = {s: g[analysed] for s, g in measured_force.items()}
        ours = {s: fd.feet[s][analysed] for s in pl}
        found = grf_phases.stances(t[analysed], ours, pl)
        phase_rows = grf_phases.phase_scores(found, t[analysed], ours, pl, weight)
        stance = grf_phases.stance_scores(found, t[analysed], ours, pl, weight)
        toe_lines = grf_phases.toe_off_lines(found)
        for st in found:
            toe_off.setdefault(st.foot, st.predicted_off - st.off)  # the first stance's [s]
        if phase_rows:
            paths["grf_phases"] = grf_phases.write_phase_table(run_dir / "grf_phases.csv",
                                                               phase_rows)
    paths["grf_png"] = plots.panels(run_dir / "ground_reaction.png", groups | residuals,
                                    xlabel="time [s]", ylabel="force [BW]", columns=3,
                                    title="predicted ground reaction force per foot"
                                    + (" beside the plates (residual below)" if plates else ""))
    knee_lines, knee_figures = [], {}
    if fd.knee:
        paths["knee"] = write_knee_kinematics(run_dir, t, fd.knee)
    if fd.knee_models and fd.feet:
        # Written and summarised as provisional until the knee's passive envelope is right.
        phase = gait_phase(t, fd.feet["r"][:, 1] if "r" in fd.feet else np.zeros_like(t),
                           cycle_time, t[0] + settle,
                           fd.feet["l"][:, 1] if "l" in fd.feet else None)
        for knee, suffix in fd.knee_models:
            p, lines_k, figs = write_knee_loads(run_dir, knee, fd.sensor_data, weight, suffix,
                                                phase, t[0] + settle)
            paths |= {f"{k}{suffix}": v for k, v in p.items()}
            knee_lines += lines_k
            knee_figures |= {f"{k}{suffix}": x for k, x in figs.items()}
            if implant_loads is not None and suffix == "":
                p, lines_k, figs = write_invivo(
                    run_dir, knee, fd.sensor_data, implant_loads, weight,
                    stance=stance_span(t, fd.feet["r"][:, 1], after=t[0] + settle)
                    if "r" in fd.feet else None, after=t[0] + settle)
                paths |= {f"invivo_{k}": v for k, v in p.items()}
                knee_lines += lines_k
                knee_figures |= figs
    if fd.feedforward is not None:
        paths |= write_feedforward(run_dir, fd.feedforward, body_mass)
    if fd.muscle_forces:
        # OpenSim's storage of actuator forces (N), one column per muscle.
        paths["muscles"] = write_mot(run_dir / "muscle_forces.sto", Table(
            t, dict(fd.muscle_forces), in_degrees=False,
            header={"name": "muscle_forces", "Units": "N"}))
        top = sorted(fd.muscle_forces, key=lambda k: -float(np.max(fd.muscle_forces[k])))[:8]
        paths["muscles_png"] = plots.lines(run_dir / "muscle_forces.png", t,
                                           {k: fd.muscle_forces[k] for k in top},
                                           xlabel="time [s]", ylabel="force [N]",
                                           title="right-leg muscle forces (the 8 largest)")
    paths["stabiliser"] = write_table(run_dir / "stabiliser_loads.csv", [
        Channel("time", "s", t), *[Channel(f"force_{a}", "N", fd.stabiliser_force[:, i])
                                   for i, a in enumerate("xyz")],
        *[Channel(f"torque_{a}", "N*mm", fd.stabiliser_torque[:, i])
          for i, a in enumerate("xyz")]])
    total = sum(f[:, 1] for f in fd.feet.values()) if fd.feet else np.zeros_like(t)
    stab = np.linalg.norm(fd.stabiliser_force[analysed], axis=1)
    lines = [f"# Gait forward dynamics: {'completed' if fd.completed else 'FAILED'}", "",
             f"- solved {t[0]:.3f}–{t[-1]:.3f} s in {fd.wall:.1f} s wall ({fd.steps} steps, "
             f"{fd.newton_iterations} Newton iterations); figures below from "
             f"{t[0] + settle:.3f} s (the first {settle:g} s settle the body onto its feet)",
             *([f"- solver: {fd.solver_line}"] if fd.solver_line else []),
             f"- floor force, vertical, both feet: mean {np.mean(total[analysed]) / weight:.2f} "
             f"BW (a steady walk averages 1.00 over whole cycles), peak "
             f"{np.max(total[analysed]) / weight:.2f} BW",
             f"- stabiliser force on the pelvis (horizontal; it is free vertically): mean "
             f"|F| {np.mean(stab):.0f} N, max {np.max(stab):.0f} N (the source: mean 44 N)"]
    for s, f in fd.feet.items():
        ev = contact_events(t, f[:, 1])
        lines.append(f"- foot {s}: contact events (20 N) "
                     + (", ".join(f"{k} {x:.3f} s" for x, k in ev) or "none")
                     + f"; vertical peak {np.max(f[analysed, 1]) / weight:.2f} BW")
    if plates is None and cycle_time:
        lines += normative_lines(t, fd.feet, weight, cycle_time, t[0] + settle)
    if plates is not None:
        lines.append(weighed.line(body_mass) if weighed is not None else
                     "- the plates measured no whole stride with every step on them: what they "
                     "weigh the subject at is not known")
    for s, spans in beside.items():
        lines += [f"- foot {s} on the floor beside the plates at {a:.3f}–{b:.3f} s (by the IK's "
                  "floor contact or ours): not measured, left out of every score" for a, b in spans]
    if figures:
        nan = (float("nan"), float("nan"))
        lines += ["", "| foot, component | RMS FD − plates, record [BW] | R² | "
                  "RMS over its stances on the plates [BW] | R² |", "|---|---|---|---|---|"]
        lines += [f"| {k} | {a:.3f} | {b:.2f} | {stance.get(k, nan)[0]:.3f} | "
                  f"{stance.get(k, nan)[1]:.2f} |" for k, (a, b) in figures.items()]
        lines += grf_phases.summary_lines(phase_rows) + ([""] if toe_lines else []) + toe_lines
    lines += ["", "| coordinate | RMS FD − IK [deg] | max [deg] |", "|---|---|---|"]
    lines += [f"| {k} | {a:.2f} | {b:.2f} |" for k, (a, b) in track.items()
              if any(k == p.format(s=s) for p in SAGITTAL for s in "rl")]
    worst = sorted(track.items(), key=lambda kv: -kv[1][0])[:3]
    lines += ["", "- worst tracked: " + ", ".join(f"{k} {a:.2f} deg" for k, (a, _) in worst)]
    lines += [f"- {n}" for n in fd.notes]
    lines += knee_lines
    if not fd.completed:
        lines += ["", "## Failure", "", fd.message]
    (run_dir / "summary.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    paths["summary"] = run_dir / "summary.md"
    return {"paths": paths, "tracking": track, "grf": figures, "grf_stance": stance,
            "plate_weight": weighed, "grf_phases": phase_rows, "toe_off": toe_off,
            "knee": knee_figures}
