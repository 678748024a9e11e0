"""Revolute joints with a torsional spring-damper and a torque actuator, as the source builds
every joint (a spherical joint is three of them through two dummy bodies).

``ObjectJointRevoluteZ`` holds the axis; ``ObjectConnectorTorsionalSpringDamper`` on the same two
frames gives the spring, the damper and the actuator: its ``torque`` parameter is the
controller's, set before each step (:func:`set_joint_torque`), and its ``offset`` the
spring's unloaded angle. The angle it reports is frame b's rotation about frame a's z.
"""

from __future__ import annotations

import exudyn as exu
from exudyn import itemInterface as eii

from ..parts import FixedSpec, RevoluteSpec
from .bushings import frame_marker
from .handles import BodyHandle, JointHandle

OVT = exu.OutputVariableType


def set_joint_torque(mbs, handle: JointHandle, torque: float) -> None:
    """The actuator torque [N·mm] about the axis, acting on body b (−torque on a). Exudyn adds
    its ``torque`` parameter to the spring's restoring torque, hence the sign."""
    mbs.SetObjectParameter(handle.spring, "torque", -float(torque))


def joint_angle(mbs, handle: JointHandle) -> float:
    """Current angle [rad] of frame b about frame a's z."""
    return float(mbs.GetObjectOutput(handle.spring, OVT.Rotation))


def add_revolute(mbs, spec: RevoluteSpec, body_a: BodyHandle, body_b: BodyHandle) -> JointHandle:
    ma = frame_marker(mbs, body_a, spec.position_a, spec.rotation_a)
    mb = frame_marker(mbs, body_b, spec.position_b, spec.rotation_b)
    joint = mbs.AddObject(eii.ObjectJointRevoluteZ(
        name=spec.name, markerNumbers=[ma, mb],
        visualization=eii.VObjectJointRevoluteZ(show=False)))
    # A data node lets the spring count whole turns (the angle stays continuous past ±π).
    node = mbs.AddNode(eii.NodeGenericData(initialCoordinates=[0.0], numberOfDataCoordinates=1))
    spring = mbs.AddObject(eii.ObjectConnectorTorsionalSpringDamper(
        name=spec.name + ":spring", markerNumbers=[ma, mb], nodeNumber=node,
        stiffness=spec.stiffness, damping=spec.damping, offset=spec.offset, torque=0.0,
        visualization=eii.VObjectConnectorTorsionalSpringDamper(show=False)))
    return JointHandle(spec.name, joint, spring, (ma, mb), node=node, spec=spec)


def add_joint_sensors(mbs, handle: JointHandle) -> None:
    """Angle [rad], angular rate [rad/s] and the spring + damper + actuator torque [N·mm]."""
    for channel, ovt in (("angle", OVT.Rotation), ("rate", OVT.AngularVelocityLocal),
                         ("torque", OVT.TorqueLocal)):
        handle.sensors[channel] = mbs.AddSensor(eii.SensorObject(
            objectNumber=handle.spring, outputVariableType=ovt, storeInternal=True,
            writeToFile=False))


def add_fixed(mbs, spec: FixedSpec, body_a: BodyHandle, body_b: BodyHandle):
    """Weld two bodies at the spec's frame: all six relative coordinates constrained."""
    ma = frame_marker(mbs, body_a, spec.position_a, spec.rotation_a)
    mb = frame_marker(mbs, body_b, spec.position_b, spec.rotation_b)
    return mbs.AddObject(eii.ObjectJointGeneric(
        name=spec.name, markerNumbers=[ma, mb], constrainedAxes=[1, 1, 1, 1, 1, 1],
        visualization=eii.VObjectJointGeneric(show=False)))
