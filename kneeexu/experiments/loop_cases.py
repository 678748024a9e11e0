"""Cases that prove the residual loop on the virtual lab: a hidden change in the effect library,
outside it, or nothing, filmed by a seeded lab, run through the loop and judged against the
truth (docs/residual_loop_rules.md).

Kinds and sizes come from a seeded generator the caller fixes. Judging uses the truth the loop
never sees: an in-library effect must be named and sized within 10 % (and its uncertainty
should cover the truth); an out-of-library change must not come back "found" — unless the
fitted candidate reproduces the measurement as well as the truth does (its sum of squares
within ``significance`` floor scatters of the truth's), which is "indistinguishable from X":
the data cannot tell them apart, so the case is neither a pass nor a fail. Likewise an
in-library effect the loop does not find, whose truth lowers the sum of squares by less than
``significance`` floor scatters, is "below the floor": too small for this lab to name.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import effects as fx
from ..attribution import Settings, run_loop
from ..attribution.fit import rss
from .flexion_model import FlexionModel, tibia_trajectory
from .virtual_kinematics import DEFAULT_LAB, controls, measure

# In-library draws: |value| uniform in the range, random sign (scales: below or above 1).
IN_LIBRARY = {
    "prestrain_cruciates": {"strain": (0.01, 0.06)},
    "prestrain_collaterals": {"strain": (0.01, 0.06)},
    "tibial_load": {"anterior": (10.0, 35.0), "lateral": (10.0, 35.0)},
    "contact_stiffness": {"scale": (0.4, 0.7)},   # or its inverse range, 1.4-2.5
    "clock_offset": {"offset": (0.02, 0.10)},
}
OUT_OF_LIBRARY = ("cruciate_stiffness", "shank_restraint", "acl_insertion", "two_at_once")
CRUCIATES = fx.GROUPS["cruciates"]


@dataclass
class Case:
    """One hidden change: in-library ``effects`` ({effect: values}, the truth the loop should
    find) and/or out-of-library scenario ``overrides``, filmed with ``lab_seed`` and
    ``noise`` [mm]."""

    label: str
    kind: str                      # in-library | out-of-library | nothing
    lab_seed: int
    noise: float = DEFAULT_LAB.noise_sd
    effects: dict = field(default_factory=dict)
    overrides: dict = field(default_factory=dict)
    # Skin ringing on every marker (amplitude [mm], frequency [Hz]): a lab artefact no effect
    # makes, in place of the lab's skin slide.
    wobble: tuple[float, float] | None = None

    @property
    def expected(self) -> str | None:
        return next(iter(self.effects)) if self.kind == "in-library" else None


def _signed(rng, lo, hi):
    return float(rng.choice((-1.0, 1.0)) * rng.uniform(lo, hi))


def cycled(rng: np.random.Generator, names, count: int):
    """``count`` names, cycling through ``names`` in a fresh shuffled order each round (a
    generator: each shuffle draws from ``rng`` only when its round starts, between the
    caller's own draws)."""
    names = list(names)
    for i in range(count):
        if i % len(names) == 0:
            rng.shuffle(names)
        yield names[i % len(names)]


def draw_in_library(rng: np.random.Generator, count: int) -> list[Case]:
    """``count`` single in-library effects, kinds cycling through :data:`IN_LIBRARY` in a
    shuffled order, sizes and signs drawn."""
    cases = []
    for name in cycled(rng, IN_LIBRARY, count):
        if name == "contact_stiffness":
            lo, hi = IN_LIBRARY[name]["scale"]
            s = rng.uniform(lo, hi)
            values = {"scale": float(s if rng.random() < 0.5 else 1.0 / s)}
        elif name == "clock_offset":
            values = {"offset": _signed(rng, *IN_LIBRARY[name]["offset"])}
        else:
            values = {p: _signed(rng, *r) for p, r in IN_LIBRARY[name].items()}
        text = ", ".join(f"{k} {v:.4g}" for k, v in values.items())
        cases.append(Case(f"{name} {text}", "in-library", int(rng.integers(1, 1000)),
                          effects={name: values}))
    return cases


def _out_of_library(rng, kind, scenario) -> tuple[str, dict, dict]:
    bundles = scenario.ligaments.bundles
    if kind == "cruciate_stiffness":
        s = rng.uniform(0.4, 0.7)
        s = float(s if rng.random() < 0.5 else 1.0 / s)
        return (f"cruciate stiffness x{s:.3g}", {}, {"ligaments": {"bundles": {
            b: {"stiffness": bundles[b].stiffness * s} for b in CRUCIATES if b in bundles}}})
    if kind == "shank_restraint":
        k = float(rng.uniform(8000.0, 30000.0))
        return (f"shank rotation restraint {k:.4g} N*mm/rad", {},
                {"experiment": {"shank_rotation_stiffness": k}})
    if kind == "acl_insertion":
        d = _signed(rng, 3.0, 6.0)
        return (f"ACL tibial insertion moved {d:+.3g} mm anterior", {},
                {"ligaments": {"bundles": {b: {"insertion_shift": [d, 0.0, 0.0]}
                                           for b in ("ACL_AM", "ACL_PL")}}})
    if kind == "two_at_once":
        strain = _signed(rng, 0.02, 0.04)
        k = float(rng.uniform(8000.0, 30000.0))
        return (f"collaterals {strain:+.3g} and shank restraint {k:.4g} N*mm/rad",
                {"prestrain_collaterals": {"strain": strain}},
                {"experiment": {"shank_rotation_stiffness": k}})
    raise ValueError(f"unknown out-of-library kind {kind!r}")


def draw_out_of_library(rng: np.random.Generator, count: int, scenario) -> list[Case]:
    """``count`` changes outside the library (kinds of :data:`OUT_OF_LIBRARY` in turn)."""
    cases = []
    for i in range(count):
        label, eff, ov = _out_of_library(rng, OUT_OF_LIBRARY[i % len(OUT_OF_LIBRARY)], scenario)
        cases.append(Case(label, "out-of-library", int(rng.integers(1, 1000)), effects=eff,
                          overrides=ov))
    return cases


def nothing_hidden(seeds, noises) -> list[Case]:
    return [Case(f"nothing hidden, lab noise {n:g} mm, seed {s}", "nothing", int(s), noise=n)
            for n in noises for s in seeds]


class Lab:
    """The loop's set-up on one scenario: the fitted model, its baseline motion and, per lab
    noise level, the nothing-hidden controls (filmed once, shared by every case)."""

    def __init__(self, scenario_path, work_dir: Path):
        self.model = FlexionModel(scenario_path)
        self.work_dir = Path(work_dir)
        self._controls: dict[float, list] = {}
        self._baseline = None

    def lab(self, noise: float, seed: int):
        return dataclasses.replace(DEFAULT_LAB, noise_sd=noise, seed=seed)

    def controls(self, noise: float) -> list:
        if noise not in self._controls:
            run = self._baseline or self.model.run({})
            self._baseline = run
            t, r, p = tibia_trajectory(run)
            out = controls(run.system.knee, t, r, p, self.work_dir / f"controls_{noise:g}",
                           lab=self.lab(noise, DEFAULT_LAB.seed))
            for c in out:
                c.pop("tibia_flexion")
            self._controls[noise] = out
        return self._controls[noise]

    def film(self, case: Case) -> tuple[dict, dict]:
        """(measured channels, the truth's own prediction) of a case."""
        model_fx = fx.model_part(case.effects)
        clock = case.effects.get("clock_offset", {}).get("offset", 0.0)
        overrides = fx._merge(fx.overrides(self.model.scenario, model_fx), case.overrides)
        run = self.model.run(overrides)
        t, r, p = tibia_trajectory(run)
        out = self.work_dir / f"case_{zlib.crc32(case.label.encode()):08x}_{case.lab_seed}"
        meas = measure(run.system.knee, t, r, p, out, lab=self.lab(case.noise, case.lab_seed),
                       clock_offset=clock, wobble=case.wobble)
        meas.pop("tibia_flexion")  # prescribed: the same on both sides
        truth = self.model.outputs(run)
        if clock:
            truth = fx.get("clock_offset").adjusted(truth, {"offset": clock})
        return meas, truth

    def run(self, case: Case, settings: Settings, progress=lambda _m: None):
        """(loop result, sum of squares of the truth's prediction on the loop's samples)."""
        meas, truth = self.film(case)
        res = run_loop(self.model, meas, settings, controls=self.controls(case.noise),
                       progress=progress)
        return res, rss(res.space.vector(truth))


@dataclass
class Judgement:
    verdict: str           # ok | WRONG | indistinguishable from X | below the floor
    named: bool | None = None
    sized: bool | None = None
    covered: bool | None = None
    text: str = ""


def judge(case: Case, res, ss_truth: float) -> Judgement:
    """The verdict of the module docstring; ``ss_truth``: the truth's sum of squares."""
    sig = res.settings.significance
    if case.kind == "nothing":
        ok = res.decision in ("within noise", "unexplained")
        return Judgement("ok" if ok else "WRONG", text=res.outcome)
    if case.kind == "out-of-library":
        if res.decision != "found":
            return Judgement("ok", text=res.outcome)
        name = ", ".join(res.found)
        if res.rss_after <= ss_truth + sig * res.floor.scatter:
            return Judgement(f"indistinguishable from {name}", text=res.outcome)
        return Judgement("WRONG", text=f"misattributed: {res.outcome}")
    expected = case.expected
    truth = case.effects[expected]
    if res.decision != "found" and res.rss_before - ss_truth < sig * res.floor.scatter:
        # The truth itself would not stand out of the lab's scatter: too small to name.
        return Judgement("below the floor", text=res.outcome)
    named = res.found == [expected]
    sized = covered = False
    if named:
        got = res.chosen[expected]
        scale = max(abs(v - fx.get(expected).neutral()[k]) for k, v in truth.items())
        sized = all(abs(got[k] - v) <= 0.1 * scale for k, v in truth.items())
        sd = res.rounds[0].selected.uncertainty
        covered = all(abs(got[k] - v) <= 2.0 * sd[k] for k, v in truth.items())
    verdict = "ok" if named and sized else "WRONG"
    return Judgement(verdict, named, sized, covered, res.outcome)


def fitted_text(res, case: Case) -> str:
    """Fitted ± uncertainty (truth) of the chosen effects."""
    parts = []
    for rnd in res.rounds:
        c = rnd.selected
        if c is None:
            continue
        truth = case.effects.get(c.name, {})
        for p in c.parameters:
            t = truth.get(p)
            parts.append(f"{c.name}.{p} {c.values[p]:.4g} ± {c.uncertainty.get(p, math.nan):.2g}"
                         + (f" ({t:.4g})" if t is not None else ""))
    return "; ".join(parts) or "-"
