"""The knee's quadriceps tone lines: one constant-force line per scenario entry from a point on
the patella towards a point fixed in the femur (default knee: its ``quad_*`` landmarks; Lenhart
knee: the smith2019 muscle's first path point on the patella and the one before it; implant
knee: the Lenhart lines carried over by :class:`kneeexu.knee.implant.LenhartMapping`).

Units: mm, N. No Exudyn here.
"""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError, InputError
from .model import QuadricepsLine

# Scenario quadriceps line -> default-knee landmark / smith2019 muscle.
DEFAULT_QUADRICEPS = {"rectus_femoris": "quad_RF", "vastus_medialis": "quad_VM",
                      "vastus_lateralis": "quad_VL", "vastus_intermedius": "quad_VI"}
LENHART_QUADRICEPS = {"rectus_femoris": "recfem_r", "vastus_medialis": "vasmed_r",
                      "vastus_lateralis": "vaslat_r", "vastus_intermedius": "vasint_r"}


def pose_in_femur(smith, body: str, values: dict[str, float] | None = None):
    """(R, t) of smith2019 ``body``'s frame in femur_distal_r's, its joints' coordinates at
    ``values`` (internal units) or their defaults."""
    from ..io.osim_joints import child_pose_in_parent_body

    known = {"femur_distal_r": (np.eye(3), np.zeros(3))}
    changed = True
    while body not in known and changed:
        changed = False
        for joint in smith.joints.values():
            p, c = joint.parent.body, joint.child.body
            if (p in known) == (c in known):
                continue
            try:
                r, t = child_pose_in_parent_body(joint, values)
            except InputError:  # spline-driven joints elsewhere in the body are never needed
                continue
            if p in known:
                rp, tp = known[p]
                known[c] = (rp @ r, rp @ t + tp)
            else:
                rc, tc = known[c]
                # parent in child: (rᵀ, −rᵀt), then into the femur frame
                known[p] = (rc @ r.T, tc - rc @ r.T @ t)
            changed = True
    if body not in known:
        raise GeometryError(f"no joint chain from femur_distal_r to '{body}'", file=smith.file)
    return known[body]


def quadriceps_lines(scenario, geometry, smith):
    """The scenario's quadriceps lines on ``geometry`` (smith2019.osim read as ``smith`` for
    the Lenhart and implant knees): (lines, notes)."""
    if geometry.source == "gc4_jw":
        return _implant_lines(scenario, geometry, smith)
    q = scenario.knee.quadriceps
    lines, notes = [], []
    table = DEFAULT_QUADRICEPS if geometry.source == "default" else LENHART_QUADRICEPS
    for line in q.lines:  # names checked by _check_names
        if geometry.source == "default":
            lm = geometry.landmarks.get(table[line])
            if lm is None or (lm.body1, lm.body2) != ("femur", "patella"):
                raise GeometryError(f"default knee landmark '{table[line]}' missing or not "
                                    "femur -> patella", key=f"landmarks.{table[line]}")
            origin, point = np.asarray(lm.point1, float), np.asarray(lm.point2, float)
            notes.append(f"quadriceps {line}: landmark {lm.name}")
        else:
            muscle = smith.muscle(table[line])
            pts = muscle.path.points
            k = next((j for j, p in enumerate(pts) if p.body == "patella_r" and j > 0), None)
            if k is None or pts[k - 1].body == "patella_r":
                raise GeometryError(f"muscle {muscle.name} has no path point on the patella "
                                    "after one off it", file=smith.file)
            prev = pts[k - 1]
            r, t = pose_in_femur(smith, prev.body)
            origin = r @ np.asarray(prev.location, float) + t
            point = np.asarray(pts[k].location, float)
            wraps = (f", ignoring its wrap over {', '.join(muscle.path.wraps)}"
                     if muscle.path.wraps else "")
            notes.append(f"quadriceps {line}: smith2019 {muscle.name} from {pts[k].name} (patella) "
                         f"towards {prev.name} ({prev.body}, joints at default coordinates){wraps}")
        lines.append(QuadricepsLine(line, tuple(point), tuple(origin), q.force_per_line))
    return tuple(lines), notes


def _implant_lines(scenario, geometry, smith):
    """The Lenhart knee's quadriceps lines carried onto the implant knee: the femoral point
    by the Lenhart mapping, the patellar point through the Lenhart patella's reference pose."""
    from .bundles import Attachment
    from .implant import _lenhart_knee, implant_mapping, map_attachment

    lenhart = _lenhart_knee()
    mapping = implant_mapping(geometry, lenhart)
    lines, notes = quadriceps_lines(scenario, lenhart, smith)
    femur = {"femur": lenhart.reference_poses["femur"]}
    out = []
    for line in lines:
        point = map_attachment(Attachment("patella", np.asarray(line.point, float)), mapping,
                               lenhart.reference_poses, geometry).point
        origin = map_attachment(Attachment("femur", np.asarray(line.origin, float)), mapping,
                                femur, geometry).point
        out.append(QuadricepsLine(line.name, tuple(point), tuple(origin), line.force))
    return tuple(out), [n + ", mapped onto gc4_jw" for n in notes]
