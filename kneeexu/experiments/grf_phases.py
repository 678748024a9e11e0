"""The predicted ground reaction force scored per phase of each foot's stance, toe-off apart.

The source's force was good except at toe-off; a whole-trial RMS hides where the error is. Each
stance the plates record whole (heel strike and toe-off inside the record, 20 N, at least
0.1 s) is cut into Perry's four stance phases:
- loading response: heel strike to the other foot's toe-off;
- mid stance: to the body over the forefoot (half the single support);
- terminal stance: to the other foot's heel strike;
- pre-swing: to this foot's toe-off, the phase whose force ends at toe-off.

The other foot's toe-off and heel strike come from its own plates where they record them inside
this stance; otherwise from Perry's timing as fractions of the stance (loading response to
10 %, mid stance to 30 %, terminal stance to 50 % of a cycle whose stance ends at 60 %: Perry &
Burnfield 2010, Gait Analysis, 2nd ed., ch. 1), and the table says which. Toe-off on its
own: the time of the predicted foot's "off" event nearest the plates' toe-off, after their heel
strike.

A step beside the plates is not measured: the plates read zero while the foot carries the body
(overground trials put one or two steps on plates). :func:`~.gait_outputs.off_plate_spans`
finds those steps from the IK's own floor contact so that no score compares a stance with that
zero.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .gait_outputs import against_plates, contact_events

PHASES = ("loading response", "mid stance", "terminal stance", "pre-swing")
# Perry's phase ends as fractions of the stance (10, 30 and 50 % of the cycle, stance 60 %).
PERRY = (10.0 / 60.0, 30.0 / 60.0, 50.0 / 60.0)
COMPONENTS = {"vertical": 1, "anterior": 0, "lateral": 2}
# Shorter spans above the threshold are a plate's noise at 20 N, not a stance (JW's plates
# cross it for one sample after a foot leaves).
MIN_STANCE = 0.1  # s


@dataclass(frozen=True)
class Stance:
    foot: str
    on: float              # the plates' heel strike [s]
    off: float             # the plates' toe-off [s]
    bounds: tuple          # the phases' ends, (4,) [s], the last = off
    source: str            # "the other foot's plates" or "Perry's timing"
    predicted_off: float   # the predicted foot's "off" nearest the plates' toe-off after their
    #                        heel strike, or NaN


def stances(time, ours: dict, plates: dict) -> list[Stance]:
    """The stances the plates record whole, per foot; ``ours`` and ``plates``: {foot: (N, 3)
    force [N]} on the clock ``time`` [s] (plates NaN outside their record)."""
    events = {s: contact_events(time, np.nan_to_num(g[:, 1])) for s, g in plates.items()}
    out = []
    for s in plates:
        ons = [t for t, k in events[s] if k == "on"]
        offs = [t for t, k in events[s] if k == "off"]
        other = [events[o] for o in plates if o != s]
        pred = [t for t, k in contact_events(time, ours[s][:, 1]) if k == "off"] \
            if s in ours else []
        for on in ons:
            later = [x for x in offs if x > on]
            if not later or later[0] - on < MIN_STANCE:
                continue
            off = later[0]
            d = off - on
            bounds, source = [on + f * d for f in PERRY] + [off], "Perry's timing"
            if other:
                o_off = [t for t, k in other[0] if k == "off" and on < t < off]
                o_on = [t for t, k in other[0] if k == "on" and on < t < off]
                if o_off and o_on and o_off[0] < o_on[-1]:
                    a, b = o_off[0], o_on[-1]
                    bounds, source = [a, 0.5 * (a + b), b, off], "the other foot's plates"
            # An "off" before this heel strike ends an earlier stance, not this one.
            after = [x for x in pred if x > on]
            near = min(after, key=lambda x: abs(x - off)) if after else float("nan")
            out.append(Stance(s, on, off, tuple(bounds), source, near))
    return out


def stance_scores(found: list[Stance], time, ours: dict, plates: dict,
                  weight: float) -> dict:
    """{"<foot> <component>": (RMS [BW], R²)} over all of a foot's stances in ``found`` (heel
    strike to toe-off by the plates), the span the target scores."""
    out = {}
    for s in dict.fromkeys(st.foot for st in found):
        if s not in ours:
            continue
        inside = np.zeros(len(time), bool)
        for st in found:
            if st.foot == s:
                inside |= (time >= st.on) & (time < st.off)
        for name, i in COMPONENTS.items():
            rms, r2 = against_plates(time[inside], ours[s][inside, i], plates[s][inside, i])
            out[f"{s} {name}"] = (rms / weight, r2)
    return out


def phase_scores(found: list[Stance], time, ours: dict, plates: dict,
                 weight: float) -> list[dict]:
    """Per stance of ``found`` (:func:`stances`), phase and component: {foot, phase,
    component, start, end [s], rms [BW], bias [BW] (ours − plates, mean), r2, samples,
    bounds}."""
    rows = []
    for st in found:
        if st.foot not in ours:
            continue
        starts = (st.on,) + st.bounds[:-1]
        for phase, a, b in zip(PHASES, starts, st.bounds):
            inside = (time >= a) & (time < b)
            for name, i in COMPONENTS.items():
                f, g = ours[st.foot][inside, i], plates[st.foot][inside, i]
                rms, r2 = against_plates(time[inside], f, g)
                seen = np.isfinite(g)
                bias = float(np.mean(f[seen] - g[seen])) / weight if seen.any() else float("nan")
                rows.append({"foot": st.foot, "phase": phase, "component": name, "start": a,
                             "end": b, "rms": rms / weight, "bias": bias, "r2": r2,
                             "samples": int(seen.sum()), "bounds": st.source})
    return rows


def toe_off_lines(found: list[Stance]) -> list[str]:
    """The summary's lines: each stance's toe-off, predicted against the plates."""
    lines = []
    for st in found:
        if np.isfinite(st.predicted_off):
            lines.append(f"- foot {st.foot} toe-off: predicted {st.predicted_off:.3f} s, plates "
                         f"{st.off:.3f} s ({1000 * (st.predicted_off - st.off):+.0f} ms); "
                         f"stance phases from {st.source}")
        else:
            lines.append(f"- foot {st.foot} toe-off: plates {st.off:.3f} s, the predicted foot "
                         "never leaves the floor")
    return lines


def summary_lines(rows: list[dict]) -> list[str]:
    """A markdown table: per foot and phase, RMS [BW] and R² of each component."""
    if not rows:
        return []
    head = " | ".join(f"{c} RMS [BW] | {c} R²" for c in COMPONENTS)
    lines = ["", f"| foot | phase | from–to [s] | {head} |",
             "|---|---|---|" + "---|" * (2 * len(COMPONENTS))]
    keyed = {(r["foot"], r["start"], r["phase"], r["component"]): r for r in rows}
    for foot, start, phase in dict.fromkeys((k[0], k[1], k[2]) for k in keyed):
        cells = []
        for c in COMPONENTS:
            r = keyed[(foot, start, phase, c)]
            cells.append(f"{r['rms']:.3f} | {r['r2']:.2f}")
        end = keyed[(foot, start, phase, "vertical")]["end"]
        lines.append(f"| {foot} | {phase} | {start:.3f}–{end:.3f} | " + " | ".join(cells) + " |")
    return lines


def write_phase_table(path: Path, rows: list[dict]) -> Path:
    """grf_phases.csv: one row per foot, phase and component, units in the header."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["foot", "phase", "component", "start [s]", "end [s]", "rms [BW]",
                    "bias [BW]", "r2 [1]", "samples", "phase bounds from"])
        for r in rows:
            w.writerow([r["foot"], r["phase"], r["component"], f"{r['start']:.4f}",
                        f"{r['end']:.4f}", f"{r['rms']:.6g}", f"{r['bias']:.6g}",
                        f"{r['r2']:.6g}", r["samples"], r["bounds"]])
    return path
