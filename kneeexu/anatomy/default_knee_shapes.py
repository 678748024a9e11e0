"""Analytic shape of the generated default knee: dimensions and implicit functions (mm).

Private helper of :mod:`kneeexu.anatomy.default_knee` (the dimension table with sources is in
that module's docstring). Knee frame at the imaging pose (full extension), OpenSim axes: x
anterior, y superior, z lateral (right knee). The origin lies in the joint-line plane y = 0
(the plane touching the lowest points of both femoral condyles' cartilage), directly below the
midpoint of the flexion axis, which is the line x = 0, y = ``AXIS_Y`` parallel to z through both
epicondyles (the transepicondylar axis) and the centres of both posterior condylar circles.

Implicit functions are negative inside, roughly signed distances in mm. Angles ``alpha`` are
polar angles about the flexion axis in the sagittal plane, in degrees: 0 anterior, -90 distal,
-180 posterior, and values above +90 are wrapped to below -180 so the articular surface is one
continuous interval from the posterior condyle tops (about -215) to the trochlea (about +30).
"""

from __future__ import annotations

import numpy as np

from .default_knee_mesh import (arc, ellipse_sdf, ellipsoid_sdf, polygon_sdf, smax, smin,
                                smoothstep)

# ----------------------------------------------------------------------------- dimensions (mm)

CONDYLE_WIDTH = 74.2          # femoral cartilage medial-lateral extent (source subject)
AXIS_Y = 21.0                 # flexion axis height above the joint line
NOTCH_HALF_WIDTH = 10.0       # intercondylar notch: cartilage edge |z| and bone wall
NOTCH_FRONT_ALPHA = -62.0     # anterior end of the notch (polar angle about the axis)
T_FEMORAL = 2.0               # femoral cartilage thickness
T_TIBIAL = 3.0                # tibial cartilage thickness
T_PATELLAR = 3.5              # patellar cartilage thickness
TF_GAP = 0.1                  # femoral-tibial cartilage gap at the contact points (extension)
PF_GAP = 0.1                  # patellofemoral gap on the contact line (extension)
MENISCUS_GAP = 0.15           # clearance of the menisci to both cartilages (extension)

MEDIAL_ZC = -(NOTCH_HALF_WIDTH + CONDYLE_WIDTH / 2.0) / 2.0  # condyle centre lines
LATERAL_ZC = -MEDIAL_ZC
# Coronal radii of the condyles' articular surfaces.
CORONAL_R = {"medial": 25.0, "lateral": 22.0}
# Trochlear groove: position, depth, half-width; lateral facet higher than the medial one.
GROOVE_Z, GROOVE_DEPTH, GROOVE_HALF_WIDTH, MEDIAL_FACET_DROP = 2.0, 5.5, 17.0, 1.5

# Tibial plateau cartilage compartments: ellipse centre (x, z), semi-axes (x, z).
TIBIAL_COMPARTMENT = {"medial": ((0.5, -21.0), (22.5, 14.0)),
                      "lateral": ((0.0, 21.0), (20.0, 14.0))}
# Sagittal and coronal radii of the tibial cartilage surfaces (positive: concave dish,
# negative: convex), about each compartment's femoral contact point.
TIBIAL_RADII = {"medial": (100.0, 60.0), "lateral": (-110.0, 90.0)}


class Condyle:
    """Sagittal profile of one condyle's articular surface (mm): two tangent circular arcs.

    The posterior (flexion) arc of radius ``r_post`` is centred on the flexion axis; the distal
    (extension) arc of radius ``r_dist`` touches the joint line y = 0 and is internally tangent to
    it. Above the articular arcs the outline follows the anterior and posterior cortex of the
    metaphysis up to the cut of the distal femur.
    """

    def __init__(self, r_post: float, r_dist: float):
        self.r_post, self.r_dist = r_post, r_dist
        dy = (r_dist - AXIS_Y) / (r_dist - r_post)
        d = np.array([np.sqrt(1.0 - dy * dy), dy])
        self.centre_dist = np.array([0.0, AXIS_Y]) + (r_dist - r_post) * d
        self.alpha_t = float(np.degrees(np.arctan2(-d[1], -d[0])))  # arc tangency, deg
        self.contact_x = float(self.centre_dist[0])
        self.outline = self._outline()

    def _outline(self) -> np.ndarray:
        axis = (0.0, AXIS_Y)
        distal = arc(self.centre_dist, self.r_dist, 35.0, self.alpha_t)
        posterior = arc(axis, self.r_post, self.alpha_t, -235.0)[1:]
        return np.vstack([[[17.0, 125.0], [22.0, 85.0]], distal, posterior,
                          [[-15.0, 60.0], [-14.0, 125.0]]])


CONDYLES = {"medial": Condyle(20.0, 35.0), "lateral": Condyle(18.0, 33.0)}
CONTACT = {side: np.array([CONDYLES[side].contact_x, 0.0, zc])
           for side, zc in (("medial", MEDIAL_ZC), ("lateral", LATERAL_ZC))}


# ----------------------------------------------------------------------------- femur


def polar_alpha(x, y):
    """Polar angle (deg) about the flexion axis, wrapped into (-270, 90]."""
    a = np.degrees(np.arctan2(np.asarray(y) - AXIS_Y, np.asarray(x)))
    return np.where(a > 90.0, a - 360.0, a)


def circular_drop(d, r: float):
    """Sag (mm) of a circle of radius ``r`` at lateral distance ``d``, continued linearly."""
    d = np.abs(np.asarray(d, dtype=float))
    d0 = 0.9 * r
    inside = r - np.sqrt(np.maximum(r * r - np.minimum(d, d0) ** 2, 0.0))
    slope = d0 / np.sqrt(r * r - d0 * d0)
    return inside + slope * np.maximum(d - d0, 0.0)


def _eased(d, d0: float, w: float):
    """``d`` below ``d0``, then flattening quadratically to the constant ``d0 + w/2``."""
    e = np.clip(d - d0, 0.0, w)
    return np.minimum(d, d0) + e - e * e / (2.0 * w)


def condyle_drop(z):
    """Coronal rounding of the condyles (mm): zero on each condyle's centre line.

    Towards the notch the drop levels off, so the anterior articular surface between the
    condyles (where the trochlea begins) stays smooth; the notch itself is carved separately.
    """
    z = np.asarray(z, dtype=float)
    inner_d0 = abs(MEDIAL_ZC) - NOTCH_HALF_WIDTH - 3.0
    out = np.zeros_like(z)
    for side, zc, sign in (("medial", MEDIAL_ZC, -1.0), ("lateral", LATERAL_ZC, 1.0)):
        d = (z - zc) * sign  # >0 outward (away from the notch)
        d_eff = np.where(d >= 0.0, d, _eased(-d, inner_d0, 6.0))
        w = smoothstep(-4.0, 4.0, z * sign)
        out += w * circular_drop(d_eff, CORONAL_R[side])
    return out


def trochlear_drop(z):
    """Trochlear groove and facet shape (mm): depth below the lateral facet's crest."""
    z = np.asarray(z, dtype=float)
    u = np.clip((z - GROOVE_Z) / GROOVE_HALF_WIDTH, -1.0, 1.0)
    groove = GROOVE_DEPTH * np.cos(0.5 * np.pi * u) ** 2
    medial = MEDIAL_FACET_DROP * smoothstep(GROOVE_Z, GROOVE_Z - 25.0, z)
    roll = np.maximum(np.abs(z - GROOVE_Z) - 24.0, 0.0) ** 2 / 30.0
    return groove + medial + roll


def articular_drop(z, alpha):
    """Inward offset (mm) of the sagittal profile: condyle rounding, then the trochlea."""
    s = smoothstep(-75.0, -35.0, alpha)
    fade_top = 1.0 - smoothstep(45.0, 70.0, alpha)
    fade_post = smoothstep(-250.0, -225.0, alpha)
    return fade_post * (1.0 - s) * condyle_drop(z) + s * fade_top * trochlear_drop(z)


def femur_articular_fn(p: np.ndarray) -> np.ndarray:
    """Implicit of the femoral cartilage's outer (articular) surface, without notch or sides."""
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    xy = np.column_stack([x, y])
    w = smoothstep(-12.0, 12.0, z)
    sdf = ((1.0 - w) * polygon_sdf(xy, CONDYLES["medial"].outline)
           + w * polygon_sdf(xy, CONDYLES["lateral"].outline))
    return sdf + articular_drop(z, polar_alpha(x, y))


_NOTCH_POLY = np.array([
    [np.cos(np.radians(NOTCH_FRONT_ALPHA)) * 17.0, AXIS_Y + np.sin(np.radians(NOTCH_FRONT_ALPHA)) * 17.0],
    [np.cos(np.radians(NOTCH_FRONT_ALPHA)) * 50.0, AXIS_Y + np.sin(np.radians(NOTCH_FRONT_ALPHA)) * 50.0],
    [-45.0, -30.0], [-45.0, 32.0], [-13.0, 31.0]])


def femur_bone_fn(p: np.ndarray) -> np.ndarray:
    """Implicit of the distal femur bone: articular core minus cartilage, sides, notch, cut."""
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    f = femur_articular_fn(p) + T_FEMORAL
    half_width = 38.0 - 24.0 * smoothstep(45.0, 90.0, y)
    shaft_z = np.tan(np.radians(5.0)) * (y - 45.0) * smoothstep(35.0, 60.0, y)
    f = smax(f, np.abs(z - shaft_z) - half_width, 3.0)
    f = smin(f, ellipsoid_sdf(p, (0.0, AXIS_Y + 1.0, -34.0), (9.0, 10.0, 6.0)), 3.0)
    f = smin(f, ellipsoid_sdf(p, (0.0, AXIS_Y + 1.0, 33.5), (8.0, 9.0, 6.0)), 3.0)
    notch = np.maximum(polygon_sdf(np.column_stack([x, y]), _NOTCH_POLY),
                       np.abs(z) - NOTCH_HALF_WIDTH)
    f = smax(f, -notch, 1.5)
    return smax(f, y - 120.0, 2.0)


FEMUR_BOX = ((-30.0, -6.0, -46.0), (50.0, 124.0, 48.0))


def ray_radius(fn, z, alpha, level: float = 0.0, r_min: float = 1.0, r_max: float = 75.0,
               step: float = 1.0):
    """Outermost radius (mm) where ``fn == level`` on rays from the flexion axis.

    Rays lie in the sagittal plane at height ``z`` with polar angle ``alpha`` (deg); both are
    arrays of one shape. Coarse march from outside, then bisection to 1e-6 mm.
    """
    z, alpha = np.broadcast_arrays(np.asarray(z, float), np.asarray(alpha, float))
    shape = z.shape
    z, a = z.ravel(), np.radians(alpha.ravel())
    c, s = np.cos(a), np.sin(a)

    def f(r):
        return fn(np.column_stack([r * c, AXIS_Y + r * s, z])) - level

    radii = np.arange(r_max, r_min - 1e-9, -step)
    hi = np.full(z.shape, np.nan)
    prev_r = np.full(z.shape, r_max)
    for r in radii:  # outside -> inside: first sample inside brackets the outermost crossing
        inside = f(np.full(z.shape, r)) < 0
        new = inside & np.isnan(hi)
        hi[new] = prev_r[new]
        prev_r[:] = r
    if np.any(np.isnan(hi)):
        raise ValueError("ray_radius: a ray does not meet the surface")
    lo = hi - step
    for _ in range(28):
        mid = 0.5 * (lo + hi)
        inside = f(mid) < 0
        lo = np.where(inside, mid, lo)
        hi = np.where(inside, hi, mid)
    return (0.5 * (lo + hi)).reshape(shape)


def femur_bottom_y(x, z, y_lo: float = -2.0, y_hi: float = 40.0) -> np.ndarray:
    """Height (mm) of the femoral articular surface above the points (x, z), +inf if none."""
    x, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float))
    shape = x.shape
    x, z = x.ravel(), z.ravel()

    def f(y):
        return femur_articular_fn(np.column_stack([x, y, z]))

    hi = np.full(x.shape, np.nan)
    for y0 in np.arange(y_lo, y_hi + 1e-9, 0.5):  # bottom -> top: first sample inside the femur
        inside = f(np.full(x.shape, y0)) < 0
        hi[inside & np.isnan(hi)] = y0
    found = ~np.isnan(hi)
    hi = np.where(found, hi, y_lo)
    lo = hi - 0.5
    for _ in range(28):
        mid = 0.5 * (lo + hi)
        inside = f(mid) < 0
        hi = np.where(inside, mid, hi)
        lo = np.where(inside, lo, mid)
    return np.where(found, 0.5 * (lo + hi), np.inf).reshape(shape)


# ----------------------------------------------------------------------------- tibia


def tibial_cartilage_top(x, z, side: str):
    """Height (mm) of a tibial cartilage's articular surface at (x, z)."""
    cx, _, cz = CONTACT[side]
    r_sag, r_cor = TIBIAL_RADII[side]
    return -TF_GAP + (np.asarray(x) - cx) ** 2 / (2.0 * r_sag) + (np.asarray(z) - cz) ** 2 / (2.0 * r_cor)


def _compartment_q(x, z, side: str, grow: float = 0.0):
    (cx, cz), (ax, az) = TIBIAL_COMPARTMENT[side]
    return np.sqrt(((x - cx) / (ax + grow)) ** 2 + ((z - cz) / (az + grow)) ** 2)


def tibia_top_y(x, z):
    """Height (mm) of the proximal tibia's bone surface: cartilage beds, eminence, rim."""
    # Beyond the cartilage beds the bone falls away gently to the plateau rim.
    hm = tibial_cartilage_top(x, z, "medial") - T_TIBIAL - 3.0 * smoothstep(1.0, 1.6, _compartment_q(x, z, "medial"))
    hl = tibial_cartilage_top(x, z, "lateral") - T_TIBIAL - 3.0 * smoothstep(1.0, 1.6, _compartment_q(x, z, "lateral"))
    wm = 1.0 - smoothstep(-9.0, -4.0, z)
    wl = smoothstep(4.0, 9.0, z)
    eminence = (7.0 * np.exp(-((x - 1.0) / 6.0) ** 2 - ((z + 4.5) / 2.5) ** 2)
                + 6.0 * np.exp(-((x + 1.0) / 6.0) ** 2 - ((z - 4.0) / 2.5) ** 2))
    return wm * hm + wl * hl + (1.0 - wm - wl) * -4.0 + eminence


def plateau_outline_sdf(x, z):
    """Signed distance (mm) to the tibial plateau outline in the transverse plane."""
    f = ellipse_sdf(x, z, 0.5, -21.0, 23.5, 14.5)
    f = smin(f, ellipse_sdf(x, z, 0.0, 21.0, 21.0, 14.5), 6.0)
    return smin(f, ellipse_sdf(x, z, 3.0, 0.0, 20.0, 14.0), 6.0)


def _capsule_sdf(p, a, b, r):
    a, b = np.asarray(a, float), np.asarray(b, float)
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1) - r


FIBULA_HEAD = ((-13.0, -28.0, 33.0), 10.0)


def tibia_bone_fn(p: np.ndarray) -> np.ndarray:
    """Implicit of the proximal tibia with tuberosity and the fibular head (fixed to it)."""
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    s = smoothstep(-8.0, -55.0, y)
    section = (1.0 - s) * plateau_outline_sdf(x, z) + s * ellipse_sdf(x, z, 2.0, 0.0, 14.0, 13.0)
    f = smax(section, y - tibia_top_y(x, z), 2.5)
    f = smin(f, ellipsoid_sdf(p, (22.0, -27.0, 12.0), (8.0, 12.0, 9.0)), 5.0)
    centre, radius = FIBULA_HEAD
    f = smin(f, ellipsoid_sdf(p, centre, (radius, radius, radius)), 5.0)
    f = smin(f, _capsule_sdf(p, (-13.0, -30.0, 34.0), (-15.0, -80.0, 37.0), 7.0), 3.0)
    return smax(f, -(y + 100.0), 2.0)


TIBIA_BOX = ((-32.0, -104.0, -40.0), (38.0, 10.0, 50.0))
