"""Named handles to the Exudyn items the builder created, and the sensor data they record.

A :class:`Handles` maps each part name to its handle; every handle lists its Exudyn numbers
(bodies, nodes, markers, objects, loads, sensors) so that experiments never search ``mbs`` by
item name. The handles also own the user-function objects Exudyn calls back into: symbolic
functions and contact couplings must stay alive as long as the system is solved.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class BodyHandle:
    """A rigid body: ``body`` object, ``node`` (None if fixed), ``marker`` (rigid marker at the
    reference point), ``coordinates`` (global ODE2 indices of the node, set after Assemble)."""

    name: str
    body: Any
    node: Any
    marker: Any
    fixed: bool
    reference_position: np.ndarray  # mm, global
    reference_rotation: np.ndarray  # body → global
    coordinates: tuple[int, ...] = ()
    sensors: dict[str, Any] = field(default_factory=dict)
    gravity_load: Any = None
    spec: Any = None

    kind = "body"


@dataclass
class LigamentHandle:
    """A Blankevoort bundle: spring-damper ``object`` between ``markers`` (a, b)."""

    name: str
    object: Any
    markers: tuple[Any, Any]
    backend: str
    sensors: dict[str, Any] = field(default_factory=dict)
    function: Any = None  # the user function, kept alive here
    spec: Any = None

    kind = "ligament"


@dataclass
class BushingHandle:
    """A 6×6 spring-damper ``object`` between rigid ``markers`` (a, b) at its joint frame."""

    name: str
    object: Any
    markers: tuple[Any, Any]
    sensors: dict[str, Any] = field(default_factory=dict)
    spec: Any = None

    kind = "bushing"


@dataclass
class ContactHandle:
    """A mesh contact pair. Loads coupling: ``loads`` keyed force_a, torque_a, force_b,
    torque_b (only for moving bodies), ``coupling`` evaluates the contact object. Batched
    coupling: ``loads`` is empty and ``coupling`` is the pair's view of the one
    ObjectGenericODE2 that carries every pair (:mod:`kneeexu.mbs.contact_batch`). Both have
    ``coupling.last`` and the same sensor channels."""

    name: str
    loads: dict[str, Any]
    coupling: Any
    sensors: dict[str, Any] = field(default_factory=dict)
    spec: Any = None

    kind = "contact"


@dataclass
class JointHandle:
    """A revolute: ``joint`` (the constraint), ``spring`` (torsional spring-damper and torque
    actuator) between rigid ``markers`` (a, b); ``node`` counts its whole turns."""

    name: str
    joint: Any
    spring: Any
    markers: tuple[Any, Any]
    node: Any = None
    sensors: dict[str, Any] = field(default_factory=dict)
    spec: Any = None

    kind = "joint"


@dataclass
class LoadHandle:
    """A load the experiment sets between steps (a muscle's tone, a quadriceps line): its
    ``load`` number; sensor ``force`` records the applied vector [N, global]."""

    name: str
    load: Any
    sensors: dict[str, Any] = field(default_factory=dict)
    kind = "load"


Handle = BodyHandle | LigamentHandle | BushingHandle | ContactHandle | JointHandle | LoadHandle


@dataclass(frozen=True)
class SensorColumns:
    """Value columns ``start:stop`` of an Exudyn sensor that records several parts at once
    (the batched contact coupling records every pair in one sensor): a handle's ``sensors``
    entry that :func:`sensor_data` reads as time plus those columns."""

    sensor: Any
    start: int
    stop: int


class Handles(Mapping):
    """Read-only mapping part name → handle, with views per kind."""

    def __init__(self):
        self._items: dict[str, Handle] = {}

    def add(self, handle: Handle) -> Handle:
        if handle.name in self._items:
            raise KeyError(f"handle '{handle.name}' already exists")
        self._items[handle.name] = handle
        return handle

    def __getitem__(self, name: str) -> Handle:
        return self._items[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def of_kind(self, kind: str) -> dict[str, Handle]:
        return {k: h for k, h in self._items.items() if h.kind == kind}

    @property
    def bodies(self) -> dict[str, BodyHandle]:
        return self.of_kind("body")

    @property
    def ligaments(self) -> dict[str, LigamentHandle]:
        return self.of_kind("ligament")

    @property
    def bushings(self) -> dict[str, BushingHandle]:
        return self.of_kind("bushing")

    @property
    def contacts(self) -> dict[str, ContactHandle]:
        return self.of_kind("contact")

    @property
    def joints(self) -> dict[str, JointHandle]:
        return self.of_kind("joint")

    def sensor_numbers(self) -> dict[str, Any]:
        """Every sensor as ``"<part>/<channel>"`` → Exudyn sensor number (or the
        :class:`SensorColumns` of a shared sensor)."""
        return {f"{name}/{channel}": s for name, h in self._items.items()
                for channel, s in h.sensors.items()}


def sensor_data(mbs, handles: Handles) -> dict[str, np.ndarray]:
    """Recorded data of every sensor, ``"<part>/<channel>"`` → array (time [s] in column 0,
    then the channel's values in internal units). Works after a failed run too: it returns
    what was stored until then."""
    out = {}
    stored: dict[Any, np.ndarray] = {}  # a shared sensor is read once, not once per part
    for key, s in handles.sensor_numbers().items():
        number = s.sensor if isinstance(s, SensorColumns) else s
        if int(number) not in stored:
            data = np.asarray(mbs.GetSensorStoredData(number), dtype=float)
            stored[int(number)] = data.reshape(-1, data.shape[-1]) if data.size else None
        data = stored[int(number)]
        if data is None:
            out[key] = np.zeros((0, 2) if not isinstance(s, SensorColumns)
                                else (0, 1 + s.stop - s.start))
        elif isinstance(s, SensorColumns):
            out[key] = data[:, np.r_[0, 1 + s.start:1 + s.stop]]
        else:
            out[key] = data
    return out
