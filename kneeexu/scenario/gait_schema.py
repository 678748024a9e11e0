"""What a scenario's gait experiments may say (``experiment: {kind: gait_ik, ...}``).

Defaults are the source's where it gives a value (marker bushings 10 N/mm, 1 N·s/mm; gaps
bridged up to 200 ms), ours where it does not.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Optional


def _q(unit: str, **bounds) -> dict:
    return {"unit": unit, **bounds}


@dataclass(frozen=True)
class MarkerMap:
    """How the trial's markers meet the model's. ``aliases``: model marker → name in the trial;
    ``ignore``: trial markers left out on purpose; ``unused``: model markers not driven."""

    aliases: dict[str, str] = field(default_factory=lambda: MappingProxyType({}))
    ignore: tuple[str, ...] = ()
    unused: tuple[str, ...] = ()


@dataclass(frozen=True)
class NormativeWalk:
    """The walk the embedded default films (:mod:`kneeexu.body.normative_gait`)."""

    cycle_time: float = field(default=1.1, metadata=_q("s", positive=True))
    cycles: float = field(default=2.0, metadata={"positive": True})
    # The stance foot's skin bushings and floor contact deflect under body weight; filmed feet
    # held at the unloaded height would leave the weight on the marker bushings.
    sink: float = field(default=3.0, metadata=_q("mm", nonnegative=True))


@dataclass(frozen=True)
class VirtualLab:
    """The virtual lab that films the normative walk (rate, camera noise, dropouts)."""

    rate: float = field(default=200.0, metadata=_q("Hz", positive=True))
    noise_sd: float = field(default=0.3, metadata=_q("mm", nonnegative=True))
    dropout_rate: float = field(default=0.1, metadata=_q("1/s", nonnegative=True))
    dropout_duration: float = field(default=0.05, metadata=_q("s", positive=True))
    seed: int = 5


@dataclass(frozen=True)
class GaitIK:
    """Marker-driven inverse kinematics through bushings, as the source. ``trial``: a TRC or
    C3D file; none: the normative walk filmed by the virtual lab. ``lowpass``: zero-lag
    Butterworth cutoff for the markers (none: unfiltered)."""

    trial: Optional[Path] = field(default=None, metadata={"exists": True})
    # A standing static trial (TRC/C3D): the scale step fits segment scale factors and moves
    # the model's markers to it before the IK (kneeexu.body.scale); none: no scaling.
    static: Optional[Path] = field(default=None, metadata={"exists": True})
    # Another tool's IK of the same trial (.mot, degrees), plotted and compared beside ours by
    # coordinate name (subject01: OpenSim's own result).
    reference: Optional[Path] = field(default=None, metadata={"exists": True})
    # The trial's force plates (.mot) and the ExternalLoads file assigning them to the feet:
    # the measured force per foot, written beside the predicted one on the IK's clock.
    grf: Optional[Path] = field(default=None, metadata={"exists": True})
    external_loads: Optional[Path] = field(default=None, metadata={"exists": True})
    # The subject's mass: the scaled segments' masses are scaled to it (none: the model's × s³).
    subject_mass: Optional[float] = field(default=None, metadata=_q("t", positive=True))
    walk: NormativeWalk = field(default_factory=NormativeWalk)
    lab: VirtualLab = field(default_factory=VirtualLab)
    marker_map: MarkerMap = field(default_factory=MarkerMap)
    marker_stiffness: float = field(default=10.0, metadata=_q("N/mm", positive=True))
    marker_damping: float = field(default=1.0, metadata=_q("N*s/mm", nonnegative=True))
    max_gap: float = field(default=0.2, metadata=_q("s", nonnegative=True))
    lowpass: Optional[float] = field(default=12.0, metadata=_q("Hz", positive=True))
    start_time: Optional[float] = field(default=None, metadata=_q("s", nonnegative=True))
    end_time: Optional[float] = field(default=None, metadata=_q("s", positive=True))
    step: float = field(default=1e-3, metadata=_q("s", positive=True))
    record_rate: float = field(default=100.0, metadata=_q("Hz", positive=True))
    floor: bool = True
    gravity: bool = True
    # Before the trial's first frame: the fitted first pose runs on at its fitted rate while
    # the floor, gravity and quadriceps tone ramp in from 0; not part of the output.
    lead_in: float = field(default=0.1, metadata=_q("s", nonnegative=True))
