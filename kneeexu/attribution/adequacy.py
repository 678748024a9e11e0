"""What a right model leaves, and whether a fit is right: the floor, honest uncertainty and
agreement between independent fits (docs/residual_loop_rules.md).

The floor is measured on nothing-hidden controls where they exist (the lab's film of the
baseline model's own motion, other seeds): lab artefacts such as skin slide are smooth and
correlated across channels, so a right model leaves several times the white-noise sum of
squares and the parameters scatter several times their curvature σ. Without controls the floor
is white noise at σ and the uncertainty a block sandwich, and the report says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .fit import Linearisation, rss

SANDWICH_BLOCKS = 8
# Without controls, the null of a candidate's removal is drawn from white noise at σ.
WHITE_DRAWS = 200


@dataclass(frozen=True)
class Floor:
    """Sum of squares a right model leaves: ``mean`` and ``scatter`` (one standard deviation),
    from ``artefacts`` (one vector per control) or white noise (``source`` says which)."""

    mean: float
    scatter: float
    source: str
    artefacts: tuple = field(default=(), repr=False)
    _white: list = field(default_factory=list, repr=False, compare=False)

    @classmethod
    def white(cls, n: int) -> "Floor":
        return cls(float(n), math.sqrt(2.0 * n), "white noise at σ (no controls)")

    @classmethod
    def from_controls(cls, n: int, artefacts) -> "Floor":
        arts = tuple(np.asarray(a, float) for a in artefacts)
        if len(arts) < 2:
            raise ValueError("a floor from controls needs at least 2 of them")
        ss = np.array([rss(a) for a in arts])
        return cls(float(ss.mean()), max(float(ss.std(ddof=1)), math.sqrt(2.0 * n)),
                   f"{len(arts)} nothing-hidden controls", arts)

    @property
    def controlled(self) -> bool:
        return bool(self.artefacts)

    def null_draws(self, n: int) -> tuple:
        """What a right model may leave: the controls' artefacts, or (without controls)
        seeded white-noise draws, made once per floor."""
        if self.artefacts:
            return self.artefacts
        if not self._white or len(self._white[0]) != n:
            rng = np.random.default_rng(0)
            self._white[:] = [rng.standard_normal(n) for _ in range(WHITE_DRAWS)]
        return tuple(self._white)

    def z(self, ss: float) -> float:
        return (ss - self.mean) / self.scatter

    def as_dict(self) -> dict:
        return {"mean": self.mean, "scatter": self.scatter, "source": self.source,
                "controls": len(self.artefacts)}


def at_fit(lin: Linearisation, rows=None) -> Linearisation:
    """The linearisation moved to its own least-squares fit (over ``rows``): uncertainties
    are read from the residual a fit leaves, not from where the linearisation was taken."""
    p = lin.solve(rows)
    return Linearisation(p, lin.predict(p), lin.J, lin.lower, lin.upper, lin.step)


def _scaled(lin: Linearisation, rows=None):
    A = lin.J * lin.step
    return A if rows is None else A[rows]


def response(lin: Linearisation, e: np.ndarray, rows=None) -> np.ndarray:
    """The unbounded linearised fit's parameter change caused by adding ``e`` to the residual
    (over ``rows``): −(AᵀA)⁻¹ Aᵀ e, in parameter units."""
    A = _scaled(lin, rows)
    x = np.linalg.lstsq(A, -(e if rows is None else e[rows]), rcond=None)[0]
    return x * lin.step


def curvature_sd(lin: Linearisation, rows=None) -> np.ndarray:
    """The least-squares σ: s² (AᵀA)⁻¹ with s² = SS/(n − k), at least 1 (the noise level)."""
    A = _scaled(lin, rows)
    r = lin.r if rows is None else lin.r[rows]
    s2 = max(1.0, rss(r) / max(1, len(r) - A.shape[1]))
    cov = np.linalg.pinv(A.T @ A)
    return np.sqrt(np.clip(np.diag(cov), 0.0, None) * s2) * lin.step


def sandwich_sd(lin: Linearisation, times: np.ndarray, rows=None,
                blocks: int = SANDWICH_BLOCKS) -> np.ndarray:
    """Cluster-robust σ with ``blocks`` time blocks across all channels as clusters (the
    residual is correlated in time and between channels; blocks hold that together)."""
    rows = np.ones(len(lin.r), bool) if rows is None else rows
    A, r, t = _scaled(lin, rows), lin.r[rows], times[rows]
    bread = np.linalg.pinv(A.T @ A)
    edges = np.linspace(t.min(), t.max() + 1e-9, blocks + 1)
    idx = np.digitize(t, edges) - 1
    meat = np.zeros((A.shape[1], A.shape[1]))
    for b in range(blocks):
        g = A[idx == b].T @ r[idx == b]
        meat += np.outer(g, g)
    return np.sqrt(np.clip(np.diag(bread @ meat @ bread), 0.0, None)) * lin.step


def held_out_removal(A: np.ndarray, e: np.ndarray, fold: np.ndarray) -> float:
    """How much of the sum of squares of ``e`` a fit along the columns of ``A`` removes on
    held-out data: each fold fitted (unbounded) and scored on the other."""
    total = 0.0
    for train in (0, 1):
        rows = fold == train
        x = np.linalg.lstsq(A[rows], -e[rows], rcond=None)[0]
        total += rss((e + A @ x)[~rows])
    return rss(e) - total


@dataclass(frozen=True)
class Null:
    """What a candidate removes on held-out data from what a right model leaves: mean and
    standard deviation over the controls' artefacts (or white-noise draws)."""

    mean: float
    sd: float

    def z(self, removal: float) -> float:
        return (removal - self.mean) / self.sd


def removal_null(lin: Linearisation, fold: np.ndarray, floor: Floor) -> Null:
    """The held-out removal of a candidate (its signature ``lin.J``) on each control's
    artefact, or on seeded white-noise draws without controls: a candidate with many
    parameters, or one whose signature resembles the lab's artefacts, removes much by chance,
    so its removal must beat its own null, not a common threshold."""
    A = _scaled(lin)
    removed = np.array([held_out_removal(A, e, fold) for e in floor.null_draws(len(lin.r))])
    return Null(float(removed.mean()),
                max(float(removed.std(ddof=1)), math.sqrt(2.0 * A.shape[1])))


def uncertainty(lin: Linearisation, floor: Floor, times: np.ndarray) -> tuple[np.ndarray, str]:
    """Standard uncertainty of the fitted parameters and how it was found: the controls'
    scatter of the fit (what the lab alone moves it by) or the block sandwich; at least the
    curvature σ either way."""
    lin = at_fit(lin)
    if floor.controlled:
        x = np.array([response(lin, e) for e in floor.artefacts])
        sd, how = x.std(axis=0, ddof=1), "scatter over the controls"
    else:
        sd, how = sandwich_sd(lin, times), f"block sandwich ({SANDWICH_BLOCKS} blocks)"
    return np.maximum(sd, curvature_sd(lin)), how


@dataclass(frozen=True)
class Agreement:
    """Fits to the two folds of one scheme: values, their difference and its σ (parameter
    units), the largest |difference| / σ and whether it is within ``limit``."""

    scheme: str
    fold_values: tuple
    difference: tuple
    sd: tuple
    ratio: float
    ok: bool

    def as_dict(self) -> dict:
        return {"scheme": self.scheme, "fold_values": [list(map(float, v)) for v in
                                                        self.fold_values],
                "difference": list(map(float, self.difference)),
                "sd": list(map(float, self.sd)), "ratio": float(self.ratio), "ok": self.ok}


def agreement(lin: Linearisation, schemes: dict, floor: Floor, times: np.ndarray,
              limit: float) -> list[Agreement]:
    """Per fold scheme: do the fits to its two folds agree within ``limit`` standard
    deviations of their difference? That σ is the spread of the same difference fitted to the
    controls' artefacts, or the two folds' sandwich σ in quadrature. A scheme with an empty
    fold is left out."""
    out = []
    for name, fold in schemes.items():
        rows = [fold == 0, fold == 1]
        if not all(np.count_nonzero(r) > lin.J.shape[1] for r in rows):
            continue
        fa, fb = at_fit(lin, rows[0]), at_fit(lin, rows[1])
        pa, pb = fa.p, fb.p
        diff = pa - pb
        if floor.controlled:
            d = np.array([response(lin, e, rows[0]) - response(lin, e, rows[1])
                          for e in floor.artefacts])
            sd = d.std(axis=0, ddof=1)
        else:
            sd = np.hypot(sandwich_sd(fa, times, rows[0]), sandwich_sd(fb, times, rows[1]))
        sd = np.maximum(sd, np.hypot(curvature_sd(fa, rows[0]), curvature_sd(fb, rows[1])))
        ratio = float(np.max(np.abs(diff) / np.maximum(sd, 1e-300)))
        out.append(Agreement(name, (pa, pb), tuple(diff), tuple(sd), ratio, ratio <= limit))
    return out
