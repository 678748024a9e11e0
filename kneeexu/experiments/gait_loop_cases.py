"""Undeclared effects at gait level: the gait model (:class:`.gait_model.GaitModel`) with a
hidden change plays the subject, a virtual instrumented tray records its tray-frame forces,
and the loop, given only that record, must name and size a change from the library and must
not come back "found" for one outside it (judged as :func:`.loop_cases.judge`).

The virtual tray: the truth's tray-frame forces on the implant's own clock (its 91.3 Hz), plus
white noise of the measurement's σ per channel, seeded per case; the nothing-hidden controls
(the floor) are the baseline recorded the same way with their own seeds. The truth and the
model share the IK, the measured markers' motion: these cases test what the loop makes of the
knee and the controllers, not of markers or plates.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import effects as fx
from ..attribution import run_loop
from ..attribution.fit import rss
from ..residuals import Series
from .gait_model import TRAY_CHANNELS, GaitModel
from .loop_cases import Case, cycled

# In-library draws: |value| uniform in the range (scales: below or above 1, a shift either way).
IN_LIBRARY = {
    "co_contraction": {"share": (0.02, 0.06)},
    "muscle_gains": {"scale": (0.5, 0.8)},
    "implant_ml_offset": {"medial": (1.5, 4.0)},
    "contact_stiffness": {"scale": (0.4, 0.7)},
}
# Outside the gait candidates: the PCL's stiffness (the candidates have its reference strain,
# not its stiffness) and tone on the vasti (co-contraction the flexors' tone is not).
OUT_OF_LIBRARY = ("pcl_stiffness", "vasti_tone")
PCL = ("PCL_AL", "PCL_PM")
VASTI = ("vasmed_r", "vasint_r", "vaslat_r")
RATE = 91.3   # Hz, the implant's record (JW_ngait_og*_contact_loads.csv)


def draw_in_library(rng: np.random.Generator, count: int) -> list[Case]:
    """``count`` single in-library effects, kinds cycling through :data:`IN_LIBRARY`, sizes
    (and signs, for the offset) drawn."""
    out = []
    for name in cycled(rng, IN_LIBRARY, count):
        (param, (lo, hi)), = IN_LIBRARY[name].items()
        v = float(rng.uniform(lo, hi))
        if name in ("muscle_gains", "contact_stiffness"):
            v = v if rng.random() < 0.5 else 1.0 / v
        else:
            v *= 1.0 if name == "co_contraction" or rng.random() < 0.5 else -1.0
        out.append(Case(f"{name} {param} {v:.4g}", "in-library", int(rng.integers(1, 1000)),
                        noise=0.0, effects={name: {param: v}}))
    return out


def draw_out_of_library(rng: np.random.Generator, count: int, scenario) -> list[Case]:
    """``count`` changes outside the gait candidates (kinds of :data:`OUT_OF_LIBRARY` in
    turn)."""
    out = []
    for i in range(count):
        kind = OUT_OF_LIBRARY[i % len(OUT_OF_LIBRARY)]
        if kind == "pcl_stiffness":
            k = float(rng.uniform(0.4, 0.7))
            k = k if rng.random() < 0.5 else 1.0 / k
            bundles = scenario.ligaments.bundles
            ov = {"ligaments": {"bundles": {b: {"stiffness": bundles[b].stiffness * k}
                                            for b in PCL if b in bundles}}}
            label = f"PCL stiffness x{k:.3g}"
        else:
            share = float(rng.uniform(0.02, 0.05))
            ov = {"experiment": {"fd": {"muscles": {"tone": {m: share for m in VASTI}}}}}
            label = f"vasti tone {share:.3g}"
        out.append(Case(label, "out-of-library", int(rng.integers(1, 1000)), noise=0.0,
                        overrides=ov))
    return out


class GaitLab:
    """The loop's set-up on one gait scenario (with ``base`` overrides, e.g. its window): the
    model (its IK prepared once), the tray's noise σ [N] per channel and ``n_controls``
    nothing-hidden records of the baseline."""

    def __init__(self, scenario_path, work_dir: Path, base: dict | None = None,
                 noise: float = 47.0, n_controls: int = 6, progress=lambda _m: None):
        self.model = GaitModel(scenario_path, base)
        self.model.prepare_ik(Path(work_dir) / "ik", progress)
        self.noise = float(noise)
        self.n_controls = int(n_controls)
        self._controls = None

    def record(self, predicted: dict, seed: int) -> dict[str, Series]:
        """The virtual tray: each channel on the implant's clock, plus white noise."""
        rng = np.random.default_rng(seed)
        t0, t1 = predicted[TRAY_CHANNELS[0]].time[[0, -1]]
        t = np.arange(np.ceil(t0 * RATE), np.floor(t1 * RATE) + 1) / RATE
        out = {}
        for c in TRAY_CHANNELS:
            s = predicted[c]
            v = np.interp(t, s.time, s.values) + rng.normal(0.0, self.noise, len(t))
            out[c] = Series(c, "N", t, v)
        return out

    def controls(self) -> list[dict]:
        if self._controls is None:
            base = self.model({})
            self._controls = [self.record(base, 10_000 + i) for i in range(self.n_controls)]
        return self._controls

    def film(self, case: Case) -> tuple[dict, dict]:
        """(the tray's record, the truth's own prediction) of a case."""
        overrides = fx._merge(fx.overrides(self.model.scenario, fx.model_part(case.effects)),
                              case.overrides)
        truth = fx.adjusted(self.model(overrides), case.effects)
        return self.record(truth, case.lab_seed), truth

    def run(self, case: Case, settings, progress=lambda _m: None):
        """(loop result, the truth's sum of squares on the loop's samples)."""
        meas, truth = self.film(case)
        res = run_loop(self.model, meas, settings, noise={c: self.noise for c in TRAY_CHANNELS},
                       controls=self.controls(), progress=progress)
        return res, rss(res.space.vector(truth))
