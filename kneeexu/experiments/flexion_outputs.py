"""Outputs of a passive-flexion run: named channels with units, arrays and plots.

Everything here reads the recorded sensor data (internal units) and the knee description; no
Exudyn. Written by :func:`write_outputs` into a run folder:

- ``passive_flexion.csv``: one row per recorded time; units in the header;
- ``passive_flexion_arrays.npz``: per-element patellar pressure [MPa] and force [N] with their
  times, element centres [mm, patella frame] and areas [mm²], wedge positions [mm, tibia frame];
  a ``__units__`` entry names each array's unit;
- ``bundle_length_vs_flexion.png`` (as the source's Figure 2.5, one line per bundle, one panel
  per ligament), ``contact_forces_vs_flexion.png``, ``patellar_pressure_<angle>deg.png``.

Sign and frame conventions: contact forces are magnitudes of the force on the moving body
(tibia, patella, wedge); wedge positions are the wedge reference points in the tibia frame;
kinematics are Grood–Suntay (:mod:`kneeexu.kinematics.grood_suntay`), tibia and patella
relative to the femur, zero at the imaging (start) pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import plots
from ..kinematics.grood_suntay import JointFrames
from . import passive_targets
from ..results import Channel, write_arrays, write_table
from ..units import from_internal
from .knee_system import FEMUR, PATELLA, TIBIA

# Ligament families for the panels of the bundle-length plot (source bundle name prefixes).
FAMILIES = ("ACL", "PCL", "LCL", "sMCL", "dMCL", "MPFL", "LPFL", "PT")
PATELLA_ANGLE_NAMES = {"flexion": "flexion", "adduction": "spin_medial",
                       "internal_rotation": "tilt_medial"}


@dataclass
class FlexionOutputs:
    time: np.ndarray                      # s
    flexion: np.ndarray                   # rad, prescribed
    channels: list[Channel]
    arrays: dict                          # name -> (unit, internal values)
    bundles: dict                         # bundle -> (length (T,), force (T,)) mm, N
    contact_forces: dict                  # label -> (T,) N
    pressure_maps: list = field(default_factory=list)  # (angle rad, t s, pressure (N,), F N)
    settle_time: float = 0.0              # s, when the flexion cycle starts
    notes: list[str] = field(default_factory=list)


def _rows(d: np.ndarray, n: int) -> np.ndarray:
    return d[:n, 1:]


def _pose_series(data, body_handle, n):
    if body_handle.fixed:
        p = np.broadcast_to(np.asarray(body_handle.reference_position, float), (n, 3))
        r = np.broadcast_to(np.asarray(body_handle.reference_rotation, float), (n, 3, 3))
        return np.array(p), np.array(r)
    name = body_handle.name
    return (_rows(data[f"{name}/position"], n),
            _rows(data[f"{name}/rotation"], n).reshape(n, 3, 3))


def pair_force_on(handles, data, pair: str, body: str, n: int) -> np.ndarray:
    """Force [N] (n, 3), global, of contact pair ``pair`` on ``body`` (a moving body)."""
    return spec_force_on(handles[pair].spec, data, body, n)


def spec_force_on(spec, data, body: str, n: int) -> np.ndarray:
    """Force [N] (n, 3), global, that the contact pair of ``spec``
    (:class:`~kneeexu.parts.MeshContactPairSpec`) puts on ``body``, from its recorded sensor."""
    side = "a" if spec.body_a == body else "b"
    return _rows(data[f"{spec.name}/force_{side}"], n)


def ligament_force_on(handles, data, name: str, body: str, n: int) -> np.ndarray:
    """Force [N] (n, 3), global, that ligament ``name`` exerts on ``body``: its tension along
    the line from that body's attachment towards the other end."""
    h = handles[name]
    spec = h.spec
    ends = []
    for b, point in ((spec.body_a, spec.point_a), (spec.body_b, spec.point_b)):
        p, r = _pose_series(data, handles[b], n)
        ends.append(p + r @ np.asarray(point, float))
    here, there = (ends[0], ends[1]) if spec.body_a == body else (ends[1], ends[0])
    d = there - here
    tension = _rows(data[f"{name}/force"], n)[:, 0]
    return tension[:, None] * d / np.linalg.norm(d, axis=1)[:, None]


def force_balance(system, data, body: str, loads=None) -> dict[str, np.ndarray]:
    """Forces [N] (T, 3) on ``body`` by source: gravity, applied loads, contacts, ligaments.
    In a static state they add up to zero (the flexion driver applies a moment only)."""
    handles, knee = system.handles, system.knee
    n = min(len(v) for v in data.values() if len(v))
    # The gravity load is mass-proportional: its load vector is the acceleration [mm/s²]
    # (as last set by the load ramp; fully on after the settle phase).
    h = handles[body]
    g = (knee.parts.body(body).mass * np.asarray(
        system.mbs.GetLoadParameter(h.gravity_load, "loadVector"), float)
        if h.gravity_load is not None else np.zeros(3))
    out = {"gravity": np.broadcast_to(g, (n, 3)).copy(),
           "applied": np.broadcast_to(np.asarray((loads or {}).get(body, np.zeros(3)), float),
                                      (n, 3)).copy(),
           "contacts": np.zeros((n, 3)), "ligaments": np.zeros((n, 3))}
    for name, h in handles.contacts.items():
        if body in (h.spec.body_a, h.spec.body_b):
            out["contacts"] += pair_force_on(handles, data, name, body, n)
    for name, h in handles.ligaments.items():
        if body in (h.spec.body_a, h.spec.body_b):
            out["ligaments"] += ligament_force_on(handles, data, name, body, n)
    if any(body in (b.body_a, b.body_b) for b in knee.parts.bushings):
        raise NotImplementedError(f"force balance of '{body}': bushings are not summed")
    return out


def _gs(frames: JointFrames, data, handles, body, n):
    pf, rf = _pose_series(data, handles[FEMUR], n)
    p, r = _pose_series(data, handles[body], n)
    return frames.coordinates(pf, rf, p, r).as_dict()


def _start_pose(spec):
    return (np.asarray(spec.position, float), np.asarray(spec.rotation, float))


def kinematics(system, data, n) -> dict[str, dict[str, np.ndarray]]:
    """Grood–Suntay coordinates of the tibia and the patella relative to the femur."""
    knee, handles = system.knee, system.handles
    point, direction = (np.asarray(v, float) for v in knee.flexion_axis)
    femur = _start_pose(knee.parts.body(FEMUR))
    out = {}
    tib = knee.parts.body(TIBIA)
    out[TIBIA] = _gs(JointFrames.about_flexion_axis(femur, _start_pose(tib), point, direction),
                     data, handles, TIBIA, n)
    if PATELLA in handles.bodies:
        pat = knee.parts.body(PATELLA)
        frames = JointFrames.about_flexion_axis(femur, _start_pose(pat), pat.position, direction)
        out[PATELLA] = _gs(frames, data, handles, PATELLA, n)
    return out


def bundle_series(system, data, n) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per source bundle: mean strand length [mm] and total tension [N] of its ligament parts
    (one part per bundle in the default knee; several strands in the Lenhart knee)."""
    groups = dict(system.knee.bundle_groups) or {k: (k,) for k in system.handles.ligaments}
    out = {}
    for bundle, members in groups.items():
        members = [m for m in members if m in system.handles.ligaments]
        if not members:
            continue
        lengths = np.column_stack([_rows(data[f"{m}/length"], n)[:, 0] for m in members])
        forces = np.column_stack([_rows(data[f"{m}/force"], n)[:, 0] for m in members])
        out[bundle] = (lengths.mean(axis=1), forces.sum(axis=1))
    return out


def _wedge_pairs(system):
    """Contact pairs of each meniscus with the tibia and with the femur."""
    out = {}
    for meniscus, wedges in system.knee.wedges.items():
        wedges = set(wedges)
        for name, h in system.handles.contacts.items():
            ends = {h.spec.body_a, h.spec.body_b}
            if ends & wedges:
                other = (ends - wedges).pop()
                out.setdefault((meniscus, other), []).append((name, (ends & wedges).pop()))
    return out


def collect(run) -> FlexionOutputs:
    """Channels, arrays and series for plots from a finished (or partial) run."""
    system, data = run.system, run.data
    handles, knee = system.handles, system.knee
    n = min(len(v) for v in data.values() if len(v))
    t = data[f"{TIBIA}/position"][:n, 0]
    flexion = np.array([run.angle(x) for x in t])
    ch = [Channel("time", "s", t), Channel("flexion_prescribed", "deg", flexion)]
    if system.driver is not None and f"{system.driver.name}/torque" in data:
        ch.append(Channel("flexion_moment", "N*mm", _rows(data[f"{system.driver.name}/torque"],
                                                          n)[:, 2]))
    kin = kinematics(system, data, n)
    for body, coords in kin.items():
        for k, v in coords.items():
            label = PATELLA_ANGLE_NAMES.get(k, k) if body == PATELLA else k
            unit = "mm" if k in ("lateral", "anterior", "proximal") else "deg"
            ch.append(Channel(f"{body}_{label}", unit, v))

    forces = {}
    for name in knee.tibiofemoral_contacts:
        pair = _pair_of_contact(handles, name)
        if pair:
            forces[name] = np.linalg.norm(pair_force_on(handles, data, pair, TIBIA, n), axis=1)
    pf_pair = _pair_of_contact(handles, knee.patellofemoral_contact)
    if pf_pair:
        forces[knee.patellofemoral_contact] = np.linalg.norm(
            pair_force_on(handles, data, pf_pair, PATELLA, n), axis=1)
    for (meniscus, other), pairs in _wedge_pairs(system).items():
        total = sum(pair_force_on(handles, data, p, w, n) for p, w in pairs)
        forces[f"meniscus_{meniscus}_{other}"] = np.linalg.norm(total, axis=1)
    # Any other pair (e.g. the tibial spines against the notch), on its point body.
    meniscal = {c for names in knee.meniscal_contacts.values() for c in names}
    for name in knee.contacts:
        pair = _pair_of_contact(handles, name)
        if pair and name not in forces and name not in meniscal:
            forces[name] = np.linalg.norm(
                pair_force_on(handles, data, pair, handles[pair].spec.body_b, n), axis=1)
    ch += [Channel(f"{k}_force", "N", v) for k, v in forces.items()]

    arrays = {"time": ("s", t)}
    p_t, r_t = _pose_series(data, handles[TIBIA], n)
    for meniscus, wedges in knee.wedges.items():
        pos = np.stack([np.einsum("nji,nj->ni", r_t, _rows(data[f"{w}/position"], n) - p_t)
                        for w in wedges], axis=1)
        arrays[f"wedge_positions_{meniscus}"] = ("mm", pos)
        centre = pos.mean(axis=1)
        ch += [Channel(f"meniscus_{meniscus}_{a}", "mm", centre[:, i])
               for i, a in enumerate(("x", "y", "z"))]

    bundles = bundle_series(system, data, n)
    for name, h in handles.ligaments.items():
        ch.append(Channel(f"{name}_length", "mm", _rows(data[f"{name}/length"], n)[:, 0]))
        ch.append(Channel(f"{name}_force", "N", _rows(data[f"{name}/force"], n)[:, 0]))
    # Quadriceps and muscle tone lines, as applied (quadriceps:<line>, tone:<muscle>).
    for name in handles.of_kind("load"):
        if f"{name}/force" in data:
            ch.append(Channel(f"{name.replace(':', '_')}_force", "N",
                              np.linalg.norm(_rows(data[f"{name}/force"], n), axis=1)))

    maps = []
    if run.pressure is not None and len(run.pressure[0]):
        tp, pressure, element_force = run.pressure
        contact = knee.contacts[knee.patellofemoral_contact]
        areas = (np.asarray(knee.patellar_element_areas, float)
                 if knee.patellar_element_areas is not None else np.asarray(contact.areas))
        arrays.update({"patellar_pressure_time": ("s", tp),
                       "patellar_pressure": ("MPa", pressure),
                       "patellar_element_force": ("N", element_force),
                       "patellar_element_centres": ("mm", np.asarray(contact.points)),
                       "patellar_element_areas": ("mm^2", areas)})
        maps = _pressure_maps(run, tp, pressure, element_force)
    notes = list(knee.notes)
    rest = run.rest_note()
    if rest:
        notes.append(rest)
    return FlexionOutputs(t, flexion, ch, arrays, bundles, forces, pressure_maps=maps,
                          notes=notes, settle_time=run.settle_time)


def _pair_of_contact(handles, contact_name):
    if contact_name is None:
        return None
    for name, h in handles.contacts.items():
        if h.spec.contact == contact_name:
            return name
    return None


def _pressure_maps(run, tp, pressure, element_force):
    """The recorded pressure closest to each requested angle while flexing (from the end of
    the settle to the maximum flexion); angles the run did not reach within 2° are skipped."""
    flex = np.array([run.angle(x) for x in tp])
    top = tp[int(np.argmax(flex))] if len(flex) else 0.0
    cand = np.flatnonzero((tp >= run.settle_time - 1e-9) & (tp <= top + 1e-9))
    out = []
    for a in run.map_angles:
        if not len(cand):
            break
        i = cand[np.argmin(np.abs(flex[cand] - a))]
        if abs(flex[i] - a) > np.radians(2.0):
            continue
        out.append((a, tp[i], pressure[i], element_force[i].sum(axis=0)))
    return out


def write_outputs(run_dir: Path, out: FlexionOutputs, name: str, plots_too: bool = True):
    run_dir = Path(run_dir)
    write_table(run_dir / "passive_flexion.csv", out.channels)
    write_arrays(run_dir / "passive_flexion_arrays.npz", out.arrays)
    (run_dir / "notes.txt").write_text("\n".join(out.notes) + "\n")
    ch = {c.name: c.values for c in out.channels}
    if np.degrees(np.max(ch["flexion_prescribed"], initial=0.0)) >= 90.0 - 1e-6:
        (run_dir / "passive_targets.md").write_text(passive_targets.markdown(
            passive_targets.evaluate(ch), f"{name}: passive-flexion targets (loading half)"))
        if plots_too:
            passive_targets.plot(run_dir / "passive_targets.png", ch,
                                 f"{name}: passive flexion against the targets")
    if plots_too:
        write_plots(run_dir, out, name)


def write_plots(run_dir: Path, out: FlexionOutputs, name: str) -> None:
    """The bundle-length and contact-force plots over the flexion cycle (the settle, at 0°,
    is left out) and the patellar pressure maps."""
    cycle = out.time >= out.settle_time - 1e-12
    deg = from_internal(out.flexion[cycle], "deg")
    panels: dict[str, dict] = {}
    for bundle, (length, _) in out.bundles.items():
        fam = next((f for f in FAMILIES if bundle.upper().startswith(f.upper())),
                   "menisci and other")
        panels.setdefault(fam, {})[bundle] = (deg, length[cycle])
    plots.panels(run_dir / "bundle_length_vs_flexion.png", panels,
                 xlabel="knee flexion [deg]", ylabel="length [mm]",
                 title=f"{name}: ligament bundle length vs flexion")
    plots.lines(run_dir / "contact_forces_vs_flexion.png", deg,
                {k: v[cycle] for k, v in out.contact_forces.items()},
                xlabel="knee flexion [deg]", ylabel="contact force [N]",
                title=f"{name}: contact forces vs flexion")
    centres = out.arrays.get("patellar_element_centres")
    for angle, t, p, f in out.pressure_maps:
        a = from_internal(angle, "deg")
        plots.pressure_map(run_dir / f"patellar_pressure_{a:.0f}deg.png", centres[1], p,
                           plane=(2, 1), labels=("z (lateral) [mm]", "y (superior) [mm]"),
                           marker="s", size=60,
                           title=f"{name}: patellar pressure at {a:.0f}° flexion\n"
                                 f"t = {t:.2f} s, PF force {np.linalg.norm(f):.1f} N, "
                                 f"peak {float(np.max(p)):.2f} MPa")
