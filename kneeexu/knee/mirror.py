"""The left knee as the mirror image of a right-knee description: its reflection in the knee
frame's z plane, S = diag(1, 1, −1), with every name suffixed (default ``_l``) so that both knees
can live in one Exudyn system. No Exudyn here.

The right knee's frame is x anterior, y superior, z lateral; the mirror keeps x and y (gravity
along −y stays as it is) and its z points medially. How each quantity maps (S = S⁻¹, det S = −1):

- points, translations, forces, linear velocities, body-local points and normals: x → S x;
- a pose (R body → global, p) → (S R S, S p), still a proper rotation, and
  S R S (S x) + S p = S (R x + p); inertia about the COM in body axes I → S I S;
- pseudo-vectors (rotation axes, angular velocities, torques) w → −S w, because
  S (a × b) = −(S a) × (S b): S exp(θ[d]×) S = exp(θ[−S d]×), a rotation by θ about d becomes
  one by the same θ about −S d, so the flexion axis (0, 0, −1) stays and flexion keeps its sign;
- joint frames map as poses, so a joint's (translation, rotation) in joint axes maps by
  T = diag(S, −S) = diag(1, 1, −1, −1, −1, 1), for rotation vectors and for xyz Tait–Bryan angles
  alike (S Rx(a) Ry(b) Rz(c) S = Rx(−a) Ry(−b) Rz(c)): a bushing's K → T K T, D → T D T,
  offset → T offset gives the load T f. A revolute's joint z axis maps to −S z and
  S Rz(θ) S = Rz(θ): its angle, stiffness and offset stay;
- an SDF d'(x) = d(S x): the grid reversed along k, its origin at the reflected far z corner.
  A reflection keeps which side of the surface is negative.
"""

from __future__ import annotations

import dataclasses
from types import MappingProxyType

import numpy as np

from ..contact.mesh_contact import MeshContact
from ..contact.sdf import SignedDistanceField
from ..errors import InputError
from ..parts import Parts
from .menisci import WedgeJoint
from .model import KneeModel, QuadricepsLine

LEFT_SUFFIX = "_l"
MIRROR = np.array([1.0, 1.0, -1.0])  # the diagonal of S
_SS = np.outer(MIRROR, MIRROR)  # R -> S R S is R * _SS elementwise
_T6 = np.concatenate([MIRROR, -MIRROR])  # (translation, rotation) in joint axes
_SDF_TAG = ":mirror-z"


def mirrored_name(name: str, suffix: str = LEFT_SUFFIX) -> str:
    """The name a part, contact or bundle of the right knee has in its mirror."""
    return f"{name}{suffix}"


def mirror_points(points) -> np.ndarray:
    """S x for points, translations, forces, velocities or normals (..., 3)."""
    return np.asarray(points, float) * MIRROR


def mirror_axis(vector) -> np.ndarray:
    """−S w for pseudo-vectors (..., 3): rotation axes, angular velocities, torques."""
    return np.asarray(vector, float) * -MIRROR


def mirror_pose(rotation, position) -> tuple[np.ndarray, np.ndarray]:
    """(S R S, S p) for one pose ((3, 3), (3,)) or stacked ones ((K, 3, 3), (K, 3)). The map is
    its own inverse: it also takes recorded left-knee poses back into the right knee's frame."""
    return np.asarray(rotation, float) * _SS, mirror_points(position)


def mirror_sdf(sdf: SignedDistanceField) -> SignedDistanceField:
    """The field of the reflected surface. Its cache key is tagged (mirroring twice removes the
    tag), so it never passes for the unmirrored field."""
    origin = np.array(sdf.origin, float)
    origin[2] = -(origin[2] + (sdf.values.shape[2] - 1) * sdf.spacing)
    key = sdf.key[:-len(_SDF_TAG)] if sdf.key.endswith(_SDF_TAG) else sdf.key + _SDF_TAG
    # Contiguous, so that every contact sharing this field shares one grid array.
    return SignedDistanceField(origin=origin, spacing=sdf.spacing,
                               values=np.ascontiguousarray(sdf.values[:, :, ::-1]),
                               band=sdf.band, key=key if sdf.key else "", from_cache=False,
                               build_seconds=0.0)


def mirror_contact(contact, sdf: SignedDistanceField | None = None) -> MeshContact:
    """A new :class:`MeshContact` (own kernel workspace) with points and normals S x, the same
    areas, labels and law numbers in the same order; ``sdf`` the already mirrored field, if
    several contacts share one."""
    if type(contact) is not MeshContact:
        raise InputError(f"cannot mirror a contact object of type {type(contact).__name__}",
                         expected="kneeexu.contact.mesh_contact.MeshContact")
    out = MeshContact(mirror_sdf(contact.sdf) if sdf is None else sdf,
                      mirror_points(contact.points), mirror_points(contact.normals),
                      contact.areas.copy(), contact.params, mode=contact.mode,
                      labels=contact.labels.copy())
    # The per-point law (foundation modulus over thickness, damping) is reflection-invariant;
    # copied because the constructor's arguments that made it are not kept.
    out._law = tuple(np.array(x) if isinstance(x, np.ndarray) else x for x in contact._law)
    return out


def _frames(spec) -> dict:
    out = {}
    for key in ("a", "b"):
        r, p = mirror_pose(getattr(spec, f"rotation_{key}"), getattr(spec, f"position_{key}"))
        out[f"rotation_{key}"], out[f"position_{key}"] = r, p
    return out


def mirror_parts(parts: Parts, suffix: str = LEFT_SUFFIX) -> Parts:
    """Every part reflected and renamed (body references too); validated as any Parts."""
    def n(name):
        return mirrored_name(name, suffix)

    def ends(spec):
        return dict(name=n(spec.name), body_a=n(spec.body_a), body_b=n(spec.body_b))

    bodies = []
    for b in parts.bodies:
        r, p = mirror_pose(b.rotation, b.position)
        bodies.append(dataclasses.replace(
            b, name=n(b.name), com=mirror_points(b.com), inertia=np.asarray(b.inertia) * _SS,
            position=p, rotation=r, velocity=mirror_points(b.velocity),
            angular_velocity=mirror_axis(b.angular_velocity)))
    t = np.outer(_T6, _T6)
    return Parts(
        bodies=bodies,
        ligaments=[dataclasses.replace(s, **ends(s), point_a=mirror_points(s.point_a),
                                       point_b=mirror_points(s.point_b))
                   for s in parts.ligaments],
        bushings=[dataclasses.replace(s, **ends(s), **_frames(s),
                                      stiffness=t * np.asarray(s.stiffness),
                                      damping=t * np.asarray(s.damping),
                                      offset=_T6 * np.asarray(s.offset))
                  for s in parts.bushings],
        contact_pairs=[dataclasses.replace(s, **ends(s), contact=n(s.contact))
                       for s in parts.contact_pairs],
        revolutes=[dataclasses.replace(s, **ends(s), **_frames(s)) for s in parts.revolutes],
        fixed=[dataclasses.replace(s, **ends(s), **_frames(s)) for s in parts.fixed])


def _joint(j, suffix):
    """A meniscus joint record renamed, its couplings to the joint's z (θz, rz) negated as T K T
    does, so that ``stiffness`` still equals the bushing's; its lengths and moduli stay."""
    if not isinstance(j, WedgeJoint):
        raise InputError(f"cannot mirror a meniscus joint record of type {type(j).__name__}",
                         expected="kneeexu.knee.menisci.WedgeJoint")
    params = dataclasses.replace(j.params, k_theta_z=-j.params.k_theta_z, k_r_z=-j.params.k_r_z)
    return dataclasses.replace(j, name=mirrored_name(j.name, suffix),
                               body_a=mirrored_name(j.body_a, suffix),
                               body_b=mirrored_name(j.body_b, suffix), params=params)


_KNOWN_FIELDS = {"name", "source", "parts", "contacts", "quadriceps", "tone", "flexion_axis",
                 "bundle_groups", "wedges", "patellofemoral_contact", "patellar_element_areas",
                 "tibiofemoral_contacts", "notes", "bundle_imaging_lengths", "meniscus_joints",
                 "meniscal_contacts", "tibia_carried", "bundle_report"}


def mirror_knee(knee: KneeModel, suffix: str = LEFT_SUFFIX) -> KneeModel:
    """The left knee of the right-knee description ``knee``, every name + ``suffix`` ("" keeps
    the names: a left knee built on its own, e.g. by
    :func:`kneeexu.experiments.knee_system.build_knee_system`, which looks bodies up by name).

    Side keys ("medial", "lateral" in ``wedges``) stay: the medial meniscus stays medial.
    ``bundle_report`` rows are the right knee's derivation report (smith2019 strand names and
    lengths, which a reflection does not change), kept as they are. Mirroring twice with the
    same S gives back the original numbers.
    """
    if not isinstance(suffix, str):
        raise InputError("the mirrored names' suffix must be a string", got=suffix)
    unknown = {f.name for f in dataclasses.fields(KneeModel)} - _KNOWN_FIELDS
    if unknown:
        raise InputError("KneeModel has fields the mirror does not know how to reflect",
                         got=sorted(unknown))

    def n(name):
        return mirrored_name(name, suffix)

    sdfs = {}  # one mirrored field per shared original
    contacts = {}
    for name, c in knee.contacts.items():
        sdf = getattr(c, "sdf", None)
        if type(c) is MeshContact and id(sdf) not in sdfs:
            sdfs[id(sdf)] = mirror_sdf(sdf)
        contacts[n(name)] = mirror_contact(c, sdfs.get(id(sdf)))
    point, direction = knee.flexion_axis
    areas = knee.patellar_element_areas
    return KneeModel(
        name=n(knee.name), source=knee.source, parts=mirror_parts(knee.parts, suffix),
        contacts=MappingProxyType(contacts),
        quadriceps=tuple(QuadricepsLine(q.name, tuple(mirror_points(q.point)),
                                        tuple(mirror_points(q.origin)), q.force)
                         for q in knee.quadriceps),
        tone=tuple(dataclasses.replace(t, body=n(t.body), point=tuple(mirror_points(t.point)),
                                       origin=tuple(mirror_points(t.origin)))
                   for t in knee.tone),
        flexion_axis=(tuple(map(float, mirror_points(point))),
                      tuple(map(float, mirror_axis(direction)))),
        bundle_groups=MappingProxyType({n(k): tuple(map(n, v))
                                        for k, v in knee.bundle_groups.items()}),
        wedges=MappingProxyType({k: tuple(map(n, v)) for k, v in knee.wedges.items()}),
        patellofemoral_contact=(None if knee.patellofemoral_contact is None
                                else n(knee.patellofemoral_contact)),
        patellar_element_areas=None if areas is None else np.array(areas),
        tibiofemoral_contacts=tuple(map(n, knee.tibiofemoral_contacts)),
        notes=knee.notes + (f"left knee: the mirror (z → −z in the knee frame) of the right "
                            f"knee '{knee.name}', names + '{suffix}'; the notes above are the "
                            "right knee's",),
        bundle_imaging_lengths=MappingProxyType({n(k): v for k, v in
                                                 knee.bundle_imaging_lengths.items()}),
        meniscus_joints=MappingProxyType({n(k): _joint(v, suffix)
                                          for k, v in knee.meniscus_joints.items()}),
        meniscal_contacts=MappingProxyType({n(k): tuple(map(n, v))
                                            for k, v in knee.meniscal_contacts.items()}),
        tibia_carried=tuple(map(n, knee.tibia_carried)),
        bundle_report=knee.bundle_report)
