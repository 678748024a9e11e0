"""The knee description: a scenario and a knee geometry in, a :class:`~kneeexu.knee.model.KneeModel`
out — bodies, ligament bundles, meniscus joints, contact objects and quadriceps lines, ready
for the builder (:mod:`kneeexu.mbs`). One code path for the three knees; only where ligament
and muscle attachments come from differs (default knee: its manifest landmarks; Lenhart knee:
``smith2019.osim``; implant knee: the Lenhart knee's, mapped onto the implant,
:mod:`kneeexu.knee.implant`, which has no menisci).

Bodies (all starting at the geometry's reference pose):

- ``femur``: fixed; its frame is the global frame.
- ``tibia``, ``patella``: free; the body frame is the geometry's body frame (so contact points
  and SDFs stay in mesh coordinates) and ``RigidBodySpec.com`` holds the centre-of-mass offset.
  Mass properties from the bone mesh at the source's bone density (1.08e-6 kg/mm³). The Lenhart
  tibia mesh is the proximal tibia only, so its mass and inertia are those of that part.
- ``meniscus_<side>_wNN``: one per wedge (:mod:`kneeexu.knee.menisci`), frame at the wedge's
  centre of mass in (e_θ, e_r, e_z) axes, joined to its neighbours by 6×6 bushings.

Ligaments: each scenario bundle is one Blankevoort line between its two attachments
(:mod:`kneeexu.knee.ligament_specs`).

Quadriceps: one constant-force line per ``knee.quadriceps.lines`` entry (:mod:`.quadriceps`);
muscle tone (``knee.muscle_tone``, Lenhart knee): one per muscle (:mod:`.tone`).

Units: mm, t, s, N. No Exudyn here. ``python -m kneeexu.knee <scenario.yaml>`` prints a summary.
"""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from ..anatomy.mass_properties import mass_properties
from ..errors import GeometryError, InputError
from .bundles import (SOURCE_BUNDLES, default_bundle_lines, format_report,
                      lenhart_bundle_lines, lenhart_bundle_report, read_smith2019)
from .contact_pose import seat_tibia
from .contacts import knee_contacts
from .geometry import KneeGeometry, load_knee, rotation_about
from .ligament_specs import bundle_specs, extra_strand_specs, resolver
from .menisci import SIDES, joint_bushings, wedge_bodies
from .model import KneeModel
from .quadriceps import DEFAULT_QUADRICEPS, LENHART_QUADRICEPS, quadriceps_lines
from .tone import tone_lines
from ..parts import Parts, RigidBodySpec
from ..units import DENSITY_BONE, DENSITY_MENISCUS

__all__ = ["describe_knee", "lenhart_bundle_report", "body_poses", "ligament_lengths",
           "meniscus_joint_table", "meniscus_markdown", "DEFAULT_QUADRICEPS", "LENHART_QUADRICEPS", "SOURCE_BUNDLES"]

# ----------------------------------------------------------------------------------- bodies


def _kg(mass_t: float) -> str:
    return f"{mass_t * 1e3:.4g} kg"


def _bone_body(geometry: KneeGeometry, body: str) -> tuple[RigidBodySpec, str]:
    surface = geometry.surface(f"{body}_bone")
    mp = geometry.derived(("mass", surface.role), lambda: mass_properties(
        surface.mesh, DENSITY_BONE, name=f"{geometry.source} {body} bone"))
    pose = geometry.reference_poses[body]
    spec = RigidBodySpec(name=body, mass=mp.mass, com=mp.com, inertia=mp.inertia,
                         position=pose.translation, rotation=pose.rotation)
    note = (f"{body}: {_kg(mp.mass)} ({mp.volume / 1e3:.1f} cm³ of {surface.origin} at "
            f"{DENSITY_BONE * 1e3:g} kg/mm³), COM {np.round(mp.com, 1).tolist()} mm in its frame")
    if geometry.source == "lenhart2015" and body == "tibia":
        note += ("; the Lenhart tibia mesh is the proximal tibia only, so mass and inertia are "
                 "that part's")
    return spec, note


def _femur(geometry: KneeGeometry) -> tuple[RigidBodySpec, str]:
    # Fixed to ground: its mass never enters; report the bone's where the knee has one.
    if "femur_bone" in geometry.surfaces:
        mp = geometry.derived(("mass", "femur_bone"), lambda: mass_properties(
            geometry.surface("femur_bone").mesh, DENSITY_BONE, name="femur bone"))
        return (RigidBodySpec(name="femur", mass=mp.mass, com=mp.com, inertia=mp.inertia,
                              fixed=True),
                f"femur: fixed (frame = global); {_kg(mp.mass)} of distal femur bone, unused")
    return (RigidBodySpec(name="femur", mass=0.0, fixed=True),
            "femur: fixed (frame = global); no femur bone mesh, mass 0 (a fixed body needs none)")


def _contact_pose(scenario, geometry, contacts):
    """The tibia seated in extension on the scenario's two tibiofemoral contacts."""
    names = list(contacts.tibiofemoral)
    if len(names) != 2:
        raise InputError("the contact pose needs the medial and the lateral tibiofemoral "
                         "contact", key="ligaments.l0_pose",
                         expected="contacts.tibiofemoral enabled, split by compartment",
                         got=names)
    medial, lateral = (contacts.objects[n] for n in sorted(names, key=lambda n: "lateral" in n))
    return seat_tibia(medial, lateral, geometry.reference_poses["femur"],
                      geometry.reference_poses["tibia"], scenario.ligaments.seating_force)


# ----------------------------------------------------------------------------------- the knee


def _available_bundles(geometry: KneeGeometry) -> tuple[str, ...]:
    if geometry.source == "gc4_jw":
        from .implant import IMPLANT_BUNDLES

        return IMPLANT_BUNDLES
    return SOURCE_BUNDLES


def _check_names(scenario, geometry: KneeGeometry) -> None:
    """Refuse unknown bundle and quadriceps names, and muscle tone on a knee without
    smith2019's muscles, before any expensive step."""
    available = _available_bundles(geometry)
    for name in scenario.ligaments.bundles:
        if name not in available:
            why = (" (not in this knee: resected or replaced by the implant)"
                   if name in SOURCE_BUNDLES else "")
            raise InputError(f"knee '{geometry.source}' has no attachments for bundle "
                             f"'{name}'{why}", key=f"ligaments.bundles.{name}",
                             expected="one of " + ", ".join(available))
    table = DEFAULT_QUADRICEPS if geometry.source == "default" else LENHART_QUADRICEPS
    for i, line in enumerate(scenario.knee.quadriceps.lines):
        if line not in table:
            raise InputError(f"unknown quadriceps line '{line}'", key=f"knee.quadriceps.lines[{i}]",
                             expected="one of " + ", ".join(table))
    if scenario.knee.muscle_tone.muscles and geometry.source != "lenhart2015":
        raise InputError("muscle tone needs smith2019's muscle paths, which only the Lenhart "
                         f"knee has (this knee: '{geometry.source}')",
                         key="knee.muscle_tone.muscles",
                         expected="geometry.knee: lenhart2015, or no muscle tone")


def _reference_loads(model_parts, contacts, tibiofemoral, patellofemoral, meniscal) -> list[str]:
    """Notes on contact already loaded at the reference pose (overlapping meshes): force [N] and
    deepest penetration [mm] per contact group."""
    poses = {b.name: (np.asarray(b.position), np.asarray(b.rotation)) for b in model_parts.bodies}
    zero = (np.zeros(3), np.zeros(3))
    groups = {}
    to_femur = {names[0] for names in meniscal.values() if names}
    for pair in model_parts.contact_pairs:
        res = contacts[pair.contact].evaluate(poses[pair.body_a], poses[pair.body_b], zero, zero)
        group = ("tibiofemoral" if pair.name in tibiofemoral else
                 "patellofemoral" if pair.name == patellofemoral else
                 "meniscus-femur" if pair.name in to_femur else
                 "meniscus-tibia" if pair.body_b in meniscal else pair.name)
        g = groups.setdefault(group, [0.0, 0.0, 0, ""])
        force = float(np.linalg.norm(res.force_b))
        g[0] += force
        deepest = float(res.penetration.max(initial=0.0))
        g[1] = max(g[1], deepest)
        g[2] += force > 0
        band = contacts[pair.contact].sdf.band
        if deepest >= band - 1e-3:  # the field saturates there: the true overlap may be deeper
            g[3] = f" (= the SDF band {band:g} mm: the overlap may be deeper)"
    loaded = {k: v for k, v in groups.items() if v[0] > 0}
    if not loaded:
        return ["contact at the reference pose: none carries force (the meshes do not overlap)"]
    return ["contact at the reference pose: meshes overlap, loads before any motion: " + "; ".join(
        f"{k} {v[0]:.1f} N over {v[2]} contact(s), deepest {v[1]:.2f} mm{v[3]}"
        for k, v in loaded.items())]


def describe_knee(scenario, geometry: KneeGeometry | None = None) -> KneeModel:
    """The knee model of ``scenario`` (a validated :class:`kneeexu.scenario.schema.Scenario`) on
    ``geometry`` (default: the knee its ``geometry`` section names)."""
    geometry = geometry if geometry is not None else load_knee(scenario.geometry)
    _check_names(scenario, geometry)
    notes = list(geometry.notes)
    femur, note = _femur(geometry)
    notes.append(note)
    bodies = {"femur": femur}
    for name in ("tibia", "patella"):
        bodies[name], note = _bone_body(geometry, name)
        notes.append(note)

    wedges, bushings, joints = {}, [], {}
    # The implant knee has no menisci; the other knees have both.
    sides = () if geometry.source == "gc4_jw" else SIDES
    for side in sides:
        meniscus = scenario.knee.menisci.get(side)
        if meniscus is None:
            raise InputError(f"no {side} meniscus", key=f"knee.menisci.{side}",
                             expected="wedge_angle, moduli and damping_ratio for both menisci")
        wb = wedge_bodies(geometry, side, meniscus.wedge_angle)
        wedges[side] = wb
        for w in wb:
            bodies[w.name] = w.spec
        for spec, joint in joint_bushings(wb, meniscus):
            bushings.append(spec)
            joints[spec.name] = joint
        whole = geometry.derived(("mass", f"meniscus_{side}"), lambda: mass_properties(
            geometry.surface(f"meniscus_{side}").mesh, DENSITY_MENISCUS))
        kind = "explicit matrix" if meniscus.matrix is not None else "derived from tissue moduli"
        notes.append(f"meniscus {side}: {len(wb)} wedges of {math.degrees(meniscus.wedge_angle):g}°, "
                     f"{_kg(sum(w.spec.mass for w in wb))} (whole meniscus {_kg(whole.mass)}), "
                     f"{len(wb) - 1} 6x6 joints ({kind}), damping {meniscus.damping_ratio:g} s x K")

    smith, report = None, ()
    if geometry.source == "default":
        lines = default_bundle_lines(geometry)
    elif geometry.source == "lenhart2015":
        smith = read_smith2019()
        lines, report = lenhart_bundle_lines(geometry, smith)
        notes.append("Lenhart ligaments: smith2019.osim strands mapped onto the source bundles:")
        notes.extend("  " + line for line in format_report(report))
    elif geometry.source == "gc4_jw":
        from .implant import implant_bundle_lines

        smith = read_smith2019()
        lines = implant_bundle_lines(geometry, smith, list(scenario.ligaments.bundles))
        notes.append("implant ligaments: the Lenhart knee's bundles mapped onto the implant "
                     "(kneeexu.knee.implant.implant_bundle_lines)")
    else:
        raise GeometryError(f"no ligament attachments for knee '{geometry.source}'",
                            key="geometry.knee", expected="default, lenhart2015 or gc4_jw")
    contacts = knee_contacts(scenario, geometry, bodies, wedges)
    notes.extend(contacts.notes)
    seated = {}
    if scenario.ligaments.l0_pose == "contact":
        contact_pose = _contact_pose(scenario, geometry, contacts)
        seated = {"tibia": contact_pose.tibia}
        notes.append(contact_pose.note())
    ligaments, lengths, lig_notes = bundle_specs(scenario, geometry, lines, wedges, seated)
    notes.extend(lig_notes)
    extra, extra_notes = extra_strand_specs(scenario, geometry, smith, resolver(wedges),
                                            seated)
    ligaments += extra
    notes.extend(extra_notes)
    quadriceps, q_notes = quadriceps_lines(scenario, geometry, smith)
    notes.extend(q_notes)
    tone, tone_notes = tone_lines(scenario, geometry, smith)
    notes.extend(tone_notes)

    parts = Parts(bodies=tuple(bodies.values()), ligaments=tuple(ligaments),
                      bushings=tuple(bushings), contact_pairs=tuple(contacts.pairs))
    notes.extend(_reference_loads(parts, contacts.objects, contacts.tibiofemoral,
                                  contacts.patellofemoral, contacts.meniscal))
    wedge_names = {side: tuple(w.name for w in wb) for side, wb in wedges.items()}
    return KneeModel(
        name=scenario.name, source=geometry.source, parts=parts,
        contacts=MappingProxyType(dict(contacts.objects)), quadriceps=quadriceps, tone=tone,
        flexion_axis=geometry.flexion_axis,
        bundle_groups=MappingProxyType({s.name: (s.name,) for s in ligaments}),
        wedges=MappingProxyType(wedge_names),
        patellofemoral_contact=contacts.patellofemoral,
        patellar_element_areas=contacts.patellar_element_areas,
        tibiofemoral_contacts=tuple(contacts.tibiofemoral),
        notes=tuple(notes),
        bundle_imaging_lengths=MappingProxyType(lengths),
        meniscus_joints=MappingProxyType(joints),
        meniscal_contacts=MappingProxyType(dict(contacts.meniscal)),
        tibia_carried=("tibia",) + tuple(n for names in wedge_names.values() for n in names),
        bundle_report=report,
    )


# ----------------------------------------------------------------------------------- helpers


def body_poses(model: KneeModel, flexion: float = 0.0) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Start pose (position [mm], rotation) of every body, with the tibia and the bodies it
    carries (the wedges) rotated rigidly by ``flexion`` [rad] about the model's flexion axis."""
    point, direction = (np.asarray(v, float) for v in model.flexion_axis)
    r = rotation_about(direction, flexion)
    out = {}
    for b in model.parts.bodies:
        pos, rot = np.asarray(b.position), np.asarray(b.rotation)
        if b.name in model.tibia_carried:
            pos, rot = r @ (pos - point) + point, r @ rot
        out[b.name] = (pos, rot)
    return out


def ligament_lengths(model: KneeModel, poses: dict | None = None) -> dict[str, float]:
    """Straight-line length [mm] of every ligament at ``poses`` (default: the start poses)."""
    poses = poses if poses is not None else body_poses(model)
    out = {}
    for lig in model.parts.ligaments:
        (pa, ra), (pb, rb) = poses[lig.body_a], poses[lig.body_b]
        a = pa + ra @ np.asarray(lig.point_a)
        b = pb + rb @ np.asarray(lig.point_b)
        out[lig.name] = float(np.linalg.norm(b - a))
    return out


def meniscus_joint_table(model: KneeModel) -> list[dict]:
    """One row per meniscus joint: name, L [mm], A [mm²], I_r, I_z, J [mm⁴], Kθ, Kr, Kz [N/mm],
    TKθ, TKr, TKz [N·mm/rad]."""
    rows = []
    for name, j in model.meniscus_joints.items():
        p = j.params
        rows.append({"joint": name, "L": j.length, "A": j.area, "I_r": j.i_r, "I_z": j.i_z,
                     "J": j.torsion, "k_theta": p.k_theta, "k_r": p.k_r, "k_z": p.k_z,
                     "tk_theta": p.tk_theta, "tk_r": p.tk_r, "tk_z": p.tk_z})
    return rows


def summary(model: KneeModel) -> list[str]:
    """Counts and the meniscus joint statistics, as text lines."""
    parts = model.parts
    out = [f"knee {model.source} ({model.name}): {len(parts.bodies)} bodies "
           f"({sum(len(v) for v in model.wedges.values())} wedges: "
           + ", ".join(f"{k} {len(v)}" for k, v in model.wedges.items())
           + f"), {len(parts.ligaments)} bundles, {len(parts.bushings)} meniscus joints, "
           f"{len(parts.contact_pairs)} contact pairs"]
    rows = meniscus_joint_table(model)
    for side in model.wedges:
        sel = [r for r in rows if r["joint"].startswith(f"meniscus_{side}_")]
        if not sel:
            continue
        out.append(f"meniscus {side} joints (median [min, max]):")
        for key, unit in (("L", "mm"), ("A", "mm²"), ("I_r", "mm⁴"), ("I_z", "mm⁴"), ("J", "mm⁴"),
                          ("k_theta", "N/mm"), ("k_r", "N/mm"), ("k_z", "N/mm"),
                          ("tk_theta", "N·mm/rad"), ("tk_r", "N·mm/rad"), ("tk_z", "N·mm/rad")):
            v = np.array([r[key] for r in sel])
            out.append(f"  {key:8s} {np.median(v):10.4g} [{v.min():.4g}, {v.max():.4g}] {unit}")
    return out


_TABLE_COLUMNS = (("L", "L [mm]"), ("A", "A [mm²]"), ("I_r", "I_r [mm⁴]"), ("I_z", "I_z [mm⁴]"),
                  ("J", "J [mm⁴]"), ("k_theta", "Kθ [N/mm]"), ("k_r", "Kr = Kz [N/mm]"),
                  ("tk_theta", "TKθ [N·mm/rad]"), ("tk_r", "TKr [N·mm/rad]"),
                  ("tk_z", "TKz [N·mm/rad]"))


def meniscus_markdown(model: KneeModel) -> str:
    """Markdown tables of the meniscus joints: a median/min/max summary per meniscus and one
    row per joint (what docs/meniscus_matrix_defaults.md shows)."""
    rows = meniscus_joint_table(model)
    head = "| " + " | ".join(h for _, h in _TABLE_COLUMNS) + " |"
    rule = "|" + "---|" * len(_TABLE_COLUMNS)
    out = [f"### {model.source} knee ({model.name})", ""]
    for side, names in model.wedges.items():
        sel = [r for r in rows if r["joint"].startswith(f"meniscus_{side}_")]
        if not sel:
            continue
        out += [f"**{side}**: {len(names)} wedges, {len(sel)} joints", "",
                "| | " + head[2:], "|---" + rule]
        for label, fn in (("median", np.median), ("min", np.min), ("max", np.max)):
            out.append(f"| {label} | " + " | ".join(
                f"{fn([r[k] for r in sel]):.4g}" for k, _ in _TABLE_COLUMNS) + " |")
        out.append("")
    out += ["<details><summary>every joint</summary>", "", "| joint |" + head[1:], "|---" + rule]
    for r in rows:
        out.append(f"| {r['joint']} | " + " | ".join(f"{r[k]:.4g}" for k, _ in _TABLE_COLUMNS) + " |")
    out += ["", "</details>", ""]
    return "\n".join(out)
