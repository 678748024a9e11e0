"""Checks of tissue parameter dataclasses against the constraints their fields declare.

Each tissue parameter field carries ``metadata`` read both here and by the scenario validator
(:mod:`kneeexu.scenario`, same vocabulary):

- ``"unit"``: the field's unit in the internal system (mm, t, s, N), ``"1"`` if dimensionless;
  it may name other fields in braces when it depends on them, e.g. ``"N/mm^{exponent}"``
  (resolve it with :func:`field_unit`);
- ``"positive"``: must be > 0; ``"nonnegative"``: must be >= 0;
- ``"range": (lo, hi)``: lo <= value <= hi; ``"range_open_hi": (lo, hi)``: lo <= value < hi;
- ``"why"``: optional reason shown when a bound is violated.

The dataclasses call :func:`check_fields` in ``__post_init__`` so that an invalid parameter set
cannot exist; the error names the field as its ``key`` so a caller reading a file can re-raise it
with the file and the full key path.
"""

from __future__ import annotations

import math
from dataclasses import fields
from numbers import Real
from typing import Mapping

from ..errors import InputError


def _bound_violated(value: float, meta) -> str | None:
    if meta.get("positive") and not value > 0.0:
        return "> 0"
    if meta.get("nonnegative") and not value >= 0.0:
        return ">= 0"
    if "range" in meta:
        lo, hi = meta["range"]
        if not lo <= value <= hi:
            return f"in [{lo}, {hi}]"
    if "range_open_hi" in meta:
        lo, hi = meta["range_open_hi"]
        if not lo <= value < hi:
            return f"in [{lo}, {hi})"
    return None


def field_unit(cls_or_obj, name: str, values: Mapping | None = None) -> str:
    """The internal unit string of field ``name``, its ``{field}`` placeholders filled from
    ``values`` (a mapping of field values) or, by default, from the instance itself."""
    meta = {f.name: f for f in fields(cls_or_obj)}[name].metadata
    template = meta["unit"]
    if "{" not in template:
        return template
    if values is None:
        values = {f.name: getattr(cls_or_obj, f.name) for f in fields(cls_or_obj)}
    return template.format(**{k: (repr(float(v)) if isinstance(v, Real) else v)
                              for k, v in values.items()})


def check_fields(obj) -> None:
    """Raise :class:`InputError` unless every unit-carrying field of ``obj`` is a finite number
    within its declared bounds."""
    owner = type(obj).__name__
    for f in fields(obj):
        meta = f.metadata
        if "unit" not in meta:
            continue
        value = getattr(obj, f.name)
        unit = "(dimensionless)" if meta["unit"] == "1" else f"in {field_unit(obj, f.name)}"
        # bool is a Real in Python; True as a stiffness is always a mistake.
        if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
            raise InputError(f"{owner}.{f.name} must be a finite number", key=f.name,
                             expected=f"a number {unit}", got=value)
        bound = _bound_violated(float(value), meta)
        if bound is not None:
            why = f"; {meta['why']}" if "why" in meta else ""
            raise InputError(f"{owner}.{f.name} out of range{why}", key=f.name,
                             expected=f"a value {bound} {unit}", got=value)
