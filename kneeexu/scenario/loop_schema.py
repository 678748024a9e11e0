"""The residual loop's scenario sections: its settings (``experiment.loop`` of a dynamic-MRI
or in-vivo loop) and the in-vivo loop's experiment, which names the gait scenarios it fits and
scores."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Optional

from .gait_schema import _q


@dataclass(frozen=True)
class ResidualLoop:
    """The residual loop's settings (kneeexu.attribution.Settings): candidate effects from
    kneeexu.effects, the channels compared, the decision rules and the worker processes."""

    candidates: tuple[str, ...] = ("prestrain_cruciates", "prestrain_collaterals",
                                   "prestrain_patellar_tendon", "contact_stiffness",
                                   "quadriceps_tone", "femoral_cartilage_thickness",
                                   "tibial_load", "clock_offset")
    channels: tuple[str, ...] = ("tibia_adduction", "tibia_internal_rotation", "tibia_lateral",
                                 "tibia_anterior", "tibia_proximal")
    penalty: float = field(default=0.1, metadata={"range": (0.0, 1.0)})
    threshold: float = field(default=0.1, metadata={"range": (0.0, 1.0)})
    significance: float = field(default=5.0, metadata={"nonnegative": True})
    # Two fold fits of a found effect may differ by this many standard deviations.
    agreement: float = field(default=3.0, metadata={"positive": True})
    refine_top: int = field(default=2, metadata={"nonnegative": True})
    max_iterations: int = field(default=8, metadata={"nonnegative": True})
    # Fresh-signature Gauss–Newton steps that end each refinement (and check it converged).
    restarts: int = field(default=6, metadata={"nonnegative": True})
    max_effects: int = field(default=1, metadata={"positive": True})
    workers: int = field(default=2, metadata={"nonnegative": True})
    # Noise level per channel (internal units: mm, rad); channels not listed are estimated
    # from their second differences, but not below the floors.
    noise: dict[str, float] = field(default_factory=lambda: MappingProxyType({}))
    noise_floor_length: float = field(default=0.0, metadata=_q("mm", nonnegative=True))
    noise_floor_angle: float = field(default=0.0, metadata=_q("rad", nonnegative=True))


@dataclass(frozen=True)
class InvivoLoop:
    """The residual loop at gait level (``scenarios/invivo_loop.py``): the gait forward
    dynamics of scenario ``fit`` (the implant knee, the implant's measured forces) against its
    measurement, the effects found applied unchanged to scenario ``held_out`` (another trial of
    the same subject) and scored there. Both are gait_fd scenario files."""

    fit: Optional[Path] = field(default=None, metadata={"exists": True})
    held_out: Optional[Path] = field(default=None, metadata={"exists": True})
    loop: ResidualLoop = field(default_factory=lambda: ResidualLoop(
        candidates=("co_contraction", "muscle_gains", "stabiliser", "prestrain_cruciates",
                    "contact_stiffness", "implant_ml_offset", "clock_offset"),
        channels=("tray_medial", "tray_lateral", "tray_total")))
