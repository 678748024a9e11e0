"""Blankevoort 1991 ligaments as ``ObjectConnectorSpringDamper`` with a user force law.

Exudyn calls ``springForceUserFunction(mbs, t, itemNumber, deltaL, deltaL_t, stiffness,
damping, force)`` with deltaL = L − referenceLength [mm] and deltaL_t = dL/dt [mm/s] and applies
the returned scalar along the connector with **positive = tension** (it pulls the two markers
together, as the built-in k·deltaL does); ``tests/build`` checks this sign.

Two backends compute the same law (:mod:`kneeexu.tissues.blankevoort1991`):

- ``"symbolic"``: an expression tree recorded with ``exudyn.symbolic`` and evaluated in C++
  (no Python call per evaluation); the bundle's constants are baked into its own expression,
  so there is one function per connector. It can only be attached after ``Assemble()``
  (:func:`attach_symbolic_law`) and must be kept alive (the handle holds it). Until then the
  connector carries the Python law, so a forgotten attach is slow, never silently wrong.
- ``"python"``: a closure calling the numpy reference law. That law costs ~40 µs per call
  (numpy on scalars), which makes this backend ~100× slower per step than the symbolic one
  (benchmarks/ligament_functions.py); it exists to cross-check the compiled law.

The object's own stiffness/damping are 0: with a user function Exudyn ignores them except to
pass them in, and leaving them 0 keeps anyone reading the item from mistaking them for the law.
"""

from __future__ import annotations

import exudyn as exu
from exudyn import itemInterface as eii
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from ..errors import InputError
from ..parts import LigamentSpec
from ..tissues import blankevoort1991
from .handles import BodyHandle, LigamentHandle

esym = exu.symbolic
OVT = exu.OutputVariableType
BACKENDS = ("symbolic", "python")


def python_law(spec: LigamentSpec):
    """A Python ``springForceUserFunction`` for ``spec`` calling the numpy reference law."""
    l0, k, eps1 = spec.l0, spec.stiffness, spec.eps1
    c_len, c_short = spec.damping_lengthening, spec.damping_shortening
    law = blankevoort1991.force

    def blankevoort_python(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        return float(law(l0 + deltaL, deltaL_t, l0, k, eps1, c_len, c_short))

    return blankevoort_python


def _symbolic_recorder(spec: LigamentSpec):
    """The law written with ``exudyn.symbolic`` operations, branch for branch as in
    :mod:`kneeexu.tissues.blankevoort1991` so that both backends round the same way."""
    l0, k, eps1 = float(spec.l0), float(spec.stiffness), float(spec.eps1)
    c_len, c_short = float(spec.damping_lengthening), float(spec.damping_shortening)

    def blankevoort_symbolic(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        zero = esym.Real(0.0)
        eps = ((l0 + deltaL) - l0) / l0
        toe = 0.25 * k * eps * eps / eps1
        linear = k * (eps - eps1)
        spring = esym.IfThenElse(eps <= 0.0, zero, esym.IfThenElse(eps <= 2.0 * eps1, toe, linear))
        c = esym.IfThenElse(deltaL_t >= 0.0, esym.Real(c_len), esym.Real(c_short))
        damper = esym.IfThenElse(eps > 0.0, c * deltaL_t, zero)
        return esym.max(spring + damper, zero)

    return blankevoort_symbolic


def add_ligament(mbs, spec: LigamentSpec, body_a: BodyHandle, body_b: BodyHandle,
                 backend: str) -> LigamentHandle:
    """Add one bundle between ``spec.point_a`` on body_a and ``spec.point_b`` on body_b."""
    if backend not in BACKENDS:
        raise InputError(f"unknown ligament backend '{backend}'", key="ligament_backend",
                         expected=" or ".join(BACKENDS), got=backend)
    ma = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body_a.body,
                                              localPosition=list(spec.point_a)))
    mb = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body_b.body,
                                              localPosition=list(spec.point_b)))
    function = python_law(spec)
    obj = mbs.AddObject(eii.ObjectConnectorSpringDamper(
        name=spec.name, markerNumbers=[ma, mb], referenceLength=spec.l0, stiffness=0.0,
        damping=0.0, springForceUserFunction=function))
    return LigamentHandle(spec.name, obj, (ma, mb), backend, function=function, spec=spec)


def attach_symbolic_law(mbs, handle: LigamentHandle) -> None:
    """Compile and attach the symbolic law of one bundle; call after ``mbs.Assemble()``."""
    if handle.backend != "symbolic":
        return
    fn = CreateSymbolicUserFunction(mbs, _symbolic_recorder(handle.spec),
                                    "springForceUserFunction", handle.object)
    mbs.SetObjectParameter(handle.object, "springForceUserFunction", fn)
    handle.function = fn


def add_ligament_sensors(mbs, handle: LigamentHandle) -> None:
    """Tension [N] (≥ 0) and length [mm] of the bundle."""
    for channel, ovt in (("force", OVT.ForceLocal), ("length", OVT.Distance)):
        handle.sensors[channel] = mbs.AddSensor(eii.SensorObject(
            objectNumber=handle.object, outputVariableType=ovt, storeInternal=True,
            writeToFile=False))
