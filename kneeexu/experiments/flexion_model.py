"""A flexion experiment as a model the residual loop can call: ``model(overrides) -> channels``.

:class:`FlexionModel` holds a scenario file and base overrides (picklable, so the loop's worker
processes can run it); each call loads the scenario with the extra overrides, describes the
knee, runs :func:`.passive_flexion.run` (or, for a dynamic-MRI scenario,
:func:`.dynamic_mri.run`) and returns the Grood–Suntay channels as
:class:`~kneeexu.residuals.Series` (internal units: mm, rad). Knee geometry is loaded once per
process (:func:`kneeexu.knee.geometry.load_knee`): an effect that changes ligaments or contact
laws does not reload meshes or rederive articular sheets, wedges and distance fields.
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path

from .. import scenario as scenario_io
from ..effects import _merge
from ..knee import describe_knee
from ..residuals import Series
from ..scenario.schema import DynamicMri
from . import dynamic_mri, flexion_outputs, passive_flexion

TIBIA_CHANNELS = ("tibia_flexion", "tibia_adduction", "tibia_internal_rotation",
                  "tibia_lateral", "tibia_anterior", "tibia_proximal")


def _unit(channel_unit: str) -> str:
    return "rad" if channel_unit == "deg" else channel_unit


class FlexionModel:
    """``model(overrides) -> {channel: Series}`` for ``path`` with ``base`` overrides.

    channels: which output channels to return (default the tibial Grood–Suntay ones); None
    returns every channel the run writes.
    """

    def __init__(self, path, base: dict | None = None, channels=TIBIA_CHANNELS):
        self.path = str(Path(path))
        self.base = dict(base or {})
        self.channels = None if channels is None else tuple(channels)

    def __getstate__(self):
        return {"path": self.path, "base": self.base, "channels": self.channels}

    def __setstate__(self, state):
        self.__dict__.update(state)

    @cached_property
    def scenario(self):
        """The base scenario the effects change (validated)."""
        return scenario_io.load(self.path, overrides=self.base)

    def resolved(self, overrides: dict | None = None):
        return scenario_io.load(self.path, overrides=_merge(self.base, overrides or {}))

    def run(self, overrides: dict | None = None):
        """The finished :class:`~.passive_flexion.FlexionRun` (raises SimulationFailed)."""
        sc = self.resolved(overrides)
        knee = describe_knee(sc)
        if isinstance(sc.experiment, DynamicMri):
            return dynamic_mri.run(knee, sc, progress=lambda _m: None)
        return passive_flexion.run(knee, sc, progress=lambda _m: None)

    def __call__(self, overrides: dict | None = None) -> dict[str, Series]:
        return self.outputs(self.run(overrides))

    def outputs(self, run) -> dict[str, Series]:
        """The channels this model returns, from a finished run."""
        out = flexion_outputs.collect(run)
        return {c.name: Series(c.name, _unit(c.unit), out.time, c.values)
                for c in out.channels
                if c.name != "time" and (self.channels is None or c.name in self.channels)}


def tibia_trajectory(run) -> tuple:
    """(time [s], R (N, 3, 3), p (N, 3) [mm]) of the tibia in the femur (= global) frame."""
    data = run.data
    pos, rot = data["tibia/position"], data["tibia/rotation"]
    return pos[:, 0], rot[:, 1:10].reshape(-1, 3, 3), pos[:, 1:4]
