"""Turn a :class:`kneeexu.parts.Parts` into Exudyn items in one call.

Order matters in Exudyn 1.13: every item and sensor is added first, then ``Assemble()``, then
what needs an assembled system (symbolic ligament laws, global coordinate indices, load
dependencies). Items added after that need another :func:`assemble_system` — solving with
``autoAssemble=False`` fails on them, and a bare ``mbs.Assemble()`` drops the load dependencies
(:func:`kneeexu.mbs.run_dynamic` re-assembles through :func:`assemble_system` when needed).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import InputError
from ..parts import Parts
from ..units import GRAVITY
from .bodies import add_body_sensors, add_rigid_body, assign_coordinates
from .bushings import add_bushing, add_bushing_sensors
from .contact_batch import BatchedPair, ContactBatch
from .contact_loads import add_contact_pair, add_contact_sensors, finalize_contact_pair
from .handles import Handles
from .joints import add_fixed, add_joint_sensors, add_revolute
from .ligaments import BACKENDS, add_ligament, add_ligament_sensors, attach_symbolic_law

DEFAULT_GRAVITY = (0.0, GRAVITY, 0.0)  # mm/s²; y is superior
# "loads": four user-function loads per pair (contact_loads); "batched": all pairs in one
# ObjectGenericODE2 with an analytic Jacobian (contact_batch); "batched_numerical": the same
# object with Exudyn's numerical Jacobian (for comparison).
CONTACT_COUPLINGS = ("loads", "batched", "batched_numerical")


def build(mbs, parts: Parts, *, contacts: Mapping[str, object] | None = None,
          ligament_backend: str = "symbolic", gravity=DEFAULT_GRAVITY,
          sensors: bool = True, assemble: bool = True,
          contact_coupling: str = "loads") -> Handles:
    """Add ``parts`` to the empty-or-not ``mbs``, assemble it and return the handles.

    contacts: contact objects by the names the contact pairs refer to (each with
    ``evaluate(pose_a, pose_b, vel_a, vel_b, want_jacobian)``). ligament_backend: "symbolic"
    (compiled) or "python". gravity [mm/s²], global. sensors: add the standard sensors of every
    part (stored in memory). assemble=False leaves ``mbs`` unassembled so that the caller can
    add its own items first; it must then call :func:`assemble_system` (not ``mbs.Assemble()``).
    contact_coupling: one of :data:`CONTACT_COUPLINGS` (same handles and sensor channels).
    """
    if ligament_backend not in BACKENDS:
        raise InputError(f"unknown ligament backend '{ligament_backend}'",
                         key="ligament_backend", expected=" or ".join(BACKENDS),
                         got=ligament_backend)
    if contact_coupling not in CONTACT_COUPLINGS:
        raise InputError(f"unknown contact coupling '{contact_coupling}'",
                         key="contact_coupling", expected=" / ".join(CONTACT_COUPLINGS),
                         got=contact_coupling)
    contacts = dict(contacts or {})
    missing = sorted({p.contact for p in parts.contact_pairs} - set(contacts))
    if missing:
        raise InputError("contact pairs refer to contact objects that were not supplied",
                         key="contacts", expected="objects named " + ", ".join(missing),
                         got=sorted(contacts))
    gravity = np.asarray(gravity, dtype=float)

    handles = Handles()
    for spec in parts.bodies:
        handles.add(add_rigid_body(mbs, spec, gravity))
    for spec in parts.ligaments:
        handles.add(add_ligament(mbs, spec, handles[spec.body_a], handles[spec.body_b],
                                 ligament_backend))
    for spec in parts.bushings:
        handles.add(add_bushing(mbs, spec, handles[spec.body_a], handles[spec.body_b]))
    for spec in parts.revolutes:
        handles.add(add_revolute(mbs, spec, handles[spec.body_a], handles[spec.body_b]))
    for spec in parts.fixed:
        add_fixed(mbs, spec, handles[spec.body_a], handles[spec.body_b])
    if contact_coupling == "loads":
        for spec in parts.contact_pairs:
            handles.add(add_contact_pair(mbs, spec, contacts[spec.contact],
                                         handles[spec.body_a], handles[spec.body_b]))
    elif parts.contact_pairs:
        batch = ContactBatch(jacobian="numerical" if contact_coupling == "batched_numerical"
                             else "analytic")
        for spec in parts.contact_pairs:
            handles.add(batch.add_pair(spec, contacts[spec.contact], handles[spec.body_a],
                                       handles[spec.body_b]))
        batch.add_to_mbs(mbs)

    if sensors:
        add_standard_sensors(mbs, handles)

    if assemble:
        assemble_system(mbs, handles)
    return handles


def assemble_system(mbs, handles: Handles) -> None:
    """``mbs.Assemble()`` followed by :func:`finalize`. Use this instead of a bare Assemble:
    Exudyn drops load dependencies on every Assemble (measured in 1.13.6)."""
    mbs.Assemble()
    finalize(mbs, handles)


def add_standard_sensors(mbs, handles: Handles) -> None:
    """Body poses and velocities, ligament tension and length, bushing deflection and load,
    contact loads, joint angles and torques."""
    adders = {"body": add_body_sensors, "ligament": add_ligament_sensors,
              "bushing": add_bushing_sensors, "contact": add_contact_sensors,
              "joint": add_joint_sensors}
    for h in handles.values():
        adders[h.kind](mbs, h)  # a batched pair has no loads, so no load sensors
    for batch in _batches(handles):
        batch.add_sensors(mbs, handles.contacts)


def _batches(handles: Handles) -> list[ContactBatch]:
    found = {id(h.coupling.batch): h.coupling.batch for h in handles.contacts.values()
             if isinstance(h.coupling, BatchedPair)}
    return list(found.values())


def finalize(mbs, handles: Handles) -> None:
    """The steps that need an assembled system; call after every ``mbs.Assemble()``."""
    for h in handles.bodies.values():
        assign_coordinates(mbs, h)
    for h in handles.ligaments.values():
        attach_symbolic_law(mbs, h)
    for h in handles.contacts.values():
        if not isinstance(h.coupling, BatchedPair):  # the batch needs no post-Assemble step
            finalize_contact_pair(mbs, h)
