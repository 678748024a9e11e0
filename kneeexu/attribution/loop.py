"""The residual loop: find which candidate effect explains a residual, fit it, check the fit
is right, add it, rerun. The rules are in docs/residual_loop_rules.md.

For each round (at most ``max_effects``):

1. Baseline: the model as it stands (with the effects selected so far) against the
   measurement, as a residual vector in noise units (:class:`~.space.ResidualSpace`), and its
   z against the floor, what a right model leaves (:class:`~.adequacy.Floor`: from
   nothing-hidden controls where given, else white noise).
2. Signatures: one run per model parameter, each displaced by its step from the current value
   (runs in parallel processes); comparison effects (clock, frame offsets) need no run.
3. Screen: a bounded linearised least-squares fit per candidate, its held-out removal
   compared with the same removal on what a right model leaves (its null).
4. Refine the ``refine_top`` best-ranked model effects (and every comparison effect, which
   is cheap) by real runs (:mod:`.refine`): a continuation along the screening fit, secant
   Gauss–Newton steps, then fresh signatures until the neighbourhood reaches no lower (else
   "not converged").
5. Score by real runs: each fold's fit run and scored on the other fold.
6. Rank: where the baseline stands out of the floor (z ≥ ``significance``), by the held-out
   share of the excess removed minus ``penalty`` per parameter; at the floor, by the removal
   against its null. Select the best if its removal beats its null by ``significance``
   standard deviations and, out of the floor, its share score reaches ``threshold``. Nothing selected:
   "within noise" (baseline at the floor) or "unexplained" with the residual's signature.
7. Adequacy: the selected effect is found only if what is left is at the floor, its fits to
   independent folds (halves, interleaved blocks, channel groups) agree and its fit
   converged inside its range (not on a bound); otherwise the outcome is "partly explained"
   and the next round looks in what is left. Several effects found are refitted jointly at the end.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .. import effects as fx
from ..errors import InputError
from ..residuals import Series, compare
from ..sweeps.engine import Engine
from . import adequacy
from .adequacy import Floor
from .fit import Linearisation, held_out, rss
from .outcome import CandidateResult, LoopResult, Round, signature
from .refine import Block, fresh_steps, joint_refit, refine_comparison, secant, values, vectors
from .refine import STILL, displaced
from .space import ResidualSpace


@dataclass(frozen=True)
class Settings:
    """How the loop decides. significance [standard deviations]: an effect's held-out removal
    must beat its null by that much to be selected, and what it leaves must be within that
    much of the floor (its scatter) to be found. penalty and threshold are shares of the
    baseline's excess sum of squares over the floor: where the baseline stands out of the
    floor, an effect must also remove threshold + penalty × k of it on held-out data.
    agreement: how many standard deviations two fold fits may differ by. restarts: fresh
    signatures that end a refinement and check it converged."""

    candidates: tuple[str, ...]
    # Each parameter must pay for itself: 10 % of the excess (measured: at 5 % the 5-parameter
    # frame offset was chosen to soak up skin artifact with nothing hidden; at 10 % it is not).
    penalty: float = 0.1
    threshold: float = 0.1
    significance: float = 5.0
    agreement: float = 3.0
    refine_top: int = 2
    max_iterations: int = 8
    restarts: int = 6
    max_effects: int = 1
    workers: int | None = None

    @classmethod
    def from_scenario(cls, loop, **changes) -> "Settings":
        """From a scenario's ``loop`` section
        (:class:`kneeexu.scenario.loop_schema.ResidualLoop`)."""
        fields = dict(candidates=tuple(loop.candidates), penalty=loop.penalty,
                      threshold=loop.threshold, significance=loop.significance,
                      agreement=loop.agreement, refine_top=loop.refine_top,
                      max_iterations=loop.max_iterations, restarts=loop.restarts,
                      max_effects=loop.max_effects, workers=loop.workers)
        return cls(**{**fields, **changes})

    def __post_init__(self):
        for name in self.candidates:
            fx.get(name)
        if not self.candidates:
            raise InputError("no candidate effects", key="candidates",
                             expected="names from kneeexu.effects.EFFECTS")


class _Evaluator:
    """Predictions for sets of chosen effects, cached by their model part (comparison effects
    only re-adjust a cached prediction)."""

    def __init__(self, model, space: ResidualSpace, runner: Engine):
        self.model, self.space, self.runner = model, space, runner
        self.cache: dict[str, dict] = {}

    def _key(self, chosen: dict) -> str:
        return json.dumps(fx.model_part(chosen), sort_keys=True)

    def overrides(self, chosen: dict) -> dict:
        return fx.overrides(self.model.scenario, fx.model_part(chosen))

    def predictions(self, chosen_list: list[dict]) -> list:
        """Predicted channels (comparison effects applied) or an exception, per chosen set."""
        todo = {}
        for chosen in chosen_list:
            key = self._key(chosen)
            if key not in self.cache and key not in todo:
                todo[key] = self.overrides(chosen)
        if todo:
            for key, out in zip(todo, self.runner.map(self.model, list(todo.values()))):
                self.cache[key] = out
        results = []
        for chosen in chosen_list:
            pred = self.cache[self._key(chosen)]
            results.append(pred if isinstance(pred, Exception) else fx.adjusted(pred, chosen))
        return results

    def residuals(self, chosen_list: list[dict]) -> list:
        out = []
        for pred in self.predictions(chosen_list):
            if isinstance(pred, Exception):
                out.append((pred, None))
                continue
            try:
                out.append((self.space.vector(pred), pred))
            except InputError as exc:
                out.append((exc, None))
        return out


def _score(c: CandidateResult, lin: Linearisation, space, r0, penalty, floor: Floor,
           rss_held_out=None):
    """Scores from the linearisation, or from the real runs' held-out sum of squares."""
    rss0 = rss(r0)
    c.rss = rss(lin.r)
    if rss_held_out is None:
        ho = held_out(lin, space.fold, r0)
        c.fold_values, rss_held_out = ho.p_fold, ho.rss_held_out
    c.rss_held_out = rss_held_out
    c.explained = 1.0 - c.rss / rss0
    c.explained_held_out = 1.0 - rss_held_out / rss0
    excess = rss0 - floor.mean  # at or under the floor there is no excess to share
    c.explained_excess = (rss0 - rss_held_out) / excess if excess > 0 else math.nan
    c.score = c.explained_excess - penalty * c.k
    c.significance = adequacy.removal_null(lin, space.fold, floor).z(rss0 - rss_held_out)


def run_loop(model, measured: dict[str, Series], settings: Settings, *, noise=None,
             split="halves", window=None, noise_floor=None, controls=None,
             progress=print) -> LoopResult:
    """Run the loop of this module's docstring. ``model``: picklable ``model(overrides) ->
    {channel: Series}`` with a ``scenario`` attribute (the validated base scenario the effects
    change); ``measured``: {channel: Series}; ``noise``: {channel: σ} internal units (missing:
    estimated); ``split``/``window``/``noise_floor``: see :class:`ResidualSpace`;
    ``controls``: nothing-hidden measurements ({channel: Series} each: the same lab filming
    the baseline model's own motion) that set the floor and the uncertainty; None: white
    noise at σ."""
    space = ResidualSpace(measured, noise, window=window, split=split, noise_floor=noise_floor)
    with Engine(settings.workers) as runner:
        ev = _Evaluator(model, space, runner)
        chosen: dict = {}
        (r0, pred0), = ev.residuals([chosen])
        if isinstance(r0, Exception):
            raise InputError(f"the model's baseline run failed: {r0}", key="model")
        floor = (Floor.from_controls(space.n, [space.artefact(c, pred0) for c in controls])
                 if controls else Floor.white(space.n))
        progress(f"  floor: {floor.mean:.4g} ± {floor.scatter:.3g} ({floor.source})")
        predicted_before, rss_first = pred0, rss(r0)
        rounds = []
        for _ in range(settings.max_effects):
            rnd = _round(ev, chosen, r0, pred0, settings, floor, progress)
            rounds.append(rnd)
            if rnd.decision != "selected":
                break
            chosen = {**chosen, rnd.selected.name: rnd.selected.values}
            (r0, pred0), = ev.residuals([chosen])
            rnd.rss_after, rnd.z_after = rss(r0), floor.z(rss(r0))
            rnd.failed = _failed_tests(rnd, settings)
            progress(f"  selected {rnd.selected.name} {rnd.selected.values}: sum of squares "
                     f"{rnd.rss_before:.4g} -> {rnd.rss_after:.4g} (floor {floor.mean:.4g}, "
                     f"z = {rnd.z_after:.1f})" + (f"; not found: {'; '.join(rnd.failed)}"
                                                   if rnd.failed else "; found"))
            if rnd.adequate:
                break
        joint = None
        if len(chosen) > 1:
            chosen, r0, state = joint_refit(ev, chosen, r0, settings.restarts,
                                            _sd(floor, space), progress)
            (r0, pred0), = ev.residuals([chosen])
            joint = {"runs": state.runs, "converged": state.converged, "values": chosen,
                     "agreement": [a.as_dict() for a in adequacy.agreement(
                         state.lin, space.fold_schemes(), floor, space.times,
                         settings.agreement)]}
        runs = runner.runs
    failed = _final_failures(rounds, floor, rss(r0), settings, joint) if chosen else []
    # Predictions carry the comparison effects already (a clock offset shifted their times).
    return LoopResult(space, settings, floor, rounds, chosen, predicted_before, pred0,
                      compare(predicted_before, space.measured_series),
                      compare(pred0, space.measured_series), signature(space, r0), runs,
                      rss_first, rss(r0), failed, joint)


def _sd(floor: Floor, space: ResidualSpace):
    """Parameter uncertainty at a linearisation: the step a converged fit no longer needs."""
    return lambda lin: adequacy.uncertainty(lin, floor, space.times)[0]


def _failed_tests(rnd: Round, settings: Settings) -> list[str]:
    """The adequacy tests the selected effect fails, in words (empty: found)."""
    c, out = rnd.selected, []
    if rnd.z_after > settings.significance:
        out.append(f"what is left is {rnd.z_after:.1f} σ above the floor")
    for a in c.agreement:
        if not a.ok:
            out.append(f"its {a.scheme} fold fits differ by {a.ratio:.1f} σ")
    if c.converged is False:
        out.append("its fit did not converge")
    out += on_bounds(c.name, c.values)
    return out


def on_bounds(name: str, fitted: dict) -> list[str]:
    """A fit on a bound of its range, in words: its minimum may lie beyond the range, and the
    uncertainty of a minimum it has not reached means nothing."""
    out = []
    for q in fx.get(name).parameters:
        v = fitted.get(q.name)
        for bound, side in ((q.lower, "lower"), (q.upper, "upper")):
            if v is not None and abs(v - bound) <= STILL * q.difference_step:
                out.append(f"its {q.name} sits on its {side} bound ({bound:g} {q.unit})")
    return out


def _final_failures(rounds, floor: Floor, rss_final, settings, joint) -> list[str]:
    """What keeps the chosen effects from being found, after the last (or joint) fit."""
    z = floor.z(rss_final)
    out = [f"what is left is {z:.1f} σ above the floor"] if z > settings.significance else []
    if joint is not None:
        out += [f"the joint fit's {a['scheme']} fold fits differ by {a['ratio']:.1f} σ"
                for a in joint["agreement"] if not a["ok"]]
        if not joint["converged"]:
            out.append("the joint fit did not converge")
        out += [f for n, v in joint["values"].items() for f in on_bounds(n, v)]
    else:
        out += [f for r in rounds for f in r.failed if "above the floor" not in f]
    return out


def _round(ev: _Evaluator, chosen: dict, r0, pred0, settings: Settings, floor: Floor,
           progress) -> Round:
    space = ev.space
    rss0 = rss(r0)
    z = floor.z(rss0)
    rnd = Round(rss0, z, "within noise")
    # Every candidate is tested against its own null even when the sum of squares is at the
    # floor: an effect with a specific signature can stand out of the lab's artefacts long
    # before the total does (contact stiffness x0.51 left 2123 against a floor of 2202 ± 643).
    progress(f"  baseline: sum of squares {rss0:.4g} over {space.n} samples (floor "
             f"{floor.mean:.4g} ± {floor.scatter:.3g}, z = {z:.1f})")
    names = [c for c in settings.candidates if c not in chosen]
    cands, lins = {}, {}
    # 2. signatures, every model run of every candidate in one parallel batch
    jobs = []
    for name in names:
        e = fx.get(name)
        p0, lo, hi, step = vectors(e)
        cands[name] = CandidateResult(name, e.description, tuple(p.name for p in e.parameters),
                                      tuple(p.unit for p in e.parameters))
        for j in range(e.n_parameters):
            jobs.append((name, j, displaced(p0, lo, hi, step, j)))
    progress(f"  signatures: {len(jobs)} parameter displacements over {len(names)} candidates")
    outs = ev.residuals([{**chosen, name: values(fx.get(name), p)} for name, j, p in jobs])
    columns: dict[str, dict] = {name: {} for name in names}
    for (name, j, p), (r, _) in zip(jobs, outs):
        c = cands[name]
        if isinstance(r, Exception):
            c.stage, c.message = "failed", f"signature run at {values(fx.get(name), p)}: {r}"
            continue
        p0 = vectors(fx.get(name))[0]
        columns[name][j] = (r - r0) / (p[j] - p0[j])
        if not fx.get(name).comparison:
            c.runs += 1
    # 3. screen
    for name in names:
        c = cands[name]
        if c.stage == "failed":
            continue
        e = fx.get(name)
        p0, lo, hi, step = vectors(e)
        J = np.column_stack([columns[name][j] for j in range(e.n_parameters)])
        lins[name] = Linearisation(p0, r0, J, lo, hi, step)
        _score(c, lins[name], space, r0, settings.penalty, floor)
        c.values = values(e, lins[name].solve())
    # 4. refine
    # Out of the floor, the share of the excess a candidate removes ranks it (a specific
    # signature removing part of a large residual is significant, but not the explanation);
    # at the floor there is no excess to share, and significance ranks.
    out_of_floor = z >= settings.significance

    def rank(c):
        return -(c.score if out_of_floor else c.significance)

    model_effects = sorted((n for n in lins if not fx.get(n).comparison),
                           key=lambda n: rank(cands[n]))[:settings.refine_top]
    for name in (n for n in lins if fx.get(n).comparison):
        try:
            lins[name] = refine_comparison(ev, name, lins[name], pred0)
        except InputError as exc:
            cands[name].stage, cands[name].message = "failed", str(exc)
            continue
        cands[name].stage, cands[name].converged = "refined", True
    secant(ev, chosen, model_effects, lins, cands, settings.max_iterations, progress)
    states = fresh_steps(ev, chosen, [Block((n,)) for n in model_effects],
                         [lins[n] for n in model_effects], settings.restarts,
                         _sd(floor, space), progress)
    for n, st in zip(model_effects, states):
        lins[n] = st.lin
        c = cands[n]
        c.stage, c.converged, c.runs = "refined", st.converged, c.runs + st.runs
        c.message = "; ".join(m for m in (c.message, st.message) if m)
    # 5. score by real runs: each fold's fit, scored on the other fold
    refined = [n for n in lins if cands[n].stage == "refined"]
    _held_out_by_runs(ev, chosen, refined, lins, cands, r0, settings, floor)
    schemes = space.fold_schemes()
    for name in refined:
        c, e = cands[name], fx.get(name)
        c.values = values(e, lins[name].p)
        sd, c.uncertainty_source = adequacy.uncertainty(lins[name], floor, space.times)
        c.uncertainty = values(e, sd)
        c.agreement = adequacy.agreement(lins[name], schemes, floor, space.times,
                                         settings.agreement)
    ranked = sorted(cands.values(), key=lambda c: (c.stage != "refined", rank(c)))
    rnd.candidates = ranked
    for c in ranked:
        progress(f"    {c.name:28s} {c.stage:9s} removal {c.significance:7.1f} σ  held-out "
                 f"share of excess {c.explained_excess:7.3f}  {c.values}")
    best = ranked[0] if ranked and ranked[0].stage == "refined" else None
    # Where the baseline stands out of the floor, an effect must also remove a share of the
    # excess that pays for its parameters; below that gate the excess is not defined.
    pays = not out_of_floor or (best is not None and best.score >= settings.threshold)
    if best is not None and best.significance >= settings.significance and pays:
        rnd.decision, rnd.selected = "selected", best
    else:
        rnd.decision = "unexplained" if out_of_floor else "within noise"
    return rnd


def _held_out_by_runs(ev, chosen, names, lins, cands, r0, settings, floor):
    """Each fold's (linearised) fit run for real and its residual scored on the other fold;
    a failed run leaves the candidate with its linearised score and says so."""
    fold = ev.space.fold
    jobs = [(n, f, lins[n].solve(fold == f)) for n in names for f in (0, 1)]
    outs = ev.residuals([{**chosen, n: values(fx.get(n), p)} for n, f, p in jobs])
    total: dict = {n: 0.0 for n in names}   # None: a fold's run failed
    fits: dict = {n: [None, None] for n in names}
    for (n, f, p), (r, _) in zip(jobs, outs):
        if not fx.get(n).comparison:
            cands[n].runs += 1
        if isinstance(r, Exception):
            cands[n].message = "; ".join(m for m in (
                cands[n].message, f"held-out run at {values(fx.get(n), p)}: {r}") if m)
            total[n] = None
        elif total[n] is not None:
            total[n] += rss(r[fold != f])
            fits[n][f] = p
    for n in names:
        c = cands[n]
        if total[n] is not None:
            c.fold_values, c.held_out_by = tuple(fits[n]), "runs"
        _score(c, lins[n], ev.space, r0, settings.penalty, floor, rss_held_out=total[n])
