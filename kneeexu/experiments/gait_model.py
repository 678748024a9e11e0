"""A gait forward dynamics as a model the residual loop can call: ``model(overrides) ->
{tray_medial, tray_lateral, tray_total, foot_r_vertical}``: the implant knee's tibial contact
force in its tray frame (:func:`.invivo.tray_axial`) and the right foot's vertical floor force,
over the run after its settle, as :class:`~kneeexu.residuals.Series` [N].

The IK is the base scenario's, run once and kept in a pickle that every worker process reads:
the motion the forward dynamics tracks is the measurement's, the same for every candidate. So
an override may change the forward dynamics (``experiment.fd``, not its settle, which sets the
span scored) and the knee (contacts, ligaments, knee), which are built afresh each call; one
that would change the IK itself (the body, the trial, the markers) is refused. The IK ran with
the base knee, so a changed knee starts from the base knee's pose and tracks muscle lengths
measured on it: an approximation, small where the change is (a ligament's pre-strain, the
insert's modulus) against what the muscles do.
"""

from __future__ import annotations

import copyreg
import json
import pickle
from functools import cached_property
from pathlib import Path
from types import MappingProxyType

from .. import scenario as scenario_io
from ..effects import _merge
from ..errors import InputError
from ..knee import describe_knee
from ..mbs import SimulationFailed
from ..residuals import Series
from .invivo import PARTS, tray_axial

TRAY_CHANNELS = tuple(f"tray_{p}" for p in PARTS)
# What a call may override: the rest feeds the IK, which is held fixed.
FREE = {"contacts", "ligaments", "knee", "solver"}
_IK: dict = {}        # pickle path -> (scenario key, IK study), per process
_PREPARED: dict = {}  # (scenario path, base overrides) -> IK study prepared in this process
_RUNS: dict = {}      # the last calls' outputs, by scenario, IK and overrides


def _proxy(d: dict) -> MappingProxyType:
    return MappingProxyType(d)


# The scenario's read-only mappings travel in the IK's pickle as the dicts they wrap.
copyreg.pickle(MappingProxyType, lambda m: (_proxy, (dict(m),)))


def _check(overrides: dict) -> None:
    for key, value in overrides.items():
        if key in FREE:
            continue
        if key == "experiment" and set(value) <= {"fd"} and "settle" not in value.get("fd", {}):
            continue
        inner = ", ".join(sorted(set(value) - {"fd"}) or ["fd.settle"]) \
            if key == "experiment" else ""
        raise InputError("an override the gait model cannot take: it would change the IK, "
                         "which is run once for every candidate",
                         key=f"{key}.{inner}" if inner else key,
                         expected="experiment.fd, contacts, ligaments, knee or solver")


class GaitModel:
    """``model(overrides) -> {channel: Series}`` for the gait FD scenario ``path`` with
    ``base`` overrides; ``ik_path``: the pickle of its :class:`.gait_ik_study.IKStudy`
    (:meth:`prepare_ik` writes it)."""

    def __init__(self, path, base: dict | None = None, ik_path=None):
        self.path = str(Path(path))
        self.base = dict(base or {})
        self.ik_path = None if ik_path is None else str(ik_path)

    def __getstate__(self):
        return {"path": self.path, "base": self.base, "ik_path": self.ik_path}

    def __setstate__(self, state):
        self.__dict__.update(state)

    @cached_property
    def scenario(self):
        """The base scenario the effects change (validated)."""
        sc = scenario_io.load(self.path, overrides=self.base)
        if type(sc.experiment).__name__ != "GaitFD":
            raise InputError("the gait model runs a gait forward dynamics", file=self.path,
                             key="experiment.kind", expected="gait_fd",
                             got=type(sc.experiment).__name__)
        if sc.geometry.knee != "gc4_jw":
            raise InputError("the gait model reads the contact force in the implant's tray",
                             file=self.path, key="geometry.knee", expected="gc4_jw",
                             got=sc.geometry.knee)
        return sc

    def prepare_ik(self, out_dir, progress=print):
        """Run the base scenario's IK (outputs in ``out_dir``), keep it in
        ``out_dir/ik.pickle`` and point this model at it; returns the IK study. The same
        scenario prepared before in this process is not run again: its pickle is copied."""
        from .gait_ik_study import run_ik_study

        out_dir = Path(out_dir)
        key = self._key()
        if key in _PREPARED:
            ik = _PREPARED[key]
            progress(f"the IK of {Path(self.path).name} is the one prepared before")
        else:
            ik = run_ik_study(self.scenario, Path(self.path), out_dir, progress)
            if not ik.result.completed:
                raise InputError(f"the IK failed: {ik.result.message}", file=self.path,
                                 key="experiment")
            _PREPARED[key] = ik
        out_dir.mkdir(parents=True, exist_ok=True)
        self.ik_path = str(out_dir / "ik.pickle")
        Path(self.ik_path).write_bytes(pickle.dumps({"scenario": key, "ik": ik}))
        _IK[self.ik_path] = (key, ik)
        return ik

    def _key(self) -> tuple:
        return (self.path, json.dumps(self.base, sort_keys=True, default=str))

    def ik(self):
        """The IK study of the pickle, which must be this model's scenario's."""
        if self.ik_path is None:
            raise InputError("the gait model has no IK yet", key="ik_path",
                             expected="GaitModel.prepare_ik first")
        if self.ik_path not in _IK:
            kept = pickle.loads(Path(self.ik_path).read_bytes())
            _IK[self.ik_path] = (tuple(kept["scenario"]), kept["ik"])
        key, ik = _IK[self.ik_path]
        if key != self._key():
            raise InputError("the IK pickle holds another scenario's IK", file=self.ik_path,
                             key="ik_path", expected=f"the IK of {self._key()[0]}",
                             got=key[0])
        return ik

    def run(self, overrides: dict | None = None, keep_failed: bool = False):
        """(the FD result, the knee it ran with); a run that did not complete raises
        SimulationFailed, or with ``keep_failed`` is returned as far as it went."""
        from . import gait_fd

        overrides = overrides or {}
        _check(overrides)
        sc = scenario_io.load(self.path, overrides=_merge(self.base, overrides))
        ik = self.ik()
        knee = describe_knee(sc)
        fd = gait_fd.run(ik.model, ik.result, sc.experiment.fd, knee=knee, solver=sc.solver,
                         progress=lambda _m: None, measured=ik.measured)
        if not fd.completed and not keep_failed:
            raise SimulationFailed(fd.message, time_reached=float(fd.time[-1]), attempts=[],
                                   culprit="", sensor_data={}, steps_taken=fd.steps,
                                   newton_iterations=fd.newton_iterations)
        return fd, knee

    def __call__(self, overrides: dict | None = None) -> dict[str, Series]:
        # The run is deterministic: the same call in this process is answered from memory
        # (a case's truth, the controls and the loop's baseline are often the same run).
        key = (self.path, self.ik_path, json.dumps(_merge(self.base, overrides or {}),
                                                   sort_keys=True, default=str))
        if key not in _RUNS:
            fd, knee = self.run(overrides)
            if len(_RUNS) >= 8:
                _RUNS.pop(next(iter(_RUNS)))
            _RUNS[key] = self.outputs(fd, knee)
        return dict(_RUNS[key])

    def outputs(self, fd, knee) -> dict[str, Series]:
        """The tray-frame axial forces after the settle, and the right foot's vertical floor
        force (``foot_r_vertical``: where its stance is)."""
        after = float(fd.time[0]) + self.scenario.experiment.fd.settle
        t, parts = tray_axial(knee, fd.sensor_data)
        keep = t >= after
        out = {c: Series(c, "N", t[keep], parts[p][keep]) for c, p in zip(TRAY_CHANNELS, PARTS)}
        if "r" in fd.feet:
            on = fd.time >= after
            out["foot_r_vertical"] = Series("foot_r_vertical", "N", fd.time[on],
                                            fd.feet["r"][on, 1])
        return out
