"""Rigid bodies: Euler-parameter nodes for moving bodies, ObjectGround for fixed ones.

A fixed body becomes an ``ObjectGround`` at its pose rather than a body locked by a joint: it
has no coordinates, no constraint equations and no Jacobian entries, so it costs nothing.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn import itemInterface as eii
from exudyn.rigidBodyUtilities import RigidBodyInertia

from ..parts import RigidBodySpec
from .handles import BodyHandle

OVT = exu.OutputVariableType


def add_rigid_body(mbs, spec: RigidBodySpec, gravity) -> BodyHandle:
    """Add ``spec`` to ``mbs``; ``gravity`` [mm/s²] acts at the COM of moving bodies.

    The body frame origin is the Exudyn reference point (node position); the COM offset and
    the inertia about the COM are converted to Exudyn's inertia about the reference point.
    """
    rot = np.asarray(spec.rotation)
    pos = np.asarray(spec.position)
    if spec.fixed:
        body = mbs.AddObject(eii.ObjectGround(name=spec.name, referencePosition=pos,
                                              referenceRotation=rot))
        marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
        return BodyHandle(spec.name, body, None, marker, True, pos, rot, spec=spec)

    inertia = RigidBodyInertia(mass=spec.mass, inertiaTensor=np.asarray(spec.inertia),
                               com=np.asarray(spec.com), inertiaTensorAtCOM=True)
    g = np.asarray(gravity, dtype=float)
    created = mbs.CreateRigidBody(name=spec.name, referencePosition=pos,
                                  referenceRotationMatrix=rot, inertia=inertia,
                                  initialVelocity=list(spec.velocity),
                                  initialAngularVelocity=list(spec.angular_velocity),
                                  gravity=g, nodeType=exu.NodeType.RotationEulerParameters,
                                  returnDict=True)
    body, node = created["bodyNumber"], created["nodeNumber"]
    marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    return BodyHandle(spec.name, body, node, marker, False, pos, rot,
                      gravity_load=created.get("loadNumber"), spec=spec)


def add_body_sensors(mbs, handle: BodyHandle) -> None:
    """Reference-point position [mm], rotation matrix (9, row-major, body→global), velocity
    [mm/s] and angular velocity [rad/s, global] of a moving body."""
    if handle.fixed:
        return
    for channel, ovt in (("position", OVT.Position), ("rotation", OVT.RotationMatrix),
                         ("velocity", OVT.Velocity), ("angular_velocity", OVT.AngularVelocity)):
        handle.sensors[channel] = mbs.AddSensor(eii.SensorBody(
            bodyNumber=handle.body, localPosition=[0.0, 0.0, 0.0], outputVariableType=ovt,
            storeInternal=True, writeToFile=False))


def assign_coordinates(mbs, handle: BodyHandle) -> None:
    """Record the global ODE2 indices of a moving body's node (valid after Assemble)."""
    if not handle.fixed:
        handle.coordinates = tuple(int(i) for i in mbs.systemData.GetNodeLTGODE2(handle.node))


def body_state(mbs, handle: BodyHandle, configuration=exu.ConfigurationType.Current):
    """((position [mm], rotation body → global), (velocity [mm/s], angular velocity [rad/s]))
    of a body in ``configuration``, global (its reference pose at rest if fixed)."""
    if handle.fixed:
        return ((np.asarray(handle.reference_position, float),
                 np.asarray(handle.reference_rotation, float)), (np.zeros(3), np.zeros(3)))
    out = mbs.GetNodeOutput
    return ((np.asarray(out(handle.node, OVT.Position, configuration)),
             np.asarray(out(handle.node, OVT.RotationMatrix, configuration)).reshape(3, 3)),
            (np.asarray(out(handle.node, OVT.Velocity, configuration)),
             np.asarray(out(handle.node, OVT.AngularVelocity, configuration))))
