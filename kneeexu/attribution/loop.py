"""The residual loop: find which candidate effect explains a residual, fit it, add it, rerun.

For each round (at most ``max_effects``):

1. Baseline: the model as it stands (with the effects selected so far) against the
   measurement, as a residual vector in noise units (:class:`~.space.ResidualSpace`). If its
   sum of squares is within ``significance`` standard deviations of the noise floor (the
   sample count, χ² with n degrees of freedom), there is nothing to explain and the loop stops.
2. Signatures: one run per model parameter, each displaced by its step from the current value
   (runs in parallel processes); comparison effects (clock, frame offsets) need no run.
3. Screen: a bounded linearised least-squares fit per candidate, scored on held-out data.
4. Refine the ``refine_top`` best model effects (and every comparison effect, which is cheap)
   by real runs: bounded Gauss–Newton steps with secant (Broyden) updates of the signature.
5. Score: the share of the baseline's excess over the noise floor that the refined effect
   removes on held-out data (each fold predicted from a fit to the other), minus ``penalty``
   per parameter, so an effect is not chosen for having more knobs.
6. Select the best if its score reaches ``threshold`` and the sum of squares it removes on
   held-out data beats the noise floor's own scatter by ``significance`` standard deviations
   (√(2n) each); otherwise the residual is "unexplained" and its signature (which channels,
   bias or shape, dominant period) is reported. The selected effect's best real run is the
   refit: it becomes the new baseline, and the next round looks for another effect in what
   is left (forward selection: several causes are found one by one, each must pay its way).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from .. import effects as fx
from ..errors import InputError
from ..residuals import Series, compare
from .fit import Linearisation, held_out, rss, uncertainty
from .runner import Runner
from .space import ResidualSpace


@dataclass(frozen=True)
class Settings:
    """How the loop decides. penalty and threshold are shares of the baseline's excess sum of
    squares over the noise floor (removed on held-out data): an effect must remove at least
    threshold + penalty × k of it. significance is in standard deviations of the noise
    floor's own χ² scatter (√(2n)): the baseline must exceed the floor by that much to be
    looked at, and an effect must remove that much on held-out data to be selected."""

    candidates: tuple[str, ...]
    # Each parameter must pay for itself: 10 % of the excess (measured: at 5 % the 5-parameter
    # frame offset was chosen to soak up skin artifact with nothing hidden; at 10 % it is not).
    penalty: float = 0.1
    threshold: float = 0.1
    significance: float = 5.0
    refine_top: int = 2
    max_iterations: int = 8
    max_effects: int = 1
    workers: int | None = None

    @classmethod
    def from_scenario(cls, loop, **changes) -> "Settings":
        """From a scenario's ``loop`` section (:class:`kneeexu.scenario.schema.ResidualLoop`)."""
        fields = dict(candidates=tuple(loop.candidates), penalty=loop.penalty,
                      threshold=loop.threshold, significance=loop.significance,
                      refine_top=loop.refine_top, max_iterations=loop.max_iterations,
                      max_effects=loop.max_effects, workers=loop.workers)
        return cls(**{**fields, **changes})

    def __post_init__(self):
        for name in self.candidates:
            fx.get(name)
        if not self.candidates:
            raise InputError("no candidate effects", key="candidates",
                             expected="names from kneeexu.effects.EFFECTS")


@dataclass
class CandidateResult:
    """One candidate's fit and scores (sums of squares in noise units)."""

    name: str
    description: str
    parameters: tuple[str, ...]
    units: tuple[str, ...]
    values: dict = field(default_factory=dict)
    uncertainty: dict = field(default_factory=dict)
    fold_values: tuple = ()
    rss: float = math.nan
    rss_held_out: float = math.nan
    explained: float = math.nan            # in-sample share of the baseline sum of squares
    explained_held_out: float = math.nan   # the same on held-out data
    explained_excess: float = math.nan     # held-out share of the excess over the noise floor
    score: float = -math.inf               # explained_excess − penalty × k
    stage: str = "screened"                # screened | refined | failed
    runs: int = 0
    message: str = ""

    @property
    def k(self) -> int:
        return len(self.parameters)

    def as_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("name", "description", "values", "uncertainty",
                                           "rss", "rss_held_out", "explained",
                                           "explained_held_out", "explained_excess", "score",
                                           "stage", "runs", "message")}
        d["parameters"] = [{"name": p, "unit": u} for p, u in zip(self.parameters, self.units)]
        d["fold_values"] = [dict(zip(self.parameters, map(float, v))) for v in self.fold_values]
        return _finite(d)


@dataclass
class Round:
    rss_before: float
    z_before: float
    decision: str                  # selected | unexplained | within noise
    candidates: list = field(default_factory=list)
    selected: CandidateResult | None = None
    rss_after: float = math.nan


@dataclass
class LoopResult:
    """The loop's outcome: rounds, the chosen effects {name: values}, predictions before and
    after (as compared, i.e. with comparison effects applied), comparisons and the residual
    signature left at the end."""

    space: ResidualSpace
    settings: Settings
    rounds: list
    chosen: dict
    predicted_before: dict
    predicted_after: dict
    before: dict
    after: dict
    signature: list
    runs: int

    @property
    def decision(self) -> str:
        """The last round's: selected, unexplained or within noise."""
        return self.rounds[-1].decision if self.rounds else "within noise"

    @property
    def outcome(self) -> str:
        """One line for a person: what was found and what is left."""
        if not self.chosen:
            return self.decision
        left = {"selected": "", "unexplained": "; the rest unexplained",
                "within noise": "; the rest within noise"}[self.decision]
        return "selected " + ", ".join(self.chosen) + left

    @property
    def found(self) -> list[str]:
        return list(self.chosen)

    def as_dict(self) -> dict:
        def metrics(c):
            return {k: m.as_dict() for k, (a, m) in c.items()}
        return _finite({
            "decision": self.decision, "outcome": self.outcome, "chosen": self.chosen,
            "runs": self.runs,
            "samples": self.space.n, "noise": self.space.sigma,
            "settings": {k: getattr(self.settings, k) for k in
                         ("candidates", "penalty", "threshold", "significance", "refine_top",
                          "max_iterations", "max_effects")},
            "rounds": [{"rss_before": r.rss_before, "z_before": r.z_before,
                        "decision": r.decision, "rss_after": r.rss_after,
                        "selected": r.selected.name if r.selected else None,
                        "candidates": [c.as_dict() for c in r.candidates]}
                       for r in self.rounds],
            "before": metrics(self.before), "after": metrics(self.after),
            "signature": self.signature})


def _finite(obj):
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.generic):
        return _finite(obj.item())
    return obj


class _Evaluator:
    """Predictions for sets of chosen effects, cached by their model part (comparison effects
    only re-adjust a cached prediction)."""

    def __init__(self, model, space: ResidualSpace, runner: Runner):
        self.model, self.space, self.runner = model, space, runner
        self.cache: dict[str, dict] = {}

    @staticmethod
    def _model_part(chosen: dict) -> dict:
        return {n: v for n, v in chosen.items() if not fx.get(n).comparison}

    def _key(self, chosen: dict) -> str:
        return json.dumps(self._model_part(chosen), sort_keys=True)

    def overrides(self, chosen: dict) -> dict:
        return fx.overrides(self.model.scenario, self._model_part(chosen))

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
            if not isinstance(pred, Exception):
                for n, v in chosen.items():
                    pred = fx.get(n).adjusted(pred, v)
            results.append(pred)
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


def _vectors(effect: fx.Effect):
    ps = effect.parameters
    return (np.array([p.neutral for p in ps]), np.array([p.lower for p in ps]),
            np.array([p.upper for p in ps]), np.array([p.difference_step for p in ps]))


def _values(effect: fx.Effect, p) -> dict:
    return {q.name: float(x) for q, x in zip(effect.parameters, p)}


def _displaced(p0, lower, upper, step, j):
    p = p0.copy()
    p[j] = p0[j] + step[j] if p0[j] + step[j] <= upper[j] else p0[j] - step[j]
    return p


def _score(c: CandidateResult, lin: Linearisation, space, r0, penalty):
    rss0, n = rss(r0), space.n
    ho = held_out(lin, space.fold, r0)
    c.rss = rss(lin.r)
    c.rss_held_out = ho.rss_held_out
    c.explained = 1.0 - c.rss / rss0
    c.explained_held_out = 1.0 - ho.rss_held_out / rss0
    c.explained_excess = (rss0 - ho.rss_held_out) / max(rss0 - n, 1e-12)
    c.score = c.explained_excess - penalty * c.k
    c.fold_values = ho.p_fold
    return ho


def _refine_comparison(ev, base, name, lin0: Linearisation, pred_base):
    """Bounded nonlinear least squares of a comparison effect on the cached prediction."""
    effect = fx.get(name)

    def fun(x):
        p = lin0.p + x * lin0.step
        return ev.space.vector(effect.adjusted(pred_base, _values(effect, p)))

    lo, hi = (lin0.lower - lin0.p) / lin0.step, (lin0.upper - lin0.p) / lin0.step
    x0 = np.clip((lin0.solve() - lin0.p) / lin0.step, lo, hi)
    sol = least_squares(fun, x0, bounds=(lo, hi), diff_step=1e-3)
    p = lin0.p + sol.x * lin0.step
    J = sol.jac / lin0.step
    pred = effect.adjusted(pred_base, _values(effect, p))
    return Linearisation(p, sol.fun, J, lin0.lower, lin0.upper, lin0.step), pred


def run_loop(model, measured: dict[str, Series], settings: Settings, *, noise=None,
             split="halves", window=None, noise_floor=None, progress=print) -> LoopResult:
    """Run the loop of this module's docstring. ``model``: picklable ``model(overrides) ->
    {channel: Series}`` with a ``scenario`` attribute (the validated base scenario the effects
    change); ``measured``: {channel: Series}; ``noise``: {channel: σ} internal units (missing:
    estimated); ``split``/``window``/``noise_floor``: see :class:`ResidualSpace`."""
    space = ResidualSpace(measured, noise, window=window, split=split, noise_floor=noise_floor)
    with Runner(settings.workers) as runner:
        ev = _Evaluator(model, space, runner)
        chosen: dict = {}
        (r0, pred0), = ev.residuals([chosen])
        if isinstance(r0, Exception):
            raise InputError(f"the model's baseline run failed: {r0}", key="model")
        predicted_before = pred0
        rounds = []
        for _ in range(settings.max_effects):
            rnd = _round(ev, chosen, r0, pred0, settings, progress)
            rounds.append(rnd)
            if rnd.decision != "selected":
                break
            chosen = {**chosen, rnd.selected.name: rnd.selected.values}
            (r0, pred0), = ev.residuals([chosen])
            rnd.rss_after = rss(r0)
            progress(f"  selected {rnd.selected.name} {rnd.selected.values}: sum of squares "
                     f"{rnd.rss_before:.4g} -> {rnd.rss_after:.4g} (noise floor {space.n})")
        runs = runner.runs
    # Predictions carry the comparison effects already (a clock offset shifted their times).
    return LoopResult(space, settings, rounds, chosen, predicted_before, pred0,
                      compare(predicted_before, space.measured_series),
                      compare(pred0, space.measured_series), signature(space, r0), runs)


def _round(ev: _Evaluator, chosen: dict, r0, pred0, settings: Settings, progress) -> Round:
    space = ev.space
    n, rss0 = space.n, rss(r0)
    z = (rss0 - n) / math.sqrt(2.0 * n)
    rnd = Round(rss0, z, "within noise")
    progress(f"  baseline: sum of squares {rss0:.4g} over {n} samples (noise floor {n}, "
             f"z = {z:.1f})")
    if z < settings.significance:
        return rnd
    names = [c for c in settings.candidates if c not in chosen]
    cands, lins = {}, {}
    # 2. signatures, every model run of every candidate in one parallel batch
    jobs = []
    for name in names:
        e = fx.get(name)
        p0, lo, hi, step = _vectors(e)
        cands[name] = CandidateResult(name, e.description, tuple(p.name for p in e.parameters),
                                      tuple(p.unit for p in e.parameters))
        for j in range(e.n_parameters):
            jobs.append((name, j, _displaced(p0, lo, hi, step, j)))
    progress(f"  signatures: {len(jobs)} parameter displacements over {len(names)} candidates")
    outs = ev.residuals([{**chosen, name: _values(fx.get(name), p)} for name, j, p in jobs])
    columns: dict[str, dict] = {name: {} for name in names}
    for (name, j, p), (r, _) in zip(jobs, outs):
        c = cands[name]
        if isinstance(r, Exception):
            c.stage, c.message = "failed", f"signature run at {_values(fx.get(name), p)}: {r}"
            continue
        p0 = _vectors(fx.get(name))[0]
        columns[name][j] = (r - r0) / (p[j] - p0[j])
        if not fx.get(name).comparison:
            c.runs += 1
    for name in names:
        c = cands[name]
        if c.stage == "failed":
            continue
        e = fx.get(name)
        p0, lo, hi, step = _vectors(e)
        J = np.column_stack([columns[name][j] for j in range(e.n_parameters)])
        lins[name] = Linearisation(p0, r0, J, lo, hi, step)
        _score(c, lins[name], space, r0, settings.penalty)
        c.values = _values(e, lins[name].solve())
    # 4. refine
    model_effects = sorted((n for n in lins if not fx.get(n).comparison),
                           key=lambda n: -cands[n].score)[:settings.refine_top]
    for name in (n for n in lins if fx.get(n).comparison):
        try:
            lin, _ = _refine_comparison(ev, chosen, name, lins[name], pred0)
        except InputError as exc:
            cands[name].stage, cands[name].message = "failed", str(exc)
            continue
        lins[name] = lin
        cands[name].stage = "refined"
    _refine_model_effects(ev, chosen, model_effects, lins, cands, settings, progress)
    for name, lin in lins.items():
        c = cands[name]
        if c.stage != "refined":
            continue
        ho = _score(c, lin, space, r0, settings.penalty)
        e = fx.get(name)
        c.values = _values(e, lin.p)
        c.uncertainty = _values(e, uncertainty(lin, n, ho.p_fold))
    ranked = sorted(cands.values(), key=lambda c: (c.stage != "refined", -c.score))
    rnd.candidates = ranked
    for c in ranked:
        progress(f"    {c.name:28s} {c.stage:9s} score {c.score:7.3f}  held-out share of "
                 f"excess {c.explained_excess:7.3f}  {c.values}")
    best = ranked[0] if ranked and ranked[0].stage == "refined" else None
    floor_scatter = math.sqrt(2.0 * n)
    if (best is not None and best.score >= settings.threshold
            and rss0 - best.rss_held_out >= settings.significance * floor_scatter):
        rnd.decision, rnd.selected = "selected", best
    else:
        rnd.decision = "unexplained"
    return rnd


def _refine_model_effects(ev, chosen, names, lins, cands, settings, progress):
    """Bounded Gauss–Newton from the screening fit with Broyden (secant) updates of the
    signature: one real run per candidate per iteration, the candidates batched in parallel.
    Measured on the knee: fresh finite-difference signatures at every iterate cost k more runs
    and converged no faster (the response is nonlinear over the step), the secant follows it.
    A candidate ends at its best real evaluation."""
    best = {n: lins[n] for n in names}  # the baseline is a real evaluation
    nxt = {n: lins[n].solve() for n in names}
    active = list(names)
    for it in range(settings.max_iterations):
        if not active:
            break
        outs = ev.residuals([{**chosen, n: _values(fx.get(n), nxt[n])} for n in active])
        still = []
        for n, (r, _) in zip(active, outs):
            cands[n].runs += 1
            if isinstance(r, Exception):
                cands[n].message = f"refinement run at {_values(fx.get(n), nxt[n])}: {r}"
                continue
            lins[n] = lins[n].broyden(nxt[n], r)
            if rss(r) < rss(best[n].r):
                best[n] = lins[n]
            p_new = lins[n].solve()
            if np.max(np.abs(p_new - nxt[n]) / lins[n].step) > 0.02:
                nxt[n] = p_new
                still.append(n)
        progress(f"  refinement {it + 1}: {len(active)} run(s), {len(still)} still moving")
        active = still
    for n in names:
        # The best point, with the latest secant signature (the most information).
        lins[n] = Linearisation(best[n].p, best[n].r, lins[n].J, best[n].lower, best[n].upper,
                                best[n].step)
        cands[n].stage = "refined"


def signature(space: ResidualSpace, r: np.ndarray) -> list[dict]:
    """Where a residual lives: per channel its share of the sum of squares, RMS (σ units and
    the channel's internal unit), the share that is a constant bias, and the dominant period
    of what varies (from a periodogram of the residual resampled uniformly)."""
    total = max(rss(r), 1e-300)
    out = []
    for c, rc in zip(space.channels, space.per_channel(r).values()):
        dev = rc * c.sigma
        rms = float(np.sqrt(np.mean(dev ** 2)))
        bias = float(np.mean(dev))
        period = math.nan
        if len(c.time) >= 8:
            t = np.linspace(c.time[0], c.time[-1], len(c.time))
            x = np.interp(t, c.time, dev - bias)
            spec = np.abs(np.fft.rfft(x * np.hanning(len(x)))) ** 2
            f = np.fft.rfftfreq(len(x), t[1] - t[0])
            if len(spec) > 2:
                i = 1 + int(np.argmax(spec[1:]))
                period = float(1.0 / f[i])
        out.append({"channel": c.name, "unit": c.unit, "share": float(rss(rc) / total),
                    "rms": rms, "rms_sigma": float(np.sqrt(np.mean(rc ** 2))),
                    "bias": bias, "bias_share": float(bias ** 2 / max(rms ** 2, 1e-300)),
                    "dominant_period": period})
    return _finite(out)
