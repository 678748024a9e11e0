"""Muscle tone on the knee: the knee-crossing muscles of smith2019.osim as force lines
(``knee.muscle_tone``), the way jam-resources simulates its subject's dynamic-MRI experiment
(every muscle at 2 % activation, the hip flexed 20°). A relaxed leg is not silent, and a knee
driven with its quadriceps tone alone is pulled forward and into internal rotation by its
patellar tendon with nothing behind to balance it.

Each muscle pulls from its first path point on the shank (tibia, talus, calcaneus: all fixed to
the tibia here) or the patella towards the point before it, read with smith2019's joints at
their defaults except the hip and ankle flexion the scenario gives. Wraps are left out: the
lines are straight, so a muscle wrapping over the condyles pulls along its chord.

Each pulls with its share of its maximum force (law ``constant``), or with the share as its
activation at its current muscle–tendon length, passive force added (``hill_rigid_tendon``,
:mod:`kneeexu.tissues.hill_rigid_tendon`): the rest of its path (off the line) keeps the length
it has at the reading pose, the line's own length changes as the knee moves.

Units: mm, N. No Exudyn here.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..tissues.hill_rigid_tendon import HillMuscle
from .model import ToneLine
from .quadriceps import pose_in_femur

# smith2019.osim bodies the knee-only model carries with the tibia (the ankle held) or the
# patella; everything proximal of them is fixed with the femur (the hip held).
SHANK_BODIES = ("tibia_proximal_r", "tibia_r", "talus_r", "calcn_r", "toes_r")
PATELLA_BODY = "patella_r"
HIP_COORDINATE, ANKLE_COORDINATE = "hip_flex_r", "ankle_flex_r"


def knee_crossing_muscles(smith) -> tuple[str, ...]:
    """The muscles of ``smith`` with a path point proximal of the knee and one on the shank or
    the patella: smith2019's 13 (4 quadriceps, 4 hamstrings, gracilis, sartorius, TFL and the
    two gastrocnemii)."""
    distal = set(SHANK_BODIES) | {PATELLA_BODY}
    out = []
    for m in smith.muscles:
        bodies = [p.body for p in m.path.points]
        if any(b in distal for b in bodies) and any(b not in distal for b in bodies):
            out.append(m.name)
    return tuple(out)


def _path_length(smith, muscle, values: dict) -> float:
    """The muscle's path length [mm] through its points (straight, no wraps)."""
    pts = []
    for p in muscle.path.points:
        r, t = pose_in_femur(smith, p.body, values)
        pts.append(r @ np.asarray(p.location, float) + t)
    return float(np.linalg.norm(np.diff(np.asarray(pts), axis=0), axis=1).sum())


def _line(smith, name: str, values: dict) -> tuple[str, np.ndarray, np.ndarray, float, float]:
    """(knee body, point [mm, its frame], origin [mm, femur frame], the line's length and the
    path's length off it [mm]) at the reading pose."""
    muscle = smith.muscle(name)
    distal = set(SHANK_BODIES) | {PATELLA_BODY}
    pts = muscle.path.points
    k = next((j for j, p in enumerate(pts) if p.body in distal and j > 0), None)
    if k is None or pts[k - 1].body in distal or pts[k].location is None:
        raise InputError(f"muscle '{name}' does not cross the knee", file=smith.file,
                         key=f"knee.muscle_tone.muscles.{name}",
                         expected="a path from above the knee to the shank or the patella")
    prev = pts[k - 1]
    r, t = pose_in_femur(smith, prev.body, values)
    origin = r @ np.asarray(prev.location, float) + t
    rb, tb = pose_in_femur(smith, pts[k].body, values)
    target = PATELLA_BODY if pts[k].body == PATELLA_BODY else "tibia_proximal_r"
    body = "patella" if target == PATELLA_BODY else "tibia"
    # The point in the knee body's frame (smith2019's patella_r / tibia_proximal_r frames are
    # the Lenhart knee's patella and tibia frames), both bodies at their default pose.
    rk, tk = pose_in_femur(smith, target, values)
    on_body = rb @ np.asarray(pts[k].location, float) + tb
    point = rk.T @ (on_body - tk)
    # Points proximal of the line ride with the femur, those distal with the knee body: the
    # rest of the path keeps its length.
    span = float(np.linalg.norm(origin - on_body))
    return body, point, origin, span, _path_length(smith, muscle, values) - span


def tone_lines(scenario, geometry, smith) -> tuple[tuple[ToneLine, ...], list[str]]:
    """The scenario's ``knee.muscle_tone`` as lines on ``geometry`` (smith2019.osim read as
    ``smith``): (lines, notes). Only the Lenhart knee has these muscles."""
    tone = scenario.knee.muscle_tone
    if not tone.muscles:
        return (), []
    if geometry.source != "lenhart2015":  # describe_knee refuses it before this
        raise InputError(f"no smith2019 muscle paths on knee '{geometry.source}'",
                         key="knee.muscle_tone.muscles", expected="geometry.knee: lenhart2015")
    known = knee_crossing_muscles(smith)
    values = {HIP_COORDINATE: tone.hip_flexion, ANKLE_COORDINATE: tone.ankle_flexion}
    lines, notes = [], []
    for name, share in tone.muscles.items():
        if name not in known:
            raise InputError(f"no knee-crossing muscle '{name}' in smith2019.osim",
                             file=smith.file, key=f"knee.muscle_tone.muscles.{name}",
                             expected=", ".join(known))
        if not 0.0 <= share <= 1.0:
            raise InputError("a muscle's tone is a share of its maximum force",
                             key=f"knee.muscle_tone.muscles.{name}", expected="0 ≤ share ≤ 1",
                             got=share)
        if share == 0.0:  # off: an extending scenario's way to take a muscle out
            continue
        body, point, origin, span, rest = _line(smith, name, values)
        m = smith.muscle(name)
        fmax = float(m.max_isometric_force)
        hill = None
        force = share * fmax
        if tone.law == "hill_rigid_tendon":
            hill = HillMuscle(fmax, m.optimal_fiber_length, m.tendon_slack_length,
                              m.pennation_angle_at_optimal, share)
            force = hill.force(rest + span)
        lines.append(ToneLine(name, body, tuple(map(float, point)), tuple(map(float, origin)),
                              force, hill, rest))
        law = ("constant" if hill is None else
               f"Hill, rigid tendon: {force:.1f} N at the reading pose")
        notes.append(f"tone {name}: {share:g} of {fmax:.0f} N on the {body} ({law}), a "
                     f"straight line (hip {np.degrees(tone.hip_flexion):g}°, ankle "
                     f"{np.degrees(tone.ankle_flexion):g}°)")
    return tuple(lines), notes
