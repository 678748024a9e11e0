"""Recorded reference curves for the controllers, evaluated together.

A pre-step asks every joint PID and every muscle for its reference at the same few times
(the last step's end, the coming step's end, with rates); one scipy spline call per controller
and time was most of the controllers' cost in a walk. :class:`Table` holds all of them in one
spline and evaluates it once per time and derivative; :class:`Column` is one curve read from it,
called like a :class:`scipy.interpolate.CubicSpline`.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline


class Table:
    """Curves sampled at ``time`` (K,) [s], one column each, as one cubic spline."""

    def __init__(self, time, columns):
        self.spline = CubicSpline(np.asarray(time, float),
                                  np.column_stack([np.asarray(c, float) for c in columns]))
        self.cache: dict = {}

    def __call__(self, t: float, nu: int = 0) -> np.ndarray:
        key = (float(t), int(nu))
        if key not in self.cache:
            if len(self.cache) > 8:   # a step needs four at most
                self.cache.clear()
            self.cache[key] = self.spline(key[0], key[1])
        return self.cache[key]

    def columns(self) -> list["Column"]:
        return [Column(self, j) for j in range(self.spline.c.shape[-1])]


class Column:
    """One curve of a :class:`Table`: ``(t, nu=0)`` → its value or nu-th derivative."""

    def __init__(self, table: Table, j: int):
        self.table, self.j = table, j

    def __call__(self, t: float, nu: int = 0) -> float:
        return float(self.table(t, nu)[self.j])
