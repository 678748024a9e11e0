"""6×6 linear bushings (meniscus wedge–wedge matrices, marker bushings) as
``ObjectConnectorRigidBodySpringDamper``.

The joint frame enters as two rigid markers whose ``localHT`` is the frame in each body, so
stiffness and damping act in joint axes. The raw object is used (not ``CreateRigidBody-
SpringDamper``) because the helper and the object default ``useIntrinsicFormulation``
differently (True vs False); here the spec decides explicitly.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn import itemInterface as eii

from ..parts import BushingSpec
from .handles import BodyHandle, BushingHandle

OVT = exu.OutputVariableType


def frame_marker(mbs, body: BodyHandle, position, rotation):
    """A rigid marker on ``body`` at the frame ``position`` [mm] / ``rotation`` (its frame)."""
    return mbs.AddMarker(eii.MarkerBodyRigid(
        bodyNumber=body.body, localHT=exu.HT(rotation=np.asarray(rotation),
                                             translation=np.asarray(position))))


def add_bushing(mbs, spec: BushingSpec, body_a: BodyHandle, body_b: BodyHandle) -> BushingHandle:
    """Add the bushing; force/torque act on body b against its motion relative to body a."""
    ma = frame_marker(mbs, body_a, spec.position_a, spec.rotation_a)
    mb = frame_marker(mbs, body_b, spec.position_b, spec.rotation_b)
    obj = mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
        name=spec.name, markerNumbers=[ma, mb], stiffness=np.asarray(spec.stiffness),
        damping=np.asarray(spec.damping), offset=list(spec.offset),
        useIntrinsicFormulation=bool(spec.intrinsic)))
    return BushingHandle(spec.name, obj, (ma, mb), spec=spec)


def add_bushing_sensors(mbs, handle: BushingHandle) -> None:
    """Relative displacement [mm] and rotation [rad] of frame b w.r.t. frame a, and the spring
    force [N] and torque [N·mm] K·u + D·u̇, all in joint axes (at rest: the external load on
    body b that the bushing balances, same sign)."""
    for channel, ovt in (("displacement", OVT.DisplacementLocal), ("rotation", OVT.Rotation),
                         ("force", OVT.ForceLocal), ("torque", OVT.TorqueLocal)):
        handle.sensors[channel] = mbs.AddSensor(eii.SensorObject(
            objectNumber=handle.object, outputVariableType=ovt, storeInternal=True,
            writeToFile=False))
