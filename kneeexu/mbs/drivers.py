"""Prescribed knee flexion: one rotational constraint, the other five relative DOF free.

An ``ObjectJointGeneric`` with ``constrainedAxes = [0, 0, 0, 0, 0, 1]`` between a joint frame J0
on the femur and J1 on the tibia, both equal at the start pose: z = the flexion axis direction,
y = the tibial long axis (superior, made orthogonal to z), x = y × z. With one locked rotation
Exudyn 1.13 writes the universal-joint equation ``x0' · y1 = 0``, where x0' is J0's x axis
turned by the ``offsetUserFunction``'s rotation offset θ(t) about z0 (checked in its C++ source,
CObjectJointGeneric.cpp, and by tests/mbs/test_drivers.py). For the Grood–Suntay
decomposition R = Rz(α)·Rx(β)·Ry(γ) of J1 in J0 this equation is cos β · sin(θ − α) = 0: it
holds the Grood–Suntay flexion α at θ exactly, whatever the ad/abduction β and the internal
rotation γ, and the three translations are not constrained at all.

Why a constraint rather than a stiff torsional spring: it follows the prescribed angle exactly
(no stiffness to tune against the contact stiffness, no extra stiff mode), costs one algebraic
equation, and its Lagrange multiplier is the flexion moment the knee needs (output
``TorqueLocal`` component 2, N·mm, about the axis x0' × y1, i.e. conjugate to α).

The offset function is a Python callback of time only, evaluated with the constraint's
residual and Jacobian.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np
from exudyn import itemInterface as eii

from ..errors import InputError
from .handles import BodyHandle

OVT = exu.OutputVariableType


@dataclass
class FlexionDriverHandle:
    """The driving constraint: ``object`` (ObjectJointGeneric), ``markers`` (J0 on body a, J1
    on body b), ``angle`` (t [s] → rad), ``frame`` (3×3 joint axes in global at the start)."""

    name: str
    object: Any
    markers: tuple[Any, Any]
    angle: Callable[[float], float]
    frame: np.ndarray
    sensors: dict[str, Any] = field(default_factory=dict)
    function: Any = None  # the offset user function, kept alive here

    kind = "driver"


def joint_frame(direction, long_axis=(0.0, 1.0, 0.0)) -> np.ndarray:
    """Columns x, y, z of the joint frame in global: z along ``direction``, y the component of
    ``long_axis`` perpendicular to it."""
    z = np.asarray(direction, float)
    nz = np.linalg.norm(z)
    if not (np.isfinite(nz) and nz > 0):
        raise InputError("flexion axis direction must be a non-zero vector", got=direction)
    z = z / nz
    y = np.asarray(long_axis, float)
    y = y - (y @ z) * z
    ny = np.linalg.norm(y)
    if not ny > 1e-6:
        raise InputError("the long axis must not be parallel to the flexion axis",
                         got={"direction": list(z), "long_axis": list(long_axis)})
    y = y / ny
    return np.column_stack([np.cross(y, z), y, z])


def _frame_marker(mbs, body: BodyHandle, point, frame):
    rb = np.asarray(body.reference_rotation, float)
    pb = np.asarray(body.reference_position, float)
    return mbs.AddMarker(eii.MarkerBodyRigid(
        bodyNumber=body.body, localHT=exu.HT(rotation=rb.T @ frame,
                                             translation=rb.T @ (np.asarray(point, float) - pb))))


def add_flexion_driver(mbs, name: str, body_a: BodyHandle, body_b: BodyHandle, point,
                       direction, angle: Callable[[float], float],
                       long_axis=(0.0, 1.0, 0.0)) -> FlexionDriverHandle:
    """Make body b turn by ``angle(t)`` [rad] about ``direction`` (global, through ``point``
    [mm]) relative to body a, measured from the bodies' reference (start) poses, as the
    Grood–Suntay flexion with ``long_axis`` (global at the start) as body b's long axis.
    Add before ``Assemble()``; ``angle(0)`` should match the start pose (normally 0)."""
    frame = joint_frame(direction, long_axis)
    ma = _frame_marker(mbs, body_a, point, frame)
    mb = _frame_marker(mbs, body_b, point, frame)

    def flexion_offset(mbs, t, itemNumber, parameters):
        return [0.0, 0.0, 0.0, 0.0, 0.0, float(angle(t))]

    obj = mbs.AddObject(eii.ObjectJointGeneric(
        name=name, markerNumbers=[ma, mb], constrainedAxes=[0, 0, 0, 0, 0, 1],
        offsetUserFunction=flexion_offset,
        visualization=eii.VObjectJointGeneric(show=False)))
    return FlexionDriverHandle(name, obj, (ma, mb), angle, frame, function=flexion_offset)


def add_driver_sensors(mbs, handle: FlexionDriverHandle) -> None:
    """The constraint's moment [N·mm] (component 2 drives flexion; 0, 1 and the forces are
    the free axes' zero multipliers)."""
    handle.sensors["torque"] = mbs.AddSensor(eii.SensorObject(
        objectNumber=handle.object, outputVariableType=OVT.TorqueLocal, storeInternal=True,
        writeToFile=False))
