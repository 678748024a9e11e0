"""Residuals: align model outputs with measurements, then say how large the error is and where.

Alignment handles the clock (offset, overlap, linear resampling onto the measurement's times),
NaN gaps and units (both sides converted to internal units via :mod:`kneeexu.units`). Metrics
per channel: RMS, bias, peak error and its time, R²; :func:`binned` splits the error over a
motion variable (flexion angle, cycle phase) to show where in the motion it lives.
"""

from .compare import (Aligned, Comparison, Metrics, Series, align, binned, compare,
                      find_clock_offset, metrics)

__all__ = ["Aligned", "Comparison", "Metrics", "Series", "align", "binned", "compare",
           "find_clock_offset", "metrics"]
