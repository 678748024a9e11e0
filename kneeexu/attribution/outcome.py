"""What the loop found: candidates' fits and scores, rounds, the verdict and the residual's
signature. The verdict is "found" only for effects that passed the adequacy test
(docs/residual_loop_rules.md); a fit that failed it is "partly explained", never "selected"."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .adequacy import Floor
from .fit import rss
from .space import ResidualSpace


@dataclass
class CandidateResult:
    """One candidate's fit and scores (sums of squares in noise units)."""

    name: str
    description: str
    parameters: tuple[str, ...]
    units: tuple[str, ...]
    values: dict = field(default_factory=dict)
    uncertainty: dict = field(default_factory=dict)
    uncertainty_source: str = ""
    fold_values: tuple = ()
    agreement: list = field(default_factory=list)   # adequacy.Agreement per fold scheme
    rss: float = math.nan
    rss_held_out: float = math.nan
    held_out_by: str = "linearised"        # linearised | runs
    explained: float = math.nan            # in-sample share of the baseline sum of squares
    explained_held_out: float = math.nan   # the same on held-out data
    explained_excess: float = math.nan     # held-out share of the excess (NaN: none)
    score: float = -math.inf               # explained_excess − penalty × k
    # The held-out removal against the same removal on what a right model leaves (the
    # controls' artefacts or white noise), in its standard deviations: ranks and selects.
    significance: float = -math.inf
    stage: str = "screened"                # screened | refined | failed
    converged: bool | None = None          # refined: did the fresh-signature check pass
    runs: int = 0
    message: str = ""

    @property
    def k(self) -> int:
        return len(self.parameters)

    @property
    def agrees(self) -> bool:
        return all(a.ok for a in self.agreement)

    def as_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("name", "description", "values", "uncertainty",
                                           "uncertainty_source", "rss", "rss_held_out",
                                           "held_out_by", "explained", "explained_held_out",
                                           "explained_excess", "score", "significance", "stage",
                                           "converged",
                                           "runs", "message")}
        d["parameters"] = [{"name": p, "unit": u} for p, u in zip(self.parameters, self.units)]
        d["fold_values"] = [dict(zip(self.parameters, map(float, v))) for v in self.fold_values]
        d["agreement"] = [a.as_dict() for a in self.agreement]
        return finite(d)


@dataclass
class Round:
    rss_before: float
    z_before: float
    decision: str                  # selected | unexplained | within noise
    candidates: list = field(default_factory=list)
    selected: CandidateResult | None = None
    rss_after: float = math.nan
    z_after: float = math.nan
    # Why the selected effect is not found (empty: it passed the adequacy test).
    failed: list = field(default_factory=list)

    @property
    def adequate(self) -> bool:
        return self.selected is not None and not self.failed


@dataclass
class LoopResult:
    """The loop's outcome: rounds, the chosen effects {name: values}, predictions before and
    after (as compared, i.e. with comparison effects applied), comparisons, the floor, the
    verdict's failed tests and the residual signature left at the end."""

    space: ResidualSpace
    settings: object
    floor: Floor
    rounds: list
    chosen: dict
    predicted_before: dict
    predicted_after: dict
    before: dict
    after: dict
    signature: list
    runs: int
    rss_before: float
    rss_after: float
    failed: list = field(default_factory=list)
    joint: dict | None = None      # the joint refit of several effects: runs, converged

    @property
    def z_after(self) -> float:
        return self.floor.z(self.rss_after)

    @property
    def decision(self) -> str:
        """found | partly explained | unexplained | within noise."""
        if self.chosen:
            return "partly explained" if self.failed else "found"
        return self.rounds[-1].decision if self.rounds else "within noise"

    @property
    def explained_share(self) -> float:
        """Share of the initial excess over the floor that the chosen effects remove."""
        excess = self.rss_before - self.floor.mean
        return (self.rss_before - self.rss_after) / excess if excess > 0 else math.nan

    @property
    def outcome(self) -> str:
        """One line for a person: what was found and what is left."""
        names = ", ".join(self.chosen)
        if self.decision == "found":
            return f"found {names}; the rest within noise"
        if self.decision == "partly explained":
            verb = "accounts" if len(self.chosen) == 1 else "account"
            return (f"partly explained: {names} {verb} for {100 * self.explained_share:.0f} % "
                    f"of the excess, the rest unexplained ({'; '.join(self.failed)})")
        return self.decision

    @property
    def found(self) -> list[str]:
        """Effects the adequacy test accepted (none when the rest is unexplained)."""
        return list(self.chosen) if self.decision == "found" else []

    def as_dict(self) -> dict:
        def metrics(c):
            return {k: m.as_dict() for k, (a, m) in c.items()}
        st = self.settings
        return finite({
            "decision": self.decision, "outcome": self.outcome, "chosen": self.chosen,
            "found": self.found, "failed": self.failed, "runs": self.runs,
            "samples": self.space.n, "noise": self.space.sigma, "floor": self.floor.as_dict(),
            "rss_before": self.rss_before, "rss_after": self.rss_after,
            "z_after": self.z_after, "explained_share": self.explained_share,
            "joint": self.joint,
            "settings": {k: getattr(st, k) for k in
                         ("candidates", "penalty", "threshold", "significance", "agreement",
                          "refine_top", "max_iterations", "restarts", "max_effects")},
            "rounds": [{"rss_before": r.rss_before, "z_before": r.z_before,
                        "decision": r.decision, "rss_after": r.rss_after,
                        "z_after": r.z_after, "failed": r.failed,
                        "selected": r.selected.name if r.selected else None,
                        "candidates": [c.as_dict() for c in r.candidates]}
                       for r in self.rounds],
            "before": metrics(self.before), "after": metrics(self.after),
            "signature": self.signature})


def finite(obj):
    """JSON-ready: NaN and infinity as None, numpy scalars as Python ones."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    if isinstance(obj, np.generic):
        return finite(obj.item())
    return obj


def signature(space: ResidualSpace, r: np.ndarray) -> list[dict]:
    """Where a residual lives: per channel its share of the sum of squares, RMS (σ units and
    the channel's internal unit), the share that is a constant bias, and the dominant period
    of what varies (from a zero-padded periodogram of the residual resampled uniformly)."""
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
            # Zero-padded 8x: the peak between the bins of a short record, not the nearest
            # bin (over 2 s the bins are 0.5 Hz apart).
            pad = 8 * len(x)
            spec = np.abs(np.fft.rfft(x * np.hanning(len(x)), n=pad)) ** 2
            f = np.fft.rfftfreq(pad, t[1] - t[0])
            lowest = 8  # below the first unpadded bin: the window's own leakage of the mean
            if len(spec) > lowest + 1:
                i = lowest + int(np.argmax(spec[lowest:]))
                period = float(1.0 / f[i])
        out.append({"channel": c.name, "unit": c.unit, "share": float(rss(rc) / total),
                    "rms": rms, "rms_sigma": float(np.sqrt(np.mean(rc ** 2))),
                    "bias": bias, "bias_share": float(bias ** 2 / max(rms ** 2, 1e-300)),
                    "dominant_period": period})
    return finite(out)
