"""Run outputs: named channels with units, written under ``results/<scenario>/<run>/``.

Every run folder holds the resolved scenario beside its outputs, so a result can always be traced
back to the exact parameters that produced it. Values are stored in internal units in memory and
converted to each channel's output unit only when written.
"""

from __future__ import annotations

import csv
import datetime as _dt
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import scenario as _scenario
from .errors import InputError
from .paths import results_dir
from .units import from_internal, parse_unit


@dataclass(frozen=True)
class Channel:
    """One output series. ``values`` are internal units; ``unit`` is the unit written out."""

    name: str
    unit: str
    values: np.ndarray

    def __post_init__(self):
        parse_unit(self.unit)  # fail at creation, not at writing
        object.__setattr__(self, "values", np.asarray(self.values, dtype=float))

    def output_values(self) -> np.ndarray:
        return from_internal(self.values, self.unit)


def new_run_dir(scenario_name: str, run: str | None = None, root: Path | None = None) -> Path:
    """A fresh folder ``<root>/<scenario>/<run>``; ``run`` defaults to a timestamp."""
    run = run or _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    d = (root or results_dir()) / scenario_name / run
    d.mkdir(parents=True, exist_ok=True)
    return d


def write_table(path: Path, channels: list[Channel]) -> Path:
    """CSV whose header names each column with its unit, e.g. ``force_medial [N]``."""
    if not channels:
        raise InputError("no channels to write", file=path)
    n = len(channels[0].values)
    for c in channels:
        if c.values.ndim != 1 or len(c.values) != n:
            raise InputError(f"channel '{c.name}' has shape {c.values.shape}",
                             file=path, expected=f"1-D with {n} rows like '{channels[0].name}'")
    cols = [c.output_values() for c in channels]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{c.name} [{c.unit}]" for c in channels])
        for row in zip(*cols):
            w.writerow([f"{v:.9g}" for v in row])
    return path


def read_table(path: Path) -> dict[str, tuple[str, np.ndarray]]:
    """Inverse of :func:`write_table`: ``{name: (unit, values in that unit)}``."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    out = {}
    for j, head in enumerate(rows[0]):
        if not (head.endswith("]") and " [" in head):
            raise InputError("column header without unit", file=path, key=head,
                             expected="'name [unit]'")
        name, unit = head[:-1].split(" [", 1)
        out[name] = (unit, np.array([float(r[j]) for r in rows[1:]]))
    return out


def write_arrays(path: Path, arrays: dict[str, tuple[str, np.ndarray]]) -> Path:
    """NPZ of ``{name: (unit, internal values)}``: values converted, units stored beside."""
    payload = {k: from_internal(np.asarray(v, float), u) for k, (u, v) in arrays.items()}
    payload["__units__"] = np.array(json.dumps({k: u for k, (u, _) in arrays.items()}))
    np.savez_compressed(path, **payload)
    return path


def write_run_header(run_dir: Path, scenario_obj, source: Path | None = None) -> Path:
    return _scenario.write_resolved(scenario_obj, run_dir, source)
