"""The anthropometric body's right-leg muscles, taken from lenhart2015.osim (the MRI knee's own
subject, 44 right-leg muscles) and mapped onto its segments by landmarks and scale.

Each Lenhart body goes to the segment it belongs to; a path point moves with a similarity
that takes the Lenhart joint centre at the segment's proximal end to the body's, scaled by the
ratio of the segment's length in the two models (pelvis: the hip-centre spacing; thigh: hip to
knee; shank and talus: knee to ankle; foot parts: subtalar centre to the metatarsophalangeal
joint). Both models stand in their build pose with the same axes (x anterior, y up, z right),
so no rotation is needed. The patella's points are placed with the shank and marked
(``MusclePath.on_patella``): a body with the anatomical knee part carries them on its patella,
so the quadriceps pulls through the patellar tendon; a hinge or spherical knee carries them on
the shank (the tendon is about inextensible, so the path keeps its length change).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from .from_osim import default_frames
from .model import BodyModel
from .muscles import MusclePath, paths_from_osim

# Lenhart body -> (segment, its proximal joint in lenhart2015, the body's landmark there).
_BODY_MAP = {
    "pelvis": ("pelvis", None, "MHIP"),
    "femur_r": ("thigh_r", "hip_r", "HJC_r"),
    "femur_distal_r": ("thigh_r", "hip_r", "HJC_r"),
    "patella_r": ("shank_r", "knee_r", "KJC_r"),
    "tibia_proximal_r": ("shank_r", "knee_r", "KJC_r"),
    "tibia_r": ("shank_r", "knee_r", "KJC_r"),
    "talus_r": ("talus_r", "ankle_r", "AJC_r"),
    "calcn_r": ("rear_foot_r", "subtalar_r", "STJ_r"),
    "toes_r": ("toes_r", "mtp_r", "MTP_r"),
}
_PATELLA = "@patella"   # a mark while mapping: the point is the patella's
# Segment -> (Lenhart joints, body landmarks) whose distance gives its scale.
_LENGTHS = {
    "pelvis": (("hip_r", "hip_l"), ("HJC_r", "HJC_l")),
    "thigh_r": (("hip_r", "knee_r"), ("HJC_r", "KJC_r")),
    "shank_r": (("knee_r", "ankle_r"), ("KJC_r", "AJC_r")),
    "talus_r": (("knee_r", "ankle_r"), ("KJC_r", "AJC_r")),
    "rear_foot_r": (("subtalar_r", "mtp_r"), ("STJ_r", "MTP_r")),
    "toes_r": (("subtalar_r", "mtp_r"), ("STJ_r", "MTP_r")),
}


def lenhart_muscles(model: BodyModel, osim) -> tuple[MusclePath, ...]:
    """``osim`` (lenhart2015.osim, read) muscles on ``model``'s segments."""
    missing = [lm for _, _, lm in _BODY_MAP.values() if lm not in model.landmarks]
    if missing:
        raise InputError("the body lacks the landmarks the muscle map needs: "
                         + ", ".join(sorted(set(missing))), expected="an anthropometric body")
    poses, centres = default_frames(osim)
    lm = {k: np.asarray(v, float) for k, v in model.landmarks.items()}
    centre = {k: np.asarray(c[1]) for k, c in centres.items()}
    centre["pelvis"] = 0.5 * (centre["hip_r"] + centre["hip_l"])
    scale = {seg: np.linalg.norm(lm[b] - lm[a]) / np.linalg.norm(centre[j] - centre[i])
             for seg, ((i, j), (a, b)) in _LENGTHS.items()}

    def place(body, location):
        if body not in _BODY_MAP or body not in poses:
            return None
        seg, joint, landmark = _BODY_MAP[body]
        r, t = poses[body]
        p = t + r @ location
        origin_len = centre["pelvis" if joint is None else joint]
        at = lm[landmark] + scale[seg] * (p - origin_len)
        return seg, at - np.asarray(model.segments[seg].origin)

    def marked(body, location):   # the patella's points: placed with the shank, marked
        placed = place(body, location)
        if placed is None or body != "patella_r":
            return placed
        return _PATELLA, placed

    out = []
    for m in paths_from_osim(osim, marked):
        on = tuple(i for i, (s, _) in enumerate(m.points) if s == _PATELLA)
        pts = tuple((p[0], tuple(p[1])) if s == _PATELLA else (s, p) for s, p in m.points)
        out.append(dataclasses.replace(m, points=pts, on_patella=on))
    return tuple(out)
