"""Landmarks of the generated default knee: ligament, tendon, horn and muscle lines (mm).

Private helper of :mod:`kneeexu.anatomy.default_knee`. Every landmark joins two points in the
knee frame at the imaging pose, each on a named body. Bone attachments are found by marching
from a point outside the bone along a direction until the bone's implicit surface is met, so
they lie on the bone surface wherever the shape constants change; the placement (which side of
the epicondyle, which wall of the notch) encodes the anatomy described in the source thesis,
Appendix 1, and the references in the table of :mod:`kneeexu.anatomy.default_knee`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import default_knee_parts as P
from . import default_knee_shapes as S

# March directions for snapping onto a bone surface.
PX, MX, MY, PZ, MZ = (1, 0, 0), (-1, 0, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)


@dataclass(frozen=True, eq=False)
class Landmark:
    """A pair of points in mm, knee frame at the imaging pose; each on a body.

    ``kind``: ligament, tendon, horn, muscle_line or axis. For a ligament, point1 is the origin
    and point2 the insertion; for an axis, two points on the line.
    """

    name: str
    kind: str
    body1: str
    point1: np.ndarray
    body2: str
    point2: np.ndarray

    @property
    def length(self) -> float:
        """Distance between the two points at the imaging pose, mm."""
        return float(np.linalg.norm(self.point2 - self.point1))


def snap(fn, start, direction, max_travel: float = 60.0) -> np.ndarray:
    """First point (mm) where the ray from ``start`` along ``direction`` enters ``fn < 0``."""
    start = np.asarray(start, dtype=float)
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    if fn(start[None])[0] < 0:
        raise ValueError(f"snap: start point {start} is inside the solid")
    t = np.arange(0.0, max_travel, 0.25)
    inside = fn(start + t[:, None] * d) < 0
    if not inside.any():
        raise ValueError(f"snap: no surface within {max_travel} mm of {start} along {d}")
    k = int(inside.argmax())
    lo, hi = t[k - 1], t[k]
    for _ in range(4):  # each pass shrinks the bracket 64-fold: 0.25 mm -> 1.5e-8 mm
        ts = np.linspace(lo, hi, 65)
        inside = fn(start + ts[:, None] * d) < 0
        j = int(inside.argmax())
        lo, hi = ts[j - 1], ts[j]
    return start + 0.5 * (lo + hi) * d


def femur(start, direction):
    return snap(S.femur_bone_fn, start, direction)


def tibia(start, direction):
    return snap(S.tibia_bone_fn, start, direction)


# Patellar attachments as square-grid coordinates of the bone (see patella_points).
PATELLA_SITES = {
    "MPFL_1": (0.7, -1.0, 0.5), "MPFL_2": (0.35, -1.0, 0.5), "MPFL_3": (0.0, -1.0, 0.5),
    "LPFL_1": (0.5, 1.0, 0.5), "LPFL_2": (0.15, 1.0, 0.5), "LPFL_3": (-0.2, 1.0, 0.5),
    "PT_M": (-0.7, -0.35, 1.0), "PT_C": (-0.7, 0.0, 1.0), "PT_L": (-0.7, 0.35, 1.0),
    "quad_RF": (1.0, 0.0, 0.8), "quad_VI": (1.0, 0.0, 0.3),
    "quad_VM": (1.0, -0.6, 0.5), "quad_VL": (1.0, 0.6, 0.5),
}


def patella_points(sites: dict) -> dict:
    """Points on the patella bone (mm) for ``{name: (u, v, depth)}`` in one evaluation.

    ``u``: apex -1 .. base +1, ``v``: medial -1 .. lateral +1 (square grid coordinates of the
    bone mesh), ``depth``: 0 on the cartilage bed .. 1 on the anterior face. With ``|u|`` or
    ``|v|`` equal to 1 the point lies on the rim, which is meshed as a wall.
    """
    names = list(sites)
    u, v, depth = (np.array([sites[n][k] for n in names]) for k in range(3))
    a = u * np.sqrt(1.0 - 0.5 * v * v)
    b = v * np.sqrt(1.0 - 0.5 * u * u)
    back, front = P.patella_bone_at(a, b)
    pts = (1.0 - depth)[:, None] * back + depth[:, None] * front
    return dict(zip(names, pts))


def _line(name, kind, b1, p1, b2, p2):
    return Landmark(name, kind, b1, np.asarray(p1, float), b2, np.asarray(p2, float))


def _cruciates():
    # Femoral sites on the notch walls (lateral wall: ACL, medial wall: PCL), reached from the
    # notch's midplane, under its roof and 2-8 mm from the flexion axis (see _NOTCH_POLY), as on
    # the Lenhart MRI knee: ACL_AM closest (the near-isometric fibres, Hefzy 1989; AM
    # 37 -> 35 mm at 90 deg, PL 28 -> 21 mm, Kato 2012), PL distal-posterior of it; PCL_AL
    # anterior-proximal (high and shallow), PCL_PM distal of it. Tibial sites from above (ACL,
    # in front of the spine) or behind (PCL).
    y = S.AXIS_Y
    return [
        _line("ACL_AM", "ligament", "femur", femur((-2.0, y + 1.0, 0.0), PZ),
              "tibia", tibia((12.0, 10.0, -2.0), MY)),
        _line("ACL_PL", "ligament", "femur", femur((-5.0, y - 4.0, 0.0), PZ),
              "tibia", tibia((7.0, 10.0, 3.0), MY)),
        _line("PCL_AL", "ligament", "femur", femur((2.0, y - 3.0, 0.0), MZ),
              "tibia", tibia((-40.0, -11.0, -1.0), PX)),
        _line("PCL_PM", "ligament", "femur", femur((1.0, y - 7.0, 0.0), MZ),
              "tibia", tibia((-40.0, -13.0, -4.0), PX)),
    ]


def _collaterals():
    # Femoral sites around the epicondyles (LCL 1.4 mm proximal / 3.1 mm posterior of the lateral
    # epicondyle, sMCL 3.2 / 4.8 mm of the medial one, LaPrade 2003/2007), spread into bundles:
    # anterior fibres anterior-distal, posterior fibres posterior-proximal of the flexion axis,
    # which is why the posterior fibres slacken in flexion.
    y = S.AXIS_Y
    return [
        _line("LCL_A", "ligament", "femur", femur((1.0, y + 1.5, 60.0), MZ),
              "tibia", tibia((-9.0, -27.0, 60.0), MZ)),
        _line("LCL_I", "ligament", "femur", femur((-2.0, y + 2.0, 60.0), MZ),
              "tibia", tibia((-12.0, -28.5, 60.0), MZ)),
        _line("LCL_P", "ligament", "femur", femur((-5.0, y + 3.5, 60.0), MZ),
              "tibia", tibia((-15.0, -27.0, 60.0), MZ)),
        _line("sMCL_A", "ligament", "femur", femur((2.0, y, -60.0), PZ),
              "tibia", tibia((9.0, -60.0, -60.0), PZ)),
        _line("sMCL_I", "ligament", "femur", femur((-1.0, y + 1.5, -60.0), PZ),
              "tibia", tibia((4.0, -62.0, -60.0), PZ)),
        _line("sMCL_P", "ligament", "femur", femur((-4.0, y + 3.0, -60.0), PZ),
              "tibia", tibia((-3.0, -58.0, -60.0), PZ)),
        # dMCL_A just distal of the epicondyle (the flexion axis): 4 mm lower and 2 mm more
        # anterior it lengthened 23 % by 90 deg and pulled 225 N, closing the medial and
        # lifting off the lateral compartment (lateral contact 0 N from 60 deg on).
        _line("dMCL_A", "ligament", "femur", femur((0.0, y - 1.0, -60.0), PZ),
              "tibia", tibia((3.0, -14.0, -60.0), PZ)),
        _line("dMCL_P", "ligament", "femur", femur((-5.0, y + 1.0, -60.0), PZ),
              "tibia", tibia((-8.0, -13.0, -60.0), PZ)),
    ]


def _patellofemoral(pat: dict):
    # MPFL: femur between the medial epicondyle and the adductor tubercle (thesis: 10.6 mm distal
    # to the tubercle) -> upper two thirds of the medial patellar border. LPFL likewise laterally.
    y = S.AXIS_Y
    return [
        _line("MPFL_1", "ligament", "femur", femur((-5.0, y + 13.0, -60.0), PZ),
              "patella", pat["MPFL_1"]),
        _line("MPFL_2", "ligament", "femur", femur((-5.0, y + 10.5, -60.0), PZ),
              "patella", pat["MPFL_2"]),
        _line("MPFL_3", "ligament", "femur", femur((-4.5, y + 8.0, -60.0), PZ),
              "patella", pat["MPFL_3"]),
        _line("LPFL_1", "ligament", "femur", femur((3.0, y + 6.0, 60.0), MZ),
              "patella", pat["LPFL_1"]),
        _line("LPFL_2", "ligament", "femur", femur((4.0, y + 3.0, 60.0), MZ),
              "patella", pat["LPFL_2"]),
        _line("LPFL_3", "ligament", "femur", femur((4.0, y, 60.0), MZ),
              "patella", pat["LPFL_3"]),
    ]


def _patellar_tendon(pat: dict):
    zt = S.TUBEROSITY[0][2]
    return [
        _line(f"PT_{tag}", "tendon", "patella", pat[f"PT_{tag}"],
              "tibia", tibia((60.0, -28.0, zt + dz), MX))
        for tag, dz in (("M", -4.0), ("C", 0.0), ("L", 4.0))
    ]


def _menisci(horns: dict):
    m, lat = horns["medial"], horns["lateral"]
    return [
        # Horn ends -> tibial intercondylar area (Kohn & Moreno 1995, as described in the thesis).
        _line("horn_MA", "horn", "meniscus_medial", m["anterior_horn"],
              "tibia", tibia((22.0, 10.0, -7.0), MY)),
        _line("horn_MP", "horn", "meniscus_medial", m["posterior_horn"],
              "tibia", tibia((-13.0, 10.0, -11.0), MY)),
        _line("horn_LA", "horn", "meniscus_lateral", lat["anterior_horn"],
              "tibia", tibia((15.0, 10.0, 6.0), MY)),
        _line("horn_LP", "horn", "meniscus_lateral", lat["posterior_horn"],
              "tibia", tibia((-7.0, 10.0, 8.0), MY)),
        _line("AIML", "ligament", "meniscus_medial", m["transverse"],
              "meniscus_lateral", lat["transverse"]),
    ]


def _quadriceps(pat: dict):
    # Insertions on the patellar base; the femoral points give each head's line of action
    # (frontal-plane angles to the shaft about 15-18 deg for VM and VL). Only VI's point is on the
    # femur surface; the others lie in front of it, where the muscle bellies run.
    base = {head: pat[f"quad_{head}"] for head in ("RF", "VI", "VM", "VL")}
    shaft_z = np.tan(np.radians(5.0)) * (100.0 - 45.0)
    vi_origin = femur((60.0, 100.0, shaft_z), MX)

    def along(p, direction, length=50.0):
        d = np.asarray(direction, float)
        return p + length * d / np.linalg.norm(d)

    return [
        _line("quad_RF", "muscle_line", "femur", along(base["RF"], (-0.15, 1.0, 0.09)),
              "patella", base["RF"]),
        _line("quad_VM", "muscle_line", "femur", along(base["VM"], (-0.25, 1.0, -0.30)),
              "patella", base["VM"]),
        _line("quad_VL", "muscle_line", "femur", along(base["VL"], (-0.25, 1.0, 0.33)),
              "patella", base["VL"]),
        _line("quad_VI", "muscle_line", "femur", vi_origin, "patella", base["VI"]),
    ]


def flexion_axis():
    """The transepicondylar axis: the flexion-axis line where it leaves the femur (mm)."""
    return (femur((0.0, S.AXIS_Y, -60.0), PZ), femur((0.0, S.AXIS_Y, 60.0), MZ))


def trochlear_axis():
    """Axis (mm) of the circle best fitting the trochlear groove's sagittal profile.

    The patella slides along the groove about this axis; tests use it to flex the patella.
    """
    alpha = np.linspace(-30.0, 30.0, 25)
    r = S.ray_radius(S.femur_articular_fn, np.full_like(alpha, S.GROOVE_Z), alpha)
    a = np.radians(alpha)
    x, y = r * np.cos(a), S.AXIS_Y + r * np.sin(a)
    # Algebraic circle fit: x² + y² + D x + E y + F = 0.
    m = np.column_stack([x, y, np.ones_like(x)])
    d, e, _ = np.linalg.lstsq(m, -(x * x + y * y), rcond=None)[0]
    centre = np.array([-d / 2.0, -e / 2.0])
    hw = S.CONDYLE_WIDTH / 2.0
    return (np.array([centre[0], centre[1], -hw]), np.array([centre[0], centre[1], hw]))


def _axes():
    fa, ta = flexion_axis(), trochlear_axis()
    out = [_line("flexion_axis", "axis", "femur", fa[0], "femur", fa[1]),
           _line("trochlear_axis", "axis", "femur", ta[0], "femur", ta[1])]
    for side in ("medial", "lateral"):
        c = P.meniscus_centre(side)
        out.append(_line(f"meniscus_{side}_axis", "axis", f"meniscus_{side}", c,
                         f"meniscus_{side}", c + np.array([0.0, 10.0, 0.0])))
    return out


def landmarks(meniscus_points: dict) -> list[Landmark]:
    """All landmarks of the default knee, in a fixed order.

    ``meniscus_points`` maps "medial"/"lateral" to the named points returned with each meniscus
    mesh by :func:`default_knee_parts.meniscus`.
    """
    pat = patella_points(PATELLA_SITES)
    return (_cruciates() + _collaterals() + _patellofemoral(pat) + _patellar_tendon(pat)
            + _menisci(meniscus_points) + _quadriceps(pat) + _axes())
