"""Muscle tone on the knee: the knee-crossing muscles of smith2019.osim as constant-force lines
(``knee.muscle_tone``), the way jam-resources simulates its subject's dynamic-MRI experiment
(every muscle at 2 % activation, the hip flexed 20°). A relaxed leg is not silent, and a knee
driven with its quadriceps tone alone is pulled forward and into internal rotation by its
patellar tendon with nothing behind to balance it.

Each muscle pulls from its first path point on the shank (tibia, talus, calcaneus: all fixed to
the tibia here) or the patella towards the point before it, read with smith2019's joints at
their defaults except the hip and ankle flexion the scenario gives. Wraps are left out: the
lines are straight, so a muscle wrapping over the condyles pulls along its chord.

Units: mm, N. No Exudyn here.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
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


def _line(smith, name: str, values: dict) -> tuple[str, np.ndarray, np.ndarray, float]:
    """(knee body, point [mm, its frame], origin [mm, femur frame], max force [N])."""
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
    point = rk.T @ (rb @ np.asarray(pts[k].location, float) + tb - tk)
    return body, point, origin, float(muscle.max_isometric_force)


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
        body, point, origin, fmax = _line(smith, name, values)
        lines.append(ToneLine(name, body, tuple(map(float, point)), tuple(map(float, origin)),
                              share * fmax))
        notes.append(f"tone {name}: {share * fmax:.1f} N ({share:g} of {fmax:.0f} N) on the "
                     f"{body}, a straight line (hip {np.degrees(tone.hip_flexion):g}°, ankle "
                     f"{np.degrees(tone.ankle_flexion):g}°)")
    return tuple(lines), notes
