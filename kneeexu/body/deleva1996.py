"""Segment inertia parameters of de Leva (1996), Table 4.

de Leva P. Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters. J Biomech 1996;
29(9):1223-1230. Table 4: for each segment of the reference sample (females: stature 1735 mm,
61.9 kg; males: 1741 mm, 73.0 kg) its length between the named endpoints [mm], mass [% of body
mass], centre of mass [% of the length, from the first endpoint] and radii of gyration about the
CoM [% of the length]: sagittal, transverse, longitudinal.

GEBOD (Cheng et al. 1994), the source's regression, is not used: only one of its 32 survey
equations is printed in the source (its appendix 2) and the rest could not be found.

How the columns map onto axes. The longitudinal radius is about the segment's long axis; de Leva
names the other two after planes without saying which axis each is about. We take "sagittal" as
the axis normal to the frontal plane (anteroposterior for an upright segment) and "transverse"
as the mediolateral axis: then the trunk, wider than it is deep, has its larger moment about the
anteroposterior axis, as a solid of that shape must. For the foot, whose long axis is
anteroposterior, "sagittal" is then about its height axis (the axis normal to the frontal
plane with the foot turned upright).
"""

from __future__ import annotations

from dataclasses import dataclass

REFERENCE = {"female": {"stature": 1735.0, "mass": 61.9},
             "male": {"stature": 1741.0, "mass": 73.0}}


@dataclass(frozen=True)
class Row:
    """One Table 4 row for one sex; fractions, not percent."""

    origin: str
    end: str
    length: float     # mm, reference sample
    mass: float       # of body mass
    com: float        # of length, from origin
    r_sagittal: float
    r_transverse: float
    r_longitudinal: float


# (origin, end, length mm, mass %, CoM %, r_sag %, r_trans %, r_long %) female | male.
# Head: the second head definition (vertex to cervicale), which includes the neck.
_TABLE4 = {
    "head_neck": (("VERT", "CERV"), (243.7, 6.68, 48.41, 27.1, 29.5, 26.1),
                  (242.9, 6.94, 50.02, 30.3, 31.5, 26.1)),
    "upper_trunk": (("SUPR", "XYPH"), (142.5, 15.45, 20.77, 74.6, 50.2, 71.8),
                    (170.7, 15.96, 29.99, 71.6, 45.4, 65.9)),
    "middle_trunk": (("XYPH", "OMPH"), (205.3, 14.65, 45.12, 43.3, 35.4, 41.5),
                     (215.5, 16.33, 45.02, 48.2, 38.3, 46.8)),
    "lower_trunk": (("OMPH", "MHIP"), (181.5, 12.47, 49.20, 43.3, 40.2, 44.4),
                    (145.7, 11.17, 61.15, 61.5, 55.1, 58.7)),
    "upper_arm": (("SJC", "EJC"), (275.1, 2.55, 57.54, 27.8, 26.0, 14.8),
                  (281.7, 2.71, 57.72, 28.5, 26.9, 15.8)),
    "forearm": (("EJC", "WJC"), (264.3, 1.38, 45.59, 26.1, 25.7, 9.4),
                (268.9, 1.62, 45.74, 27.6, 26.5, 12.1)),
    "hand": (("WJC", "MET3"), (78.0, 0.56, 74.74, 53.1, 45.4, 33.5),
             (86.2, 0.61, 79.00, 62.8, 51.3, 40.1)),
    "thigh": (("HJC", "KJC"), (368.5, 14.78, 36.12, 36.9, 36.4, 16.2),
              (422.2, 14.16, 40.95, 32.9, 32.9, 14.9)),
    "shank": (("KJC", "LMAL"), (432.3, 4.81, 44.16, 27.1, 26.7, 9.3),
              (434.0, 4.33, 44.59, 25.5, 24.9, 10.3)),
    "foot": (("HEEL", "TTIP"), (228.3, 1.29, 40.14, 29.9, 27.9, 13.9),
             (258.1, 1.37, 44.15, 25.7, 24.5, 12.4)),
}

# Segments that appear once per side.
PAIRED = ("upper_arm", "forearm", "hand", "thigh", "shank", "foot")


def table(sex: str) -> dict[str, Row]:
    """Table 4 for ``sex`` ('female' or 'male'), fractions."""
    if sex not in REFERENCE:
        raise ValueError(f"de Leva 1996 has no table for sex {sex!r}; expected 'female' or 'male'")
    col = 1 if sex == "female" else 2
    out = {}
    for name, row in _TABLE4.items():
        (origin, end), values = row[0], row[col]
        length, mass, com, rs, rt, rl = values
        out[name] = Row(origin, end, length, mass / 100, com / 100, rs / 100, rt / 100, rl / 100)
    return out
