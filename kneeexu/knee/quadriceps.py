"""The knee's quadriceps tone lines: one constant-force line per scenario entry from a point on
the patella towards a point fixed in the femur (default knee: its ``quad_*`` landmarks; Lenhart
knee: the smith2019 muscle's first path point on the patella and the one before it; implant
knee: the Lenhart lines carried over by :class:`kneeexu.knee.implant.LenhartMapping`).

Units: mm, N. No Exudyn here.
"""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError
from .model import QuadricepsLine
from .muscle_paths import crossing_line

# Scenario quadriceps line -> default-knee landmark / smith2019 muscle.
DEFAULT_QUADRICEPS = {"rectus_femoris": "quad_RF", "vastus_medialis": "quad_VM",
                      "vastus_lateralis": "quad_VL", "vastus_intermedius": "quad_VI"}
LENHART_QUADRICEPS = {"rectus_femoris": "recfem_r", "vastus_medialis": "vasmed_r",
                      "vastus_lateralis": "vaslat_r", "vastus_intermedius": "vasint_r"}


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
            cl = crossing_line(smith, muscle)
            if cl is None or cl.body != "patella":
                raise GeometryError(f"muscle {muscle.name} has no path point on the patella "
                                    "after one off it", file=smith.file)
            origin, point = cl.origin, cl.point
            wraps = (f", ignoring its wrap over {', '.join(muscle.path.wraps)}"
                     if muscle.path.wraps else "")
            notes.append(f"quadriceps {line}: smith2019 {muscle.name} from {cl.point_name} "
                         f"(patella) towards {cl.origin_name} ({cl.origin_body}, joints at "
                         f"default coordinates){wraps}")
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
