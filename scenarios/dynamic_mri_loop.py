"""Close the loop on the dynamic-MRI kinematics: simulate each loading condition with the
Lenhart knee, compare with the measured Grood–Suntay kinematics, find the effect the model
lacks, add it and report the error before and after.

    python scenarios/dynamic_mri_loop.py [scenario.yaml] [--run NAME]

Per condition (``experiment.conditions``; the first is the passive one) the residual loop
(:mod:`kneeexu.attribution`) runs on the model as the scenario has it: baseline, signatures,
fit, held-out score, selection, the adequacy test ("found", "partly explained",
"unexplained"), refit. Then every effect fitted, on any condition, is applied unchanged to each
condition (one run each): a test of what one loading taught under the others. A channel with too few usable frames is left out and named; a
condition whose baseline run fails is reported with the failure.

With ``experiment.validate_only`` (``dynamic_mri_validation.yaml``) only the validation before
any fitting: each condition run once and compared, validation.md / .json (RMS, bias, peak, R²
per channel) and <condition>/kinematics_vs_measured.csv / .png.

Writes results/<scenario>/<run>/: scenario.resolved.yaml; per condition <condition>/
residual_loop.md/.json, residual_loop_channels_before.png / _after.png,
residual_loop_candidates.png, kinematics_vs_measured.csv (both sides on the measured frames);
summary.md and summary.json (RMS before/after per channel in mm and deg, the effects found and
fitted, the RMS with every effect fitted applied to each condition).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from kneeexu import effects, plots, scenario, study
from kneeexu.attribution import Settings, run_loop
from kneeexu.attribution.report import DISPLAY, write_report
from kneeexu.effects import _merge
from kneeexu.errors import InputError
from kneeexu.experiments import dynamic_mri
from kneeexu.experiments.flexion_model import FlexionModel
from kneeexu.mbs import SimulationFailed
from kneeexu.residuals import compare
from kneeexu.residuals.compare import _interp
from kneeexu.results import Channel, write_table
from kneeexu.units import from_internal

HERE = Path(__file__).resolve().parent


def prepare(path: Path = HERE / "dynamic_mri_loop.yaml", overrides: dict | None = None):
    """The validated scenario (tests call this with short overrides)."""
    return scenario.load(path, overrides=overrides)


def _model(path, overrides, condition, channels, chosen=None) -> FlexionModel:
    """The condition's model; ``chosen`` effects ({name: values}) applied to its scenario."""
    base = _merge(overrides or {}, {"experiment": {"condition": condition}})
    model = FlexionModel(path, base, channels=channels)
    if chosen:
        model = FlexionModel(path, _merge(base, effects.overrides(
            model.scenario, effects.model_part(chosen))), channels=channels)
    return model


def _write_kinematics(path: Path, result) -> Path:
    """Both sides on the measured frames (measured clock, every frame; NaN where a channel's
    frame is not usable), deg and mm."""
    t = result.space.measured_series[result.space.channels[0].name].time
    cols = [Channel("time", "s", t)]
    for c in result.space.channels:
        unit = DISPLAY.get(c.unit, c.unit)
        for label, pred in (("before", result.predicted_before), ("after", result.predicted_after)):
            p = pred[c.name].to_internal()
            v = _interp(p.time, p.values, np.clip(t, p.time[0], p.time[-1]))
            cols.append(Channel(f"{c.name}_{label}", unit, v))
        m = result.space.measured_series[c.name].to_internal()
        cols.append(Channel(f"{c.name}_measured", unit, _interp(m.time, m.values, t)))
    return write_table(path, cols)


# A channel needs this many usable frames (of 60) to be compared: fewer give no noise
# estimate and no held-out halves (the elastic patella track fails after frame 5).
MIN_FRAMES = 20


def measured_channels(model, channels, notes: list | None = None) -> dict:
    """The measured channels the loop compares; those with fewer than MIN_FRAMES usable
    frames are left out and named in ``notes``."""
    measured = dynamic_mri.measured(model.scenario).series()
    out = {}
    for k, v in measured.items():
        if k not in channels:
            continue
        usable = int(np.count_nonzero(np.isfinite(v.values)))
        if usable < MIN_FRAMES:
            if notes is not None:
                notes.append(f"{k} left out: {usable} usable frames of {len(v.values)} "
                             f"(< {MIN_FRAMES}; implausible frames are tracking failures)")
            continue
        out[k] = v
    return out


def transfer(path, overrides, condition, chosen: dict, loop) -> dict:
    """RMS per channel [deg, mm] of ``condition`` with ``chosen`` effects applied unchanged
    (no refit)."""
    channels = tuple(loop.channels)
    model = _model(path, overrides, condition, channels, chosen)
    predicted = effects.adjusted(model({}), chosen)
    measured = measured_channels(model, channels)
    out = {}
    for name, (_, m) in compare(predicted, measured).items():
        unit = DISPLAY.get(m.unit, m.unit)
        out[name] = {"unit": unit, "rms": m.as_dict(unit)["rms"]}
    return out


def main(path: Path = HERE / "dynamic_mri_loop.yaml", run: str | None = None,
         overrides: dict | None = None, root: Path | None = None, progress=print) -> Path:
    t0 = time.perf_counter()
    sc, run_dir = study.start_run(path, overrides, run, root, progress)
    exp = sc.experiment
    if not hasattr(exp, "conditions"):
        raise InputError("the scenario's experiment is not a dynamic-MRI one", file=path,
                         key="experiment.kind", expected="dynamic_mri")
    loop = exp.loop
    channels = tuple(loop.channels)
    if exp.validate_only:
        validate(path, overrides, exp.conditions, channels, run_dir, progress)
        progress(f"done in {time.perf_counter() - t0:.1f} s -> {run_dir}")
        return run_dir
    summary = {}
    for condition in exp.conditions:
        progress(f"{condition}: residual loop over {', '.join(loop.candidates)}")
        t1 = time.perf_counter()
        model = _model(path, overrides, condition, channels)
        notes: list = []
        measured = measured_channels(model, channels, notes)
        for note in notes:
            progress(f"  {note}")
        try:
            result = run_loop(model, measured,
                              Settings.from_scenario(loop),
                              noise=dict(loop.noise), progress=progress,
                              noise_floor={"mm": loop.noise_floor_length,
                                           "rad": loop.noise_floor_angle})
        except InputError as exc:  # the baseline run failed: say so, go on
            summary[condition] = {"decision": "baseline failed", "message": str(exc)}
            progress(f"  {condition}: {exc}")
            continue
        out = run_dir / condition
        write_report(out, result, title=f"Residual loop, dynamic MRI, {condition}")
        _write_kinematics(out / "kinematics_vs_measured.csv", result)
        summary[condition] = _condition_summary(result, time.perf_counter() - t1)
        summary[condition]["notes"] = notes
    # Every effect fitted, on any condition, applied unchanged to every condition: does what
    # one loading taught hold under the others (and do the effects add up)?
    found: dict = {}
    for condition in exp.conditions:
        found.update(summary.get(condition, {}).get("fitted") or {})
    if found:
        for condition in exp.conditions:
            if "channels" in summary.get(condition, {}):
                progress(f"{condition}: with every effect fitted ({', '.join(found)})")
                summary[condition]["transfer"] = {
                    "effects": found,
                    "channels": transfer(path, overrides, condition, found, loop)}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (run_dir / "summary.md").write_text(_summary_markdown(summary))
    progress(f"done in {time.perf_counter() - t0:.1f} s -> {run_dir}")
    return run_dir


def validate(path, overrides, conditions, channels, run_dir: Path, progress) -> dict:
    """Each condition run once on the knee as described (nothing fitted) and compared with its
    measured kinematics: validation.md / validation.json (RMS, bias, peak, R² per channel and
    condition, display units), <condition>/kinematics_vs_measured.csv and .png."""
    rows = {}
    for condition in conditions:
        progress(f"{condition}: one run, compared with the measured kinematics")
        model = _model(path, overrides, condition, channels)
        notes: list = []
        measured = measured_channels(model, channels, notes)
        try:
            predicted = model({})
        except SimulationFailed as exc:  # reported; the other conditions go on
            rows[condition] = {"failed": str(exc), "notes": notes}
            progress(f"  {condition} failed: {exc}")
            continue
        result = compare(predicted, measured)
        out = run_dir / condition
        out.mkdir(parents=True, exist_ok=True)
        cols, panels = [], {}
        for name, (aligned, m) in result.items():
            unit = DISPLAY.get(m.unit, m.unit)
            if not cols:
                cols.append(Channel("time", "s", aligned.time))
            ours = from_internal(aligned.predicted, unit)
            theirs = from_internal(aligned.measured, unit)
            cols += [Channel(f"{name}_model", unit, aligned.predicted),
                     Channel(f"{name}_measured", unit, aligned.measured)]
            panels[f"{name} [{unit}]"] = {"model": (aligned.time, ours),
                                          "measured": (aligned.time, theirs)}
        write_table(out / "kinematics_vs_measured.csv", cols)
        plots.panels(out / "kinematics_vs_measured.png", panels, xlabel="time [s]",
                     ylabel="value", title=f"Dynamic MRI, {condition}: model (nothing fitted) "
                     "vs measured")
        rows[condition] = {"channels": {n: m.as_dict(DISPLAY.get(m.unit, m.unit))
                                        for n, (_, m) in result.items()}, "notes": notes}
    (run_dir / "validation.json").write_text(json.dumps(rows, indent=2) + "\n")
    lines = ["# Dynamic MRI: the knee as described against the measured kinematics", "",
             "Nothing fitted: one run per condition; RMS, bias (model − measured), largest "
             "residual and R² on the measured frames.", ""]
    for condition, r in rows.items():
        lines += [f"## {condition}", ""]
        if "failed" in r:
            lines += [f"Run failed: {r['failed']}", ""]
            continue
        lines += [f"- {n}" for n in r["notes"]] + ([""] if r["notes"] else [])
        lines += ["| channel | RMS | bias | peak | R² | frames |", "|---|---|---|---|---|---|"]
        for name, m in r["channels"].items():
            u = m["unit"]
            lines.append(f"| {name} | {m['rms']:.2f} {u} | {m['bias']:+.2f} {u} | "
                         f"{m['peak']:.2f} {u} | {m['r2']:.2f} | {m['n']} |")
        lines.append("")
    (run_dir / "validation.md").write_text("\n".join(lines) + "\n")
    return rows


def _condition_summary(result, wall) -> dict:
    rows = {}
    for name, (_, mb) in result.before.items():
        unit = DISPLAY.get(mb.unit, mb.unit)
        rows[name] = {"unit": unit, "rms_before": mb.as_dict(unit)["rms"],
                      "rms_after": result.after[name][1].as_dict(unit)["rms"],
                      "noise": float(from_internal(result.space.sigma[name], unit))}
    return {"decision": result.outcome, "found": {n: result.chosen[n] for n in result.found},
            "fitted": result.chosen, "floor": result.floor.as_dict(), "z_after": result.z_after,
            "runs": result.runs, "wall_s": wall, "channels": rows,
            "signature": result.signature if result.decision != "found" else None}


def _summary_markdown(summary: dict) -> str:
    lines = ["# Dynamic MRI: residual loop per condition", "",
             "RMS over the measured frames. 'With every effect fitted': the effects fitted on "
             "any condition (found, or partly explaining it), applied unchanged (no refit) to "
             "each. No nothing-hidden controls exist for these measurements: the floor is "
             "white noise at each channel's σ (docs/residual_loop_rules.md).", ""]
    for cond, s in summary.items():
        lines += [f"## {cond}: {s['decision']}", ""]
        if "message" in s:
            lines += [s["message"], ""]
            continue
        lines += [f"Effects found: {s['found'] or 'none'}; fitted: {s['fitted'] or 'none'}; "
                  f"z after {s['z_after']:.1f}; {s['runs']} model runs, {s['wall_s']:.0f} s.",
                  ""]
        lines += [f"- {n}" for n in s.get("notes", [])] + ([""] if s.get("notes") else [])
        transfer = s.get("transfer")
        head = "| channel | noise | RMS before | RMS after |"
        rule = "|---|---|---|---|"
        if transfer:
            head += " RMS with every effect fitted |"
            rule += "---|"
        lines += [head, rule]
        for name, r in s["channels"].items():
            u = r["unit"]
            row = (f"| {name} | {r['noise']:.3g} {u} | {r['rms_before']:.3g} {u} | "
                   f"{r['rms_after']:.3g} {u} |")
            if transfer:
                rms = transfer["channels"].get(name, {}).get("rms", float("nan"))
                row += f" {rms:.3g} {u} |"
            lines.append(row)
        if s.get("signature"):
            lines += ["", "Residual left: " + "; ".join(
                f"{g['channel']} {100 * g['share']:.0f} % (bias share {g['bias_share']:.2f})"
                for g in sorted(s["signature"], key=lambda g: -g["share"])[:3])]
        lines.append("")
    return "\n".join(lines) + "\n"


def cli(argv=None) -> int:
    return study.cli(main, HERE / "dynamic_mri_loop.yaml", __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(cli())
