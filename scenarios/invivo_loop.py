"""Close the loop on an instrumented knee's measured forces: the gait forward dynamics of one
trial against what the implant measured, the effect the model lacks found and fitted there,
then applied unchanged to a held-out trial and scored blind.

    python scenarios/invivo_loop.py [scenario.yaml] [--run NAME]

The scenario (``experiment.kind: invivo_loop``) names two gait_fd scenarios: ``fit`` (JW's
og1) and ``held_out`` (his og3). On ``fit`` the residual loop (:mod:`kneeexu.attribution`) runs
on the tray-frame contact forces (medial, lateral, total): baseline, signatures, fit, held-out
halves, selection, the adequacy test ("found", "partly explained", "unexplained" with the
residual's signature), refit. The effects it fitted are then applied, unchanged, to
``held_out``: one run before, one after, scored as the competition scored (RMS in N and body
weights, R², first and second peak) over the stance and the whole record.

Writes results/<scenario>/<run>/: scenario.resolved.yaml; fit/ (the loop's report:
residual_loop.md/.json/PNGs, the IK); held_out/ (the IK, invivo_before_after.csv/.png);
summary.md and summary.json (before and after per channel on both trials, the effects found
with their uncertainty, every candidate's score, the published blind anchors).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from kneeexu import effects, plots, study
from kneeexu.attribution import Settings, run_loop
from kneeexu.attribution.report import write_report
from kneeexu.errors import InputError
from kneeexu.experiments.gait_model import TRAY_CHANNELS, GaitModel
from kneeexu.experiments.invivo import ANCHORS, PARTS, compare, stance_span
from kneeexu.io.implant_loads import read_contact_loads
from kneeexu.residuals import Series
from kneeexu.results import Channel, write_table

HERE = Path(__file__).resolve().parent


def measured_series(loads) -> dict[str, Series]:
    """The implant's axial forces as the loop's measured channels [N]."""
    return {c: Series(c, "N", loads.time, loads.axial(p)) for c, p in zip(TRAY_CHANNELS, PARTS)}


def _scores(pred: dict, loads, weight: float, stance) -> dict:
    t = pred["tray_total"].time
    return compare(t, {p: pred[f"tray_{p}"].values for p in PARTS}, loads, weight, stance)


def _stance(pred: dict):
    foot = pred.get("foot_r_vertical")
    return None if foot is None else stance_span(foot.time, foot.values, after=foot.time[0])


def _applied(model, chosen: dict) -> tuple[dict, str]:
    """The held-out model's channels with ``chosen`` effects (model effects run, comparison
    effects applied to the prediction) and how far the run went: a run that failed is
    scored as far as it went, and says so."""
    fd, knee = model.run(effects.overrides(model.scenario, effects.model_part(chosen)),
                         keep_failed=True)
    pred = effects.adjusted(model.outputs(fd, knee), chosen)
    reached = (f"completed to {fd.time[-1]:.3f} s" if fd.completed else
               f"failed at {fd.time[-1]:.3f} s ({fd.message}); scored to there")
    return pred, reached


def held_out(path: Path, chosen: dict, out: Path, progress) -> dict:
    """Before and after on the held-out trial: the weight [N], {label: {span: {part:
    PartScore}}} and how far each run went; invivo_before_after.csv / .png in ``out``."""
    model = GaitModel(path)
    ik = model.prepare_ik(out / "ik", progress)
    weight = ik.mass * 9810.0
    loads = read_contact_loads(model.scenario.experiment.implant_loads)
    preds, reached = {}, {}
    for label, ch in (("before", {}), ("after", chosen)):
        if label == "after" and not chosen:
            reached[label] = reached["before"]
            continue
        progress(f"held out ({Path(path).name}), {label}: one run")
        preds[label], reached[label] = _applied(model, ch)
    # Before and after are scored over the same span (where both runs went, a clock offset
    # included) and the same stance, the blind run's.
    start = max(p["tray_total"].time[0] for p in preds.values())
    end = min(p["tray_total"].time[-1] for p in preds.values())
    preds = {k: _within(p, start, end) for k, p in preds.items()}
    stance = _stance(preds["before"])
    rows = {k: _scores(p, loads, weight, stance) for k, p in preds.items()}
    if "after" not in rows:
        rows["after"] = rows["before"]
    _write_curves(out, preds, loads, weight)
    return {"weight": weight, "scores": rows, "reached": reached, "scored": (start, end)}


def _within(pred: dict, start: float, end: float) -> dict:
    keep = {k: (s.time >= start) & (s.time <= end) for k, s in pred.items()}
    return {k: Series(s.name, s.unit, s.time[keep[k]], s.values[keep[k]])
            for k, s in pred.items()}


def _write_curves(out: Path, preds: dict, loads, weight: float) -> None:
    if not preds:
        return
    cols = [Channel("time", "s", loads.time)]
    panels = {}
    for p in PARTS:
        cols.append(Channel(f"{p}_measured", "N", loads.axial(p)))
        panel = {"measured": (loads.time, loads.axial(p) / weight)}
        for label, pred in preds.items():
            s = pred[f"tray_{p}"]
            inside = (loads.time >= s.time[0]) & (loads.time <= s.time[-1])
            v = np.full(len(loads.time), np.nan)
            v[inside] = np.interp(loads.time[inside], s.time, s.values)
            cols.append(Channel(f"{p}_{label}", "N", v))
            panel[label] = (s.time, s.values / weight)
        panels[f"{p} [BW]"] = panel
    out.mkdir(parents=True, exist_ok=True)
    write_table(out / "invivo_before_after.csv", cols)
    plots.panels(out / "invivo_before_after.png", panels, xlabel="time [s]", ylabel="",
                 title="held-out trial: tibial contact force, tray frame, before and after")


def _rows(scores: dict) -> list[dict]:
    return [{"span": span, "part": p, "rms_n": s.rms, "rms_bw": s.rms_bw, "r2": s.r2,
             "peak1": s.peak1, "peak2": s.peak2} for span, parts in scores.items()
            for p, s in parts.items()]


def _table(before: list, after: list, weight: float) -> list[str]:
    lines = ["| span | part | RMS before [N / BW] | RMS after [N / BW] | R² before | R² after | "
             "1st peak meas / before / after [BW] | 2nd peak meas / before / after [BW] |",
             "|---|---|---|---|---|---|---|---|"]
    for b, a in zip(before, after):
        pk = [f"{b[k][0] / weight:.2f} / {b[k][1] / weight:.2f} / {a[k][1] / weight:.2f}"
              for k in ("peak1", "peak2")]
        lines.append(f"| {b['span']} | {b['part']} | {b['rms_n']:.0f} / {b['rms_bw']:.2f} | "
                     f"{a['rms_n']:.0f} / {a['rms_bw']:.2f} | {b['r2']:.2f} | {a['r2']:.2f} | "
                     f"{pk[0]} | {pk[1]} |")
    return lines


def main(path: Path = HERE / "invivo_loop.yaml", run: str | None = None,
         overrides: dict | None = None, root: Path | None = None, progress=print) -> Path:
    t0 = time.perf_counter()
    sc, run_dir = study.start_run(path, overrides, run, root, progress)
    exp = sc.experiment
    if type(exp).__name__ != "InvivoLoop":
        raise InputError("the scenario's experiment is not an in-vivo loop", file=path,
                         key="experiment.kind", expected="invivo_loop")
    if exp.fit is None:
        raise InputError("the in-vivo loop needs the trial it fits", file=path,
                         key="experiment.fit", expected="a gait_fd scenario file")
    loop = exp.loop
    unknown = sorted(set(loop.channels) - set(TRAY_CHANNELS))
    if unknown:
        raise InputError(f"no channel {', '.join(unknown)} at gait level", file=path,
                         key="experiment.loop.channels",
                         expected="some of " + ", ".join(TRAY_CHANNELS))
    model = GaitModel(exp.fit)
    for trial in (model, GaitModel(exp.held_out) if exp.held_out is not None else None):
        if trial is not None and trial.scenario.experiment.implant_loads is None:
            raise InputError("the trial has no measured implant loads", file=trial.path,
                             key="experiment.implant_loads",
                             expected="the implant's contact loads")
    progress(f"fit ({exp.fit.name}): the IK, run once for every candidate")
    ik = model.prepare_ik(run_dir / "fit" / "ik", progress)
    weight = ik.mass * 9810.0
    loads = read_contact_loads(model.scenario.experiment.implant_loads)
    measured = {k: v for k, v in measured_series(loads).items() if k in loop.channels}
    progress(f"fit: residual loop over {', '.join(loop.candidates)}")
    t1 = time.perf_counter()
    # Only the samples the model predicts: after its settle, to the IK's end.
    span = (float(ik.result.time[0]) + model.scenario.experiment.fd.settle,
            float(ik.result.time[-1]))
    result = run_loop(model, measured, Settings.from_scenario(loop), noise=dict(loop.noise),
                      window=span, progress=progress)
    write_report(run_dir / "fit", result, title=f"Residual loop on the implant's forces, "
                 f"{exp.fit.name}")
    fit_wall = time.perf_counter() - t1
    fit = {"before": _rows(_scores(result.predicted_before, loads, weight,
                                   _stance(result.predicted_before))),
           "after": _rows(_scores(result.predicted_after, loads, weight,
                                  _stance(result.predicted_after)))}
    summary = {"fit": {"scenario": str(exp.fit), "decision": result.decision,
                       "outcome": result.outcome, "chosen": result.chosen,
                       "found": result.found, "runs": result.runs, "wall_s": fit_wall,
                       "weight_n": weight, "scores": fit,
                       "candidates": [c.as_dict() for r in result.rounds
                                      for c in r.candidates],
                       "signature": result.signature}}
    if exp.held_out is not None:
        # What the fit chose, found or only partly explaining, is applied unchanged.
        ho = held_out(exp.held_out, result.chosen, run_dir / "held_out", progress)
        summary["held_out"] = {"scenario": str(exp.held_out), "applied": result.chosen,
                               "weight_n": ho["weight"], "reached": ho["reached"],
                               "scored_s": ho["scored"],
                               "scores": {k: _rows(v) for k, v in ho["scores"].items()}}
    summary["anchors"] = list(ANCHORS)
    summary["wall_s"] = time.perf_counter() - t0
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    (run_dir / "summary.md").write_text(_markdown(summary))
    progress(f"done in {summary['wall_s']:.0f} s -> {run_dir / 'summary.md'}")
    return run_dir


def _markdown(s: dict) -> str:
    f = s["fit"]
    lines = ["# The loop on the implant's measured forces", "",
             f"Fitted on {Path(f['scenario']).name}: **{f['outcome']}** ({f['runs']} model "
             f"runs, {f['wall_s']:.0f} s; the full report in fit/residual_loop.md).", "",
             f"Effects chosen: {f['chosen'] or 'none'}.", "",
             "## The fitted trial", ""]
    lines += _table(f["scores"]["before"], f["scores"]["after"], f["weight_n"])
    lines += ["", "Candidates (every one the loop scored):", "",
              "| candidate | stage | held-out share of excess | removal vs its null | fit |",
              "|---|---|---|---|---|"]
    for c in f["candidates"]:
        lines.append(f"| {c['name']} | {c.get('stage', '')} | "
                     f"{c.get('explained_excess', float('nan')):.3f} | "
                     f"{c.get('significance', float('nan')):.1f} σ | {c.get('values')} |")
    if f["decision"] != "found":
        lines += ["", "Residual left (signature): " + "; ".join(
            f"{x['channel']} {x['share']:.2f} of the sum of squares, bias share "
            f"{x['bias_share']:.2f}" for x in f["signature"])]
    if "held_out" in s:
        h = s["held_out"]
        lines += ["", f"## The held-out trial, {Path(h['scenario']).name}", "",
                  f"Applied unchanged: {h['applied'] or 'nothing (nothing was chosen)'}. "
                  "Before: blind (nothing fitted to any measured force). Runs: before "
                  f"{h['reached']['before']}; after {h['reached']['after']}. Both scored over "
                  f"{h['scored_s'][0]:.3f}–{h['scored_s'][1]:.3f} s, in the blind run's stance.",
                  ""]
        lines += _table(h["scores"]["before"], h["scores"]["after"], h["weight_n"])
    lines += ["", "Published anchors (blind, other subjects and years):"]
    lines += [f"- {a}" for a in s["anchors"]]
    lines += ["", "Targets after the loop: total RMS ≤ 0.25 BW and R² ≥ 0.9 on the held-out "
              "trial, medial RMS ≤ 0.2 BW."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(study.cli(main, HERE / "invivo_loop.yaml", __doc__.splitlines()[0]))
