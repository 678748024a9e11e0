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
from .muscle_paths import crossing_line, knee_crossing_muscles

HIP_COORDINATE, ANKLE_COORDINATE = "hip_flex_r", "ankle_flex_r"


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
        m = smith.muscle(name)
        cl = crossing_line(smith, m, values)
        if cl is None:
            raise InputError(f"muscle '{name}' does not cross the knee", file=smith.file,
                             key=f"knee.muscle_tone.muscles.{name}",
                             expected="a path from above the knee to the shank or the patella")
        fmax = float(m.max_isometric_force)
        hill = None
        force = share * fmax
        if tone.law == "hill_rigid_tendon":
            hill = HillMuscle(fmax, m.optimal_fiber_length, m.tendon_slack_length,
                              m.pennation_angle_at_optimal, share)
            force = hill.force(cl.rest + cl.span)
        lines.append(ToneLine(name, cl.body, tuple(map(float, cl.point)),
                              tuple(map(float, cl.origin)), force, hill, cl.rest))
        law = ("constant" if hill is None else
               f"Hill, rigid tendon: {force:.1f} N at the reading pose")
        notes.append(f"tone {name}: {share:g} of {fmax:.0f} N on the {cl.body} ({law}), a "
                     f"straight line (hip {np.degrees(tone.hip_flexion):g}°, ankle "
                     f"{np.degrees(tone.ankle_flexion):g}°)")
    return tuple(lines), notes
