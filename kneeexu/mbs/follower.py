"""Forces along a line between two bodies: the quadriceps tone that holds the patella (a point
on the patella pulled towards an origin on the femur) and the muscle tone on the knee, of a
constant magnitude or one that follows the line's length.

The direction follows both bodies: it is recomputed before every step from the converged pose
at the start of the step and held during the step — a one-step lag of a small (7.5 N) force
whose line turns by at most a few milliradians per 1 ms step, not a stiff force frozen like a
contact would be.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from exudyn import itemInterface as eii

from .bodies import body_state
from .handles import BodyHandle, LoadHandle


@dataclass
class FollowerForce:
    """``force`` [N] on ``on`` at ``point`` [mm, its frame] towards ``origin`` [mm, the frame of
    ``towards``]."""

    name: str
    on: BodyHandle
    point: np.ndarray
    towards: BodyHandle
    origin: np.ndarray
    force: float
    load: Any = None
    # Magnitude as a function of the line's current length [mm -> N] (a muscle at its
    # length); None: ``force``.
    law: Any = None


def add_follower_forces(mbs, forces: list[FollowerForce]) -> list[FollowerForce]:
    for f in forces:
        m = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=f.on.body,
                                                 localPosition=[float(x) for x in f.point]))
        f.load = mbs.AddLoad(eii.LoadForceVector(name=f"follower:{f.name}", markerNumber=m,
                                                 loadVector=[0.0, 0.0, 0.0], bodyFixed=False))
    return forces


def add_follower_sensors(mbs, handles, forces: list[FollowerForce]) -> None:
    """A :class:`~kneeexu.mbs.handles.LoadHandle` per force in ``handles``, its sensor
    ``force`` recording the applied vector [N]."""
    for f in forces:
        h = handles.add(LoadHandle(f.name, f.load))
        h.sensors["force"] = mbs.AddSensor(eii.SensorLoad(loadNumber=f.load, storeInternal=True,
                                                          writeToFile=False))


def update_follower_forces(mbs, forces: list[FollowerForce], scale: float = 1.0) -> None:
    """Set every force's direction from the current poses, its magnitude × ``scale``."""
    for f in forces:
        (p, r), _ = body_state(mbs, f.on)
        (q, s), _ = body_state(mbs, f.towards)
        d = (q + s @ f.origin) - (p + r @ f.point)
        length = np.linalg.norm(d)
        force = f.force if f.law is None else f.law(length)
        mbs.SetLoadParameter(f.load, "loadVector", (scale * force / length) * d)
