"""The one internal unit system: millimetre, tonne, second, newton (angles in radians).

1 t·mm/s² = 1000 kg · 0.001 m/s² = 1 N, so forces come out in newtons, stiffness in N/mm and
pressure in N/mm² = MPa, matching the source model's tables. Everything read from a file or a
scenario is converted here, once, at the boundary; everything written out is converted back here.

Unit strings: products and quotients of known symbols with optional powers, e.g. ``"N/mm"``,
``"N*s/mm"``, ``"N·mm/deg"``, ``"kg/m^3"``, ``"N/mm^2.07"``. ``a/b/c`` means ``a/(b·c)``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .errors import InputError

# Dimension exponents: (length, mass, time). Angles are dimensionless (radian = 1).
Dim = tuple

_BASE: dict[str, tuple[float, Dim]] = {
    # length
    "mm": (1.0, (1, 0, 0)), "m": (1000.0, (1, 0, 0)), "cm": (10.0, (1, 0, 0)),
    "um": (1e-3, (1, 0, 0)), "in": (25.4, (1, 0, 0)),
    # mass
    "t": (1.0, (0, 1, 0)), "kg": (1e-3, (0, 1, 0)), "g": (1e-6, (0, 1, 0)),
    # time
    "s": (1.0, (0, 0, 1)), "ms": (1e-3, (0, 0, 1)), "min": (60.0, (0, 0, 1)),
    "Hz": (1.0, (0, 0, -1)),
    # force, energy, pressure
    "N": (1.0, (1, 1, -2)), "kN": (1000.0, (1, 1, -2)), "lbf": (4.4482216152605, (1, 1, -2)),
    "J": (1000.0, (2, 1, -2)),
    "Pa": (1e-6, (-1, 1, -2)), "kPa": (1e-3, (-1, 1, -2)), "MPa": (1.0, (-1, 1, -2)),
    "GPa": (1e3, (-1, 1, -2)),
    # dimensionless
    "rad": (1.0, (0, 0, 0)), "deg": (math.pi / 180.0, (0, 0, 0)), "1": (1.0, (0, 0, 0)),
    "%": (0.01, (0, 0, 0)),
}

_TOKEN = re.compile(r"^([A-Za-z%1]+)(?:(?:\^|\*\*)([-+]?\d+(?:\.\d*)?))?$")


@dataclass(frozen=True)
class Unit:
    """A unit: multiply a value in this unit by ``factor`` to get internal units."""

    text: str
    factor: float
    dim: Dim

    def same_dimension(self, other: "Unit") -> bool:
        return all(math.isclose(a, b, abs_tol=1e-9) for a, b in zip(self.dim, other.dim))


def _combine(factor: float, dim: list[float], token: str, sign: int, text: str) -> float:
    m = _TOKEN.match(token)
    if not m or m.group(1) not in _BASE:
        raise InputError(f"unknown unit symbol '{token}' in '{text}'",
                         expected="one of " + ", ".join(sorted(_BASE)))
    f, d = _BASE[m.group(1)]
    p = float(m.group(2)) if m.group(2) else 1.0
    for i in range(3):
        dim[i] += sign * p * d[i]
    return factor * f ** (sign * p)


def parse_unit(text: str) -> Unit:
    """Parse a unit string into its factor to internal units and its dimension."""
    if not isinstance(text, str) or not text.strip():
        raise InputError("empty unit", expected="a unit string such as 'mm' or 'N/mm'", got=text)
    if "(" in text or ")" in text:
        raise InputError(f"parentheses are not supported in unit '{text}'",
                         expected="a/b/c meaning a/(b*c)")
    factor, dim = 1.0, [0.0, 0.0, 0.0]
    for i, part in enumerate(text.strip().split("/")):
        tokens = [t for t in re.split(r"[*·\s]+", part.strip()) if t]
        if not tokens:
            raise InputError(f"malformed unit '{text}'", expected="symbols joined by * or /")
        for tok in tokens:
            factor = _combine(factor, dim, tok, 1 if i == 0 else -1, text)
    return Unit(text.strip(), factor, tuple(round(x, 9) for x in dim))


def to_internal(value, unit: str):
    """Convert ``value`` given in ``unit`` to the internal system (array or scalar)."""
    f = parse_unit(unit).factor
    return np.asarray(value, dtype=float) * f if not np.isscalar(value) else float(value) * f


def from_internal(value, unit: str):
    """Convert ``value`` from the internal system to ``unit``."""
    f = parse_unit(unit).factor
    return np.asarray(value, dtype=float) / f if not np.isscalar(value) else float(value) / f


def convert(value, from_unit: str, to_unit: str):
    a, b = parse_unit(from_unit), parse_unit(to_unit)
    if not a.same_dimension(b):
        raise InputError(f"cannot convert '{from_unit}' to '{to_unit}': different dimensions")
    ratio = a.factor / b.factor
    return float(value) * ratio if np.isscalar(value) else np.asarray(value, dtype=float) * ratio


_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def parse_quantity(value, expected_unit: str, *, file=None, key=None) -> float:
    """A scenario quantity: a bare number (already internal units) or ``"<number> <unit>"``.

    The unit of a string must have the dimension of ``expected_unit``; its value is converted to
    internal units. A dimension mismatch names the file and key.
    """
    if isinstance(value, bool):
        raise InputError("a boolean is not a quantity", file=file, key=key,
                         expected=f"a number in internal units or a string like '1.0 {expected_unit}'",
                         got=value)
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise InputError("not a quantity", file=file, key=key,
                         expected=f"a number or a string like '1.0 {expected_unit}'", got=value)
    m = _QUANTITY.match(value)
    if not m:
        raise InputError("cannot read quantity", file=file, key=key,
                         expected=f"'<number> <unit>' with unit of the dimension of {expected_unit}",
                         got=value)
    number, unit_text = float(m.group(1)), m.group(2)
    if not unit_text:
        return number
    try:
        unit = parse_unit(unit_text)
    except InputError as exc:
        raise InputError(str(exc), file=file, key=key) from None
    expected = parse_unit(expected_unit)
    if not unit.same_dimension(expected):
        raise InputError(f"unit mismatch: '{unit_text}' is not a unit of {expected_unit}",
                         file=file, key=key, expected=f"a value in {expected_unit} or an equivalent unit",
                         got=value)
    return number * unit.factor


# Constants in internal units.
GRAVITY = -9810.0  # mm/s², along -y (y superior in the knee frame convention)
DENSITY_BONE = 1.08e-6 * 1e-3  # 1.08e-6 kg/mm³ -> t/mm³
DENSITY_MENISCUS = to_internal(1100.0, "kg/m^3")  # t/mm³
