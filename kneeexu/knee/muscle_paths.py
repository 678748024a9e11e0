"""smith2019.osim's muscle paths read on the knee alone: where a body sits in the femur's frame
(its joints at given coordinates) and the straight line a muscle crosses the knee along. The
quadriceps lines (:mod:`.quadriceps`) and the muscle tone (:mod:`.tone`) both pull along it.

Units: mm. No Exudyn here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError, InputError

# smith2019.osim bodies the knee-only model carries with the tibia (the ankle held) or the
# patella; everything proximal of them is fixed with the femur (the hip held).
SHANK_BODIES = ("tibia_proximal_r", "tibia_r", "talus_r", "calcn_r", "toes_r")
PATELLA_BODY = "patella_r"
_DISTAL = frozenset(SHANK_BODIES) | {PATELLA_BODY}
_KNEE_BODY = {PATELLA_BODY: "patella"}  # every shank body: "tibia" (tibia_proximal_r)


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


@dataclass(frozen=True)
class CrossingLine:
    """Where a muscle crosses the knee: from its first path point on the shank or patella
    (``point`` [mm] in the knee ``body``'s frame, ``point_name``) towards the point before it
    (``origin`` [mm, femur frame], ``origin_name`` on ``origin_body``); ``span`` [mm] is the
    line's length and ``rest`` [mm] the rest of the path, at the pose it was read in."""

    body: str
    point: np.ndarray
    point_name: str
    origin: np.ndarray
    origin_name: str
    origin_body: str
    span: float
    rest: float


def path_length(smith, muscle, values: dict | None = None) -> float:
    """The muscle's path length [mm] through its points (straight, no wraps)."""
    pts = []
    for p in muscle.path.points:
        r, t = pose_in_femur(smith, p.body, values)
        pts.append(r @ np.asarray(p.location, float) + t)
    return float(np.linalg.norm(np.diff(np.asarray(pts), axis=0), axis=1).sum())


def crossing_line(smith, muscle, values: dict | None = None) -> CrossingLine | None:
    """``muscle``'s :class:`CrossingLine` with the joints at ``values`` (else their defaults),
    or None if its path does not run from above the knee onto the shank or the patella."""
    pts = muscle.path.points
    k = next((j for j, p in enumerate(pts) if p.body in _DISTAL and j > 0), None)
    if k is None or pts[k - 1].body in _DISTAL or pts[k].location is None:
        return None
    prev, on = pts[k - 1], pts[k]
    r, t = pose_in_femur(smith, prev.body, values)
    origin = r @ np.asarray(prev.location, float) + t
    target = on.body if on.body == PATELLA_BODY else "tibia_proximal_r"
    # smith2019's patella_r / tibia_proximal_r frames are the Lenhart knee's patella and tibia
    # frames; a point on another shank body is carried into the tibia's.
    rb, tb = pose_in_femur(smith, on.body, values)
    on_femur = rb @ np.asarray(on.location, float) + tb
    if on.body == target:
        point = np.asarray(on.location, float)
    else:
        rk, tk = pose_in_femur(smith, target, values)
        point = rk.T @ (on_femur - tk)
    span = float(np.linalg.norm(origin - on_femur))
    return CrossingLine(_KNEE_BODY.get(target, "tibia"), point, on.name, origin, prev.name,
                        prev.body, span, path_length(smith, muscle, values) - span)


def knee_crossing_muscles(smith) -> tuple[str, ...]:
    """The muscles of ``smith`` with a path point proximal of the knee and one on the shank or
    the patella: smith2019's 13 (4 quadriceps, 4 hamstrings, gracilis, sartorius, TFL and the
    two gastrocnemii)."""
    out = []
    for m in smith.muscles:
        bodies = [p.body for p in m.path.points]
        if any(b in _DISTAL for b in bodies) and any(b not in _DISTAL for b in bodies):
            out.append(m.name)
    return tuple(out)
