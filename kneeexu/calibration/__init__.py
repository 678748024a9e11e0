"""Calibration of model parameters against recorded tests (no Exudyn import here).

- :mod:`.zero_load_length` — ligament zero-load lengths l₀ [mm] from a laxity test:
  :func:`calibrate` with the source's rule, a Blankevoort force-law inversion or a safeguarded
  Illinois secant.
- :mod:`.report` — l₀ table (CSV + markdown), convergence plot, method comparison.
"""

from .report import compare_methods_markdown, plot_convergence, write_l0_table
from .zero_load_length import (METHODS, CalibrationResult, IterationRecord, SimulationPeaks,
                               calibrate, force_law, illinois, source_rule)

__all__ = ["METHODS", "CalibrationResult", "IterationRecord", "SimulationPeaks", "calibrate",
           "compare_methods_markdown", "force_law", "illinois", "plot_convergence",
           "source_rule", "write_l0_table"]
