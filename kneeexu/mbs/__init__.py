"""The builder: pure part descriptions → Exudyn items, returning named handles.

This package and the experiments are the only places that import Exudyn. Typical use::

    handles = build(mbs, parts, contacts={"tf": tibiofemoral}, ligament_backend="symbolic")
    report = run_dynamic(mbs, solver_settings(end_time=1.0, step=1e-3), handles)
    report.sensor_data["tibia/position"]      # time [s], x, y, z [mm]
"""

import os

# Headless by default: importing the builder must never open a render window.
os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

from .handles import (BodyHandle, BushingHandle, ContactHandle, Handles,  # noqa: E402
                      JointHandle, LigamentHandle, sensor_data)
from .model import (DEFAULT_GRAVITY, add_standard_sensors, assemble_system, build,  # noqa: E402
                    finalize)
from .solver import (RunReport, SimulationFailed, run_dynamic, settings_step,  # noqa: E402
                     solver_settings)

__all__ = [
    "BodyHandle", "BushingHandle", "ContactHandle", "DEFAULT_GRAVITY", "Handles", "JointHandle",
    "LigamentHandle", "RunReport", "SimulationFailed", "add_standard_sensors",
    "assemble_system", "build",
    "finalize", "run_dynamic", "sensor_data", "settings_step", "solver_settings",
]
