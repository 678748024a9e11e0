"""The loop's report: ``<stem>.md`` (outcome, floor, error before/after per channel, the effect
with fitted values, uncertainty and adequacy tests, every candidate's scores), ``<stem>.json`` (the same, machine
readable), ``<stem>_channels_before.png`` / ``_after.png`` (measured vs predicted with the
residual underneath) and ``<stem>_candidates.png`` (scores against the threshold)."""

from __future__ import annotations

import json
from pathlib import Path

from ..plots import plt
from ..residuals.report import plot_channels
from ..units import from_internal

DISPLAY = {"rad": "deg"}


def display_units(result) -> dict:
    return {c.name: DISPLAY.get(c.unit, c.unit) for c in result.space.channels}


def _value(v, unit) -> str:
    shown = DISPLAY.get(unit, unit)
    text = f"{from_internal(v, shown):.4g}"
    return text if shown == "1" else f"{text} {shown}"


def _fit_text(c) -> str:
    """Fitted values, ± their uncertainty where the candidate was refined (a screened one
    has only its linearised estimate)."""
    if not c.values:
        return "-"
    units = dict(zip(c.parameters, c.units))
    parts = []
    for p in c.parameters:
        text = f"{p} = {_value(c.values[p], units[p])}"
        if p in c.uncertainty:
            text += f" ± {_value(c.uncertainty[p], units[p])}"
        parts.append(text)
    return ", ".join(parts)


def _agreement_text(c) -> str:
    if not c.agreement:
        return "-"
    return ", ".join(f"{a.scheme} {a.ratio:.1f}σ{'' if a.ok else ' ✗'}" for a in c.agreement)


def markdown(result, title: str) -> str:
    du = display_units(result)
    st, fl, n = result.settings, result.floor, result.space.n
    lines = [f"# {title}", "",
             f"**Outcome: {result.outcome}**", "",
             f"{n} samples over {len(result.space.channels)} channels; "
             f"{result.runs} model runs. Residuals are in units of each channel's noise level "
             "(σ below). The floor is the sum of squares a right model leaves: "
             f"{fl.mean:.4g} ± {fl.scatter:.3g}, from {fl.source}. z = (sum of squares − "
             "floor) / its scatter.", "",
             f"Sum of squares {result.rss_before:.4g} before, {result.rss_after:.4g} after "
             f"(z = {fl.z(result.rss_before):.1f} → {result.z_after:.1f}).", "",
             f"Rules (docs/residual_loop_rules.md): each candidate's held-out removal (each "
             f"fold's fit run and scored on the other fold) is compared with the same removal "
             f"on what a right model leaves ({fl.source}). Where the baseline's z ≥ "
             f"{st.significance:g}, candidates rank by the held-out share of the excess "
             f"removed − {st.penalty:g} × parameters and the best must reach {st.threshold:g}; "
             f"at the floor they rank by their removal against its null. The best is "
             f"selected if that removal beats its null by {st.significance:g} σ. A selected "
             f"effect is **found** only if what is left "
             f"has z ≤ {st.significance:g}, its fits to the two folds of every scheme "
             f"(halves, interleaved blocks, channel groups) agree within {st.agreement:g} σ, "
             f"and its fit converged; otherwise the outcome is \"partly explained\". Up to "
             f"{st.max_effects} effect(s).", ""]
    lines += ["## Error per channel", "",
              "| channel | σ (noise) | RMS before | RMS after | bias before | bias after |",
              "|---|---|---|---|---|---|"]
    for name, (_, mb) in result.before.items():
        u = du[name]
        b, a = mb.as_dict(u), result.after[name][1].as_dict(u)
        lines.append(f"| {name} | {from_internal(result.space.sigma[name], u):.3g} {u} | "
                     f"{b['rms']:.3g} {u} | {a['rms']:.3g} {u} | {b['bias']:.3g} {u} | "
                     f"{a['bias']:.3g} {u} |")
    for i, rnd in enumerate(result.rounds, 1):
        verdict = rnd.decision
        if rnd.selected:
            verdict = "found" if rnd.adequate else "partly explained"
        lines += ["", f"## Round {i}: {verdict}", "",
                  f"Baseline sum of squares {rnd.rss_before:.4g} (z = {rnd.z_before:.1f})"
                  + (f"; after {rnd.rss_after:.4g} (z = {rnd.z_after:.1f})"
                     if rnd.selected else ""), ""]
        if rnd.selected:
            c = rnd.selected
            lines += [f"Best: **{c.name}** ({c.description}): {_fit_text(c)} "
                      f"(uncertainty: {c.uncertainty_source}).", ""]
            lines += ([f"Not found: {'; '.join(rnd.failed)}.", ""] if rnd.failed else
                      ["It passes the adequacy test.", ""])
        if rnd.candidates:
            lines += ["| candidate | k | stage | converged | removal vs its null | held-out "
                      "share of excess | share score | fit | fold agreement | note |",
                      "|---|---|---|---|---|---|---|---|---|---|"]
            for c in rnd.candidates:
                conv = {None: "-", True: "yes", False: "no"}[c.converged]
                lines.append(f"| {c.name} | {c.k} | {c.stage} | {conv} | "
                             f"{c.significance:.1f} σ | {c.explained_excess:.3f} "
                             f"({c.held_out_by}) | {c.score:.3f} | {_fit_text(c)} | "
                             f"{_agreement_text(c)} | {c.message or ''} |")
    if result.joint is not None:
        j = result.joint
        lines += ["", "## Joint refit", "",
                  f"All chosen effects refitted together: {j['values']}; converged: "
                  f"{'yes' if j['converged'] else 'no'}; {j['runs']} runs; fold agreement: "
                  + ", ".join(f"{a['scheme']} {a['ratio']:.1f}σ" for a in j["agreement"]), ""]
    lines += ["", "## Residual left (signature)", "",
              "| channel | share of sum of squares | RMS | bias share | dominant period |",
              "|---|---|---|---|---|"]
    for s in result.signature:
        u = DISPLAY.get(s["unit"], s["unit"])
        period = s["dominant_period"]
        lines.append(f"| {s['channel']} | {s['share']:.2f} | "
                     f"{from_internal(s['rms'], u):.3g} {u} | {s['bias_share']:.2f} | "
                     f"{'-' if period is None else f'{period:.3g} s'} |")
    return "\n".join(lines) + "\n"


def plot_candidates(path: Path, result) -> Path:
    rnd = result.rounds[-1] if result.rounds else None
    fig, ax = plt.subplots(figsize=(7.0, 3.5), dpi=100)
    if rnd and rnd.candidates:
        names = [c.name for c in rnd.candidates]
        scores = [max(c.significance, -5.0) for c in rnd.candidates]
        colours = ["C2" if rnd.selected is c and rnd.adequate else
                   "C1" if rnd.selected is c else "C0" for c in rnd.candidates]
        ax.barh(names, scores, color=colours)
        ax.axvline(result.settings.significance, color="C3", ls="--", label="significance")
        ax.invert_yaxis()
        ax.legend(fontsize=8)
    ax.set_xlabel("held-out removal against its null [σ]")
    ax.set_title(f"candidates, last round: {result.decision}", fontsize=9)
    ax.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def write_report(out_dir: Path, result, stem: str = "residual_loop",
                 title: str = "Residual loop") -> dict[str, Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    du = display_units(result)
    paths = {"markdown": out_dir / f"{stem}.md", "json": out_dir / f"{stem}.json"}
    paths["markdown"].write_text(markdown(result, title))
    paths["json"].write_text(json.dumps(result.as_dict(), indent=2) + "\n")
    paths["before"] = plot_channels(out_dir / f"{stem}_channels_before.png", result.before, du)
    paths["after"] = plot_channels(out_dir / f"{stem}_channels_after.png", result.after, du)
    paths["candidates"] = plot_candidates(out_dir / f"{stem}_candidates.png", result)
    return paths
