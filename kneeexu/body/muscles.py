"""Muscle paths on a body: origin, via points and insertion on its segments, and the muscle
lengths a motion gives them (the targets of the muscles' length controllers in forward
dynamics, as the source records them in its inverse kinematics).

A path's length is the sum of the straight pieces between its points. What that leaves out is
named in each path's notes: wrapping surfaces (a path over a wrap object is shorter here than
over the wrap), and conditional or moving path points (kept at their static location, always
active). Units: mm, N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import point_positions


@dataclass(frozen=True)
class MusclePath:
    """``points``: (segment, point [mm] in the segment frame) from origin to insertion;
    ``max_force`` [N]; ``optimal_fiber_length`` and ``tendon_slack_length`` [mm];
    ``on_patella``: the points (indices) that belong on the patella, carried by the segment
    given until a knee part's patella takes them (:func:`.knee_part.on_knee_patella`)."""

    name: str
    points: tuple
    max_force: float
    optimal_fiber_length: float
    tendon_slack_length: float
    notes: tuple[str, ...] = ()
    on_patella: tuple[int, ...] = ()

    @property
    def segments(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(s for s, _ in self.points))


def path_lengths(paths, poses: dict) -> dict[str, np.ndarray]:
    """Length [mm] of every path for segment ``poses`` (segment → (R (N, 3, 3), t (N, 3)))."""
    out = {}
    for m in paths:
        pts = [point_positions(poses, s, p) for s, p in m.points]
        out[m.name] = sum(np.linalg.norm(b - a, axis=1) for a, b in zip(pts, pts[1:]))
    return out


def paths_from_osim(osim, place) -> tuple[MusclePath, ...]:
    """The muscles of an OpenSim model; ``place(body, location)`` maps an OpenSim body and a
    location in it [mm] to (segment, point in the segment frame), or None for a body the
    receiving model lacks (such a muscle is left out)."""
    out = []
    for mu in osim.muscles:
        pts, notes = [], []
        for p in mu.path.points:
            if p.location is None:
                notes.append(f"point {p.name} ({p.type}) has no static location: left out")
                continue
            if not p.fixed:
                notes.append(f"point {p.name} is a {p.type}: kept at its static location")
            placed = place(p.body, np.asarray(p.location, float))
            if placed is None:
                break
            pts.append((placed[0], tuple(placed[1])))
        else:
            if mu.path.wraps:
                notes.append("wraps over " + ", ".join(mu.path.wraps) + ": not modelled "
                             "(straight pieces)")
            if len(pts) >= 2:
                out.append(MusclePath(mu.name, tuple(pts), mu.max_isometric_force,
                                      mu.optimal_fiber_length, mu.tendon_slack_length,
                                      tuple(notes)))
    return tuple(out)
