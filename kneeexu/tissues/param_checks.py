"""Checks of tissue parameter dataclasses against the constraints their fields declare.

Each tissue parameter field carries ``metadata`` read both here and by the scenario validator:

- ``"unit"``: the field's unit in the internal system (mm, t, s, N), ``"1"`` if dimensionless;
- ``"positive"``: must be > 0; ``"nonnegative"``: must be >= 0;
- ``"min"``: inclusive lower bound; ``"max_exclusive"``: exclusive upper bound;
- ``"why"``: optional reason shown when a bound is violated.

The dataclasses call :func:`check_fields` in ``__post_init__`` so that an invalid parameter set
cannot exist; the error names the field as its ``key`` so a caller reading a file can re-raise it
with the file and the full key path.
"""

from __future__ import annotations

import math
from dataclasses import fields
from numbers import Real

from ..errors import InputError


def _bound_violated(value: float, meta) -> str | None:
    if meta.get("positive") and not value > 0.0:
        return "> 0"
    if meta.get("nonnegative") and not value >= 0.0:
        return ">= 0"
    if "min" in meta and not value >= meta["min"]:
        return f">= {meta['min']}"
    if "max_exclusive" in meta and not value < meta["max_exclusive"]:
        return f"< {meta['max_exclusive']}"
    return None


def check_fields(obj) -> None:
    """Raise :class:`InputError` unless every unit-carrying field of ``obj`` is a finite number
    within its declared bounds."""
    owner = type(obj).__name__
    for f in fields(obj):
        meta = f.metadata
        if "unit" not in meta:
            continue
        value = getattr(obj, f.name)
        # bool is a Real in Python; True as a stiffness is always a mistake.
        if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
            raise InputError(f"{owner}.{f.name} must be a finite number", key=f.name,
                             expected=f"a number in {meta['unit']}", got=value)
        bound = _bound_violated(float(value), meta)
        if bound is not None:
            why = f"; {meta['why']}" if "why" in meta else ""
            raise InputError(f"{owner}.{f.name} out of range{why}", key=f.name,
                             expected=f"a value {bound} in {meta['unit']}", got=value)
