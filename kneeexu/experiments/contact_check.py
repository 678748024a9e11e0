"""Contact check: push each contact pair's moving body onto the fixed one and record the forces.

For each flexion angle the moving body (tibia, patella or meniscus) is placed by rigid rotation
about the knee's flexion axis, then translated along its approach direction: first back to the
pose of first touch (found by bisection on the deepest point's signed distance), then through
the scenario's approach values. Each contact's force, medial/lateral (region) split, contact area
and peak pressure come from the compiled SDF kernel. No dynamics and no Exudyn: it checks the
geometry, the contact law and the kernel together on a real knee in a second or two.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..anatomy.patellar_grid import patellar_grid
from ..contact.mesh_contact import MeshContact
from ..contact.points import vertex_points
from ..contact.sdf import build_sdf
from ..errors import InputError
from ..knee.geometry import KneeGeometry, Pose
from ..results import Channel

# Direction, in the moving body's frame, that drives it into the fixed body.
APPROACH = {"tibia": (0.0, 1.0, 0.0), "meniscus_medial": (0.0, 1.0, 0.0),
            "meniscus_lateral": (0.0, 1.0, 0.0), "patella": (-1.0, 0.0, 0.0)}


@dataclass
class PairSetup:
    name: str
    contact: MeshContact
    fixed_body: str
    moving_body: str


@dataclass
class ContactCheckResult:
    channels: list[Channel]
    pressures: dict  # (pair, flexion index) -> (points in moving body frame, pressure [MPa])
    notes: list[str]


def medial_to_lateral(points: np.ndarray, components: np.ndarray) -> np.ndarray | None:
    """Contact regions = the surface's connected pieces, numbered by increasing mean z (medial
    first for a right knee): region 0 / 1 of the tibial cartilage are medial / lateral."""
    ids = np.unique(components)
    if len(ids) < 2:
        return None
    order = ids[np.argsort([points[components == i, 2].mean() for i in ids])]
    remap = np.empty(ids.max() + 1, dtype=np.int64)
    remap[order] = np.arange(len(order))
    return remap[components]


def setup_pairs(geometry: KneeGeometry, scenario, progress=print) -> list[PairSetup]:
    pairs = []
    for name, spec in scenario.contacts.items():
        if not spec.enabled:
            continue
        a, b = geometry.surface(spec.sdf_surface), geometry.surface(spec.point_surface)
        if b.body not in APPROACH:
            raise InputError(f"contact '{name}': no approach direction for body '{b.body}'",
                             key=f"contacts.{name}.point_surface",
                             expected="a surface on " + ", ".join(APPROACH))
        t0 = time.perf_counter()
        sdf = build_sdf(geometry.contact_surface(spec.sdf_surface),
                        spacing=scenario.geometry.sdf_spacing,
                        margin=scenario.geometry.sdf_margin)
        if spec.mode == "element":
            grid = patellar_grid(b.mesh, cell=spec.element_size)
            pts, nrm, area, labels = grid.centres, grid.normals, grid.areas, None
        else:
            pts, nrm, area, comp = vertex_points(geometry.contact_surface(spec.point_surface))
            labels = medial_to_lateral(pts, comp)
        contact = MeshContact(sdf, pts, nrm, area, spec.law, mode=spec.mode, labels=labels)
        progress(f"  {name}: SDF of {spec.sdf_surface} {sdf.shape} ready in "
                 f"{time.perf_counter() - t0:.2f} s, {len(pts)} points on {spec.point_surface}")
        pairs.append(PairSetup(name, contact, a.body, b.body))
    if not pairs:
        raise InputError("no enabled contact pairs", key="contacts",
                         expected="at least one entry with enabled: true")
    return pairs


def _deepest_distance(contact: MeshContact, pose_a: Pose, pose_b: Pose) -> float:
    # points of B in A's frame
    world = pose_b.apply(contact.points)
    local = (world - pose_a.translation) @ pose_a.rotation
    d, _ = contact.sdf.query(local)
    return float(np.min(d))


def first_touch(contact: MeshContact, pose_a: Pose, pose_b: Pose, direction: np.ndarray,
                span: float = 20.0, march: float = 0.25, tol: float = 1e-4) -> float:
    """Offset s [mm] along ``direction`` (global) at which B's deepest point just touches A.

    Marches in from ``-span`` in steps of ``march`` [mm] to the first overlap, then bisects:
    a thin cartilage shell can be passed right through, so "far in" need not mean overlapping.
    """
    def g(s):
        return _deepest_distance(contact, pose_a, Pose(pose_b.rotation, pose_b.translation + s * direction))

    if not g(-span) > 0:
        raise InputError("surfaces overlap even when pulled apart by the search span",
                         expected=f"separation at {span} mm back from the reference pose")
    lo = -span
    for hi in np.arange(-span + march, span + march / 2, march):
        if g(hi) < 0:
            break
        lo = hi
    else:
        raise InputError("surfaces never come into contact along the approach direction",
                         expected=f"first touch within ±{span} mm of the reference pose")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def run(geometry: KneeGeometry, scenario, progress=print) -> ContactCheckResult:
    exp = scenario.experiment
    pairs = setup_pairs(geometry, scenario, progress)
    rows = {k: [] for k in ("flexion", "approach", "first_touch", "force", "force_medial",
                            "force_lateral", "area", "peak_pressure", "seconds_per_eval")}
    pair_col, pressures = [], {}
    zero = (np.zeros(3), np.zeros(3))
    for pair in pairs:
        # Flexion rotates only bodies carried by the tibia; a patella pair is checked once.
        moves = geometry.flexed_pose(pair.moving_body, 1.0) is not geometry.reference_poses[pair.moving_body]
        angles = exp.flexion_angles if moves else exp.flexion_angles[:1]
        for i, angle in enumerate(angles):
            pa = geometry.flexed_pose(pair.fixed_body, angle)
            pb = geometry.flexed_pose(pair.moving_body, angle)
            direction = pb.rotation @ np.asarray(APPROACH[pair.moving_body])
            s0 = first_touch(pair.contact, pa, pb, direction)
            for approach in exp.approach:
                pose_b = Pose(pb.rotation, pb.translation + (s0 + approach) * direction)
                args = ((pa.translation, pa.rotation), (pose_b.translation, pose_b.rotation))
                t0 = time.perf_counter()
                res = pair.contact.evaluate(*args, zero, zero)
                dt = time.perf_counter() - t0
                region = np.nan_to_num(res.region_force)
                # force on the moving body, along its approach direction: compression
                comp = -region @ direction
                rows["flexion"].append(angle)
                rows["approach"].append(approach)
                rows["first_touch"].append(s0)
                rows["force"].append(float(-res.force_b @ direction))
                rows["force_medial"].append(float(comp[0]) if len(comp) > 1 else np.nan)
                rows["force_lateral"].append(float(comp[1]) if len(comp) > 1 else np.nan)
                rows["area"].append(pair.contact.contact_area(res))
                rows["peak_pressure"].append(float(np.max(res.pressure)))
                rows["seconds_per_eval"].append(dt)
                pair_col.append(pair.name)
            pressures[(pair.name, i)] = (pair.contact.points, res.pressure.copy())
            progress(f"  {pair.name} at {np.degrees(angle):5.1f} deg: first touch {s0:+.3f} mm, "
                     f"{rows['force'][-1]:.1f} N at {exp.approach[-1]:.2f} mm")
    units = {"flexion": "deg", "approach": "mm", "first_touch": "mm", "force": "N",
             "force_medial": "N", "force_lateral": "N", "area": "mm^2", "peak_pressure": "MPa",
             "seconds_per_eval": "ms"}
    names = [p.name for p in pairs]
    channels = [Channel("pair_index", "1", [names.index(n) for n in pair_col])]
    channels += [Channel(k, units[k], v) for k, v in rows.items()]
    notes = [f"pair {j}: {p.name} ({p.contact.mode}, {len(p.contact.points)} points)"
             for j, p in enumerate(pairs)]
    notes += list(geometry.notes)
    return ContactCheckResult(channels, pressures, notes)
