"""Measured markers pulling model points through soft bushings (the source's marker-driven
inverse kinematics; also the laxity replay's localizers).

Each marker is an Exudyn Cartesian spring-damper from a ground point to the model point whose
``offset`` follows the record: set before every step to the recorded position at the step's
end (Exudyn's pre-step time). Exudyn's damper acts on the point's absolute velocity; a force
d·v_marker on the model point makes it act on the velocity relative to the marker, so a point
moving with its marker feels no force (damping the absolute velocity would drag each marker
at walking speed with about 1 kN). A marker without a position (an unbridged gap) is switched
off for those steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from exudyn import itemInterface as eii

from .handles import BodyHandle


@dataclass
class MarkerBushings:
    """The springs and the relative-velocity loads, one per marker, in ``names`` order."""

    names: list[str]
    springs: list
    loads: list
    stiffness: float
    damping: float


def add_marker_bushings(mbs, attachments, stiffness: float, damping: float,
                        first=None) -> MarkerBushings:
    """``attachments``: (name, body handle, point [mm] in the body frame) per marker;
    ``first`` (M, 3) [mm]: the anchors' start positions (NaN → the origin)."""
    ground = mbs.AddObject(eii.ObjectGround(name="lab"))
    origin = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0] * 3))
    first = np.zeros((len(attachments), 3)) if first is None else np.nan_to_num(first)
    names, springs, loads = [], [], []
    for j, (name, body, point) in enumerate(attachments):
        body: BodyHandle
        m = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body.body,
                                                 localPosition=np.asarray(point, float).tolist()))
        springs.append(mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
            name=f"marker_bushing:{name}", markerNumbers=[origin, m], stiffness=[stiffness] * 3,
            damping=[damping] * 3, offset=first[j].tolist(),
            visualization=eii.VObjectConnectorCartesianSpringDamper(show=False))))
        loads.append(mbs.AddLoad(eii.LoadForceVector(name=f"marker_damping:{name}",
                                                     markerNumber=m, loadVector=[0.0] * 3)))
        names.append(name)
    return MarkerBushings(names, springs, loads, stiffness, damping)


class MarkerAnchors:
    """Moves the anchors along a record: ``time`` (N,) [s], ``positions`` (N, M, 3) [mm] (NaN
    where a marker is missing), linearly between samples. Call with the step's end time (from
    the pre-step function); it sets the record's start itself when made."""

    def __init__(self, mbs, bushings: MarkerBushings, time, positions, velocities=None):
        self.mbs, self.b = mbs, bushings
        self.time = np.asarray(time, float)
        self.positions = np.asarray(positions, float)
        self.velocity = (np.gradient(self.positions, self.time, axis=0) if velocities is None
                         else np.asarray(velocities, float))
        self.active = [True] * len(bushings.springs)
        self.switches = 0
        self(float(self.time[0]))   # the initial accelerations already see the record's start

    def target(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Recorded positions (M, 3) [mm] and velocities [mm/s] at ``t``."""
        i = int(np.clip(np.searchsorted(self.time, t) - 1, 0, len(self.time) - 2))
        w = float(np.clip((t - self.time[i]) / (self.time[i + 1] - self.time[i]), 0.0, 1.0))
        return ((1 - w) * self.positions[i] + w * self.positions[i + 1],
                (1 - w) * self.velocity[i] + w * self.velocity[i + 1])

    def __call__(self, t: float) -> None:
        pos, vel = self.target(t)
        k, d = self.b.stiffness, self.b.damping
        for j, (spring, load) in enumerate(zip(self.b.springs, self.b.loads)):
            seen = bool(np.all(np.isfinite(pos[j])) and np.all(np.isfinite(vel[j])))
            if seen != self.active[j]:
                self.mbs.SetObjectParameter(spring, "stiffness", [k if seen else 0.0] * 3)
                self.mbs.SetObjectParameter(spring, "damping", [d if seen else 0.0] * 3)
                self.active[j] = seen
                self.switches += 1
            if seen:
                self.mbs.SetObjectParameter(spring, "offset", pos[j].tolist())
                self.mbs.SetLoadParameter(load, "loadVector", (d * vel[j]).tolist())
            else:
                self.mbs.SetLoadParameter(load, "loadVector", [0.0, 0.0, 0.0])
