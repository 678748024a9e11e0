"""The meshes of the generated default knee, built from :mod:`.default_knee_shapes` (mm).

Private helper of :mod:`kneeexu.anatomy.default_knee`. Each builder returns a :class:`Part`:
vertices (mm, knee frame at the imaging pose), triangles and the body it belongs to. Bones are
meshed from their implicit functions; cartilage layers, menisci and the patella are thin sheets
on structured grids closed by :func:`grid_shell`, so their edges follow the intended outlines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import default_knee_shapes as S
from .default_knee_mesh import grid_shell, smoothstep, surface_nets

BONE_SPACING = 2.0  # surface-nets grid spacing of the bones, mm


@dataclass(frozen=True)
class Part:
    """One mesh: ``vertices`` (V, 3) in mm, ``faces`` (F, 3), its ``body`` and ``role``."""

    name: str
    body: str
    role: str
    vertices: np.ndarray
    faces: np.ndarray


def disc_grid(n: int):
    """Square grid (n+1)² mapped onto the unit disc (elliptical grid mapping), as (a, b)."""
    t = np.linspace(-1.0, 1.0, n + 1)
    u, v = np.meshgrid(t, t, indexing="ij")
    return u * np.sqrt(1.0 - 0.5 * v * v), v * np.sqrt(1.0 - 0.5 * u * u)


def _radial_points(r, alpha_deg, z):
    a = np.radians(alpha_deg)
    return np.stack([r * np.cos(a), S.AXIS_Y + r * np.sin(a), z], axis=-1)


# ----------------------------------------------------------------------------- bones


def femur_bone() -> Part:
    v, f = surface_nets(S.femur_bone_fn, *S.FEMUR_BOX, BONE_SPACING)
    return Part("femur_bone", "femur", "bone", v, f)


def tibia_bone() -> Part:
    v, f = surface_nets(S.tibia_bone_fn, *S.TIBIA_BOX, BONE_SPACING)
    return Part("tibia_bone", "tibia", "bone", v, f)


# ----------------------------------------------------------------------------- femoral cartilage

_FC_ROWS = (34, 30)          # polar-angle rows: posterior condyles -> notch front -> trochlea
_FC_COLS = (14, 10, 14)      # medial condyle / notch / lateral condyle columns
FC_ALPHA_POSTERIOR = -230.0  # posterior end of the condylar cartilage, deg (140° behind distal:
# the tibial plateau reaches about 130° there at 120° flexion)


def _fc_alpha_top(z):
    """Proximal end (deg) of the trochlear cartilage: a border convex proximally, higher on the
    lateral facet, 11-17 mm above the patellar cartilage at extension (y about 57-68 mm), so the
    patella articulates with the proximal trochlea near full extension."""
    z = np.asarray(z, dtype=float)
    return 55.0 + 7.0 * smoothstep(-20.0, 25.0, z) - 4.0 * ((z - 3.0) / 28.0) ** 2


FC_RIM_TAPER = 15.0     # the trochlear cartilage thins over this many degrees below its top
FC_NOTCH_TAPER = 20.0   # ... and over this many degrees above the front of the notch
FC_RIM_THICKNESS = 0.5  # cartilage thickness at those borders, mm
FC_R_MAX = 71.0         # ray search radius for the extended trochlea, mm (r_min + k * 1.5)


def _fc_thickness(z, alpha):
    """Femoral cartilage thickness (mm): ``T_FEMORAL``, thinning smoothly towards the proximal
    border of the trochlea and towards the front of the intercondylar notch, where the patella's
    central ridge passes in deep flexion."""
    top = _fc_alpha_top(z)
    front = S.NOTCH_FRONT_ALPHA
    # Fully thinned at the notch front, fading proximally, along the notch walls (posteriorly)
    # and medial-laterally beyond the walls.
    along = np.where(alpha >= front, smoothstep(front + FC_NOTCH_TAPER, front, alpha),
                     smoothstep(front - 15.0, front, alpha))
    notch = along * (1.0 - smoothstep(S.NOTCH_HALF_WIDTH, S.NOTCH_HALF_WIDTH + 5.0, np.abs(z)))
    thin = np.maximum(smoothstep(top - FC_RIM_TAPER, top, alpha), notch)
    return S.T_FEMORAL - (S.T_FEMORAL - FC_RIM_THICKNESS) * thin


def _fc_edges(alpha):
    """Medial and lateral cartilage edges (z, mm): full condyle width distally, narrower trochlea."""
    half = S.CONDYLE_WIDTH / 2.0
    # The proximal trochlea narrows with the femoral shaft above it.
    medial = -half + 12.1 * smoothstep(-55.0, -15.0, alpha) + 2.0 * smoothstep(30.0, 60.0, alpha)
    lateral = half - 5.1 * smoothstep(-45.0, -10.0, alpha) - 4.0 * smoothstep(30.0, 60.0, alpha)
    return medial, lateral


def femoral_cartilage_grid():
    """(z mm, alpha deg) node grids and the cell mask of the femoral cartilage sheet.

    Columns split at the notch walls and rows at the notch front, and the edge columns follow
    the cartilage outline, so every edge of the sheet runs along grid lines (no staircase).
    """
    n1, n2, n3 = _FC_COLS
    m1, m2 = _FC_ROWS
    u = np.linspace(0.0, 1.0, n1 + n2 + n3 + 1)
    z_nominal = -S.CONDYLE_WIDTH / 2.0 + S.CONDYLE_WIDTH * u
    v1 = np.linspace(0.0, 1.0, m1 + 1)
    v2 = np.linspace(0.0, 1.0, m2 + 1)[1:]
    top = _fc_alpha_top(z_nominal)[:, None]
    condylar = FC_ALPHA_POSTERIOR + (S.NOTCH_FRONT_ALPHA - FC_ALPHA_POSTERIOR) * v1
    alpha = np.concatenate([np.broadcast_to(condylar, (len(u), m1 + 1)),
                            S.NOTCH_FRONT_ALPHA + (top - S.NOTCH_FRONT_ALPHA) * v2[None, :]], axis=1)
    z_med, z_lat = _fc_edges(alpha)
    w = S.NOTCH_HALF_WIDTH
    k = np.arange(len(u))[:, None].astype(float)
    z = np.where(k <= n1, z_med + (-w - z_med) * k / n1,
                 np.where(k <= n1 + n2, -w + 2.0 * w * (k - n1) / n2,
                          w + (z_lat - w) * (k - n1 - n2) / n3))
    mask = np.ones((len(u) - 1, alpha.shape[1] - 1), dtype=bool)
    mask[n1:n1 + n2, :m1] = False  # the intercondylar notch carries no cartilage
    return z, alpha, mask


def femoral_cartilage() -> Part:
    z, alpha, mask = femoral_cartilage_grid()
    # The outer surface is the articular surface except near the proximal border, where it
    # descends towards the bone (which lies T_FEMORAL below it everywhere).
    level = _fc_thickness(z, alpha) - S.T_FEMORAL
    r_out = S.ray_radius(S.femur_articular_fn, z, alpha, level=level, r_max=FC_R_MAX)
    r_in = S.ray_radius(S.femur_articular_fn, z, alpha, level=-S.T_FEMORAL, r_max=FC_R_MAX)
    v, f = grid_shell(_radial_points(r_out, alpha, z), _radial_points(r_in, alpha, z), mask)
    return Part("femur_cartilage", "femur", "cartilage", v, f)


# ----------------------------------------------------------------------------- tibial cartilage


def tibial_cartilage(side: str, n: int = 24) -> Part:
    (cx, cz), (ax, az) = S.TIBIAL_COMPARTMENT[side]
    a, b = disc_grid(n)
    x, z = cx + ax * a, cz + az * b
    top = S.tibial_cartilage_top(x, z, side)
    outer = np.stack([x, top, z], axis=-1)
    inner = np.stack([x, top - S.T_TIBIAL, z], axis=-1)
    v, f = grid_shell(outer, inner)
    return Part(f"tibia_cartilage_{side}", "tibia", "cartilage", v, f)


# ----------------------------------------------------------------------------- patella

PATELLA_ALPHA = 22.0     # polar angle of the patellar cartilage centre at extension, deg
PATELLA_Z = 3.0          # medial-lateral centre of the patella, mm
PATELLA_RADIUS = 44.0    # nominal radius converting arc length to polar angle, mm
PF_CONTACT_ALPHA = 14.0  # the patellofemoral gap is smallest on this line, deg
PF_RELATIVE_R = 150.0    # sagittal radius of the patella relative to the trochlea, mm


def _patella_articular_radius(z, alpha):
    """Radius (mm) of the patellar articular surface: the trochlea's shape plus a gap.

    Medial-laterally the facets copy the trochlear groove exactly (the central ridge fits the
    groove); sagittally the patella is a little flatter, so at extension it touches the trochlea
    along one line across its distal half.
    """
    arc_ = PATELLA_RADIUS * np.radians(alpha - PF_CONTACT_ALPHA)
    gap = S.PF_GAP + arc_ ** 2 / (2.0 * PF_RELATIVE_R)
    return S.ray_radius(S.femur_articular_fn, z, alpha) + gap


def _patella_cartilage_params(n: int):
    a, b = disc_grid(n)
    s = 2.0 + 17.0 * a
    return PATELLA_ALPHA + np.degrees(s / PATELLA_RADIUS), PATELLA_Z + 18.0 * b


def _patella_bone_params(a, b):
    """(alpha deg, z mm) of the patella bone at disc coordinates (a: apex -1 .. base +1, b: medial
    -1 .. lateral +1); the outline narrows towards the apex."""
    s = -3.0 + 24.0 * a
    half_width = 21.0 * (1.0 - 0.3 * smoothstep(0.0, -1.0, a))
    return PATELLA_ALPHA + np.degrees(s / PATELLA_RADIUS), PATELLA_Z + half_width * b


def patella_bone_thickness(a, b):
    """Bone thickness (mm) in front of the cartilage bed: 18 mm centrally, 2.5 mm at the apex and
    sides, and a 10 mm high base where the quadriceps tendon inserts."""
    rim = 2.5 + 8.0 * smoothstep(0.3, 1.0, a)
    return rim + 15.5 * np.maximum(1.0 - (a * a + b * b), 0.0) ** 0.6


def patella_axis() -> np.ndarray:
    """Unit antero-posterior axis of the patella at extension (its thickness direction)."""
    a = np.radians(PATELLA_ALPHA)
    return np.array([np.cos(a), np.sin(a), 0.0])


def patellar_cartilage(n: int = 18) -> Part:
    alpha, z = _patella_cartilage_params(n)
    articular = _radial_points(_patella_articular_radius(z, alpha), alpha, z)
    v, f = grid_shell(articular, articular + S.T_PATELLAR * patella_axis())
    return Part("patella_cartilage", "patella", "cartilage", v, f)


def patella_bone_at(a, b):
    """Posterior and anterior bone surface points (mm) at disc coordinates ``a``, ``b``.

    Thickness is laid off along the fixed patellar axis rather than radially, so the anterior face
    has the same outline as the posterior one.
    """
    alpha, z = _patella_bone_params(np.asarray(a, float), np.asarray(b, float))
    back = _radial_points(_patella_articular_radius(z, alpha), alpha, z) + S.T_PATELLAR * patella_axis()
    return back, back + patella_bone_thickness(a, b)[..., None] * patella_axis()


def patella_bone_surfaces(n: int = 24):
    """Posterior and anterior node grids (mm) of the patella bone."""
    return patella_bone_at(*disc_grid(n))


def patella_bone(n: int = 24) -> Part:
    back, front = patella_bone_surfaces(n)
    v, f = grid_shell(front, back)
    return Part("patella_bone", "patella", "bone", v, f)


# ----------------------------------------------------------------------------- menisci


@dataclass(frozen=True)
class MeniscusSpec:
    """A meniscus as a C-shaped sweep on its tibial compartment (mm, degrees).

    ``half_opening``: half the angle of the C's gap, which faces the tibial spine.
    ``width``: radial width (anterior, posterior); ``height``: peripheral height.
    """

    side: str
    half_opening: float
    width: tuple
    height: float
    inner_height: float = 0.8
    horn_length: float = 25.0  # angular extent of the tapering, inward-curling horns, deg
    horn_curl: float = 0.3     # the horn tips lie this fraction inside the outline
    rows: int = 64


# Arcs of about 215 deg (medial) and 255 deg (lateral) about the meniscus centre, so that 10 deg
# wedges give the source's 19 medial and 25 lateral parts.
MENISCI = {
    "medial": MeniscusSpec("medial", 72.0, (7.5, 12.5), 7.0, rows=52),
    "lateral": MeniscusSpec("lateral", 52.0, (8.5, 8.5), 6.5, horn_curl=0.4, rows=64),
}


def _meniscus_dirs(spec: MeniscusSpec, phi_deg):
    """Unit directions in the transverse plane; phi 0 points at the tibial spine, 90 anterior."""
    toward_spine = 1.0 if spec.side == "medial" else -1.0
    phi = np.radians(phi_deg)
    return np.sin(phi), toward_spine * np.cos(phi)


MENISCUS_INNER_CLEARANCE = 1.3  # femur-tibia clearance at a meniscus's inner edge, mm


def _clearance(x, z, side: str):
    """Vertical space (mm) between the tibial and the femoral articular surfaces at extension."""
    return S.femur_bottom_y(x, z) - S.tibial_cartilage_top(x, z, side)


def meniscus_footprint(spec: MeniscusSpec, cols: int = 5):
    """(x, z) node grids (rows+1, cols+1) in mm, plus the horn taper (0 at the ends, 1 within).

    The outer edge follows the cartilage outline; the inner edge lies where the wedge-shaped space
    between femur and tibia narrows to ``MENISCUS_INNER_CLEARANCE``, but the meniscus is never
    wider than ``spec.width`` (tapered at the horns) nor narrower than 40 % of it.
    """
    (cx, cz), (ax, az) = S.TIBIAL_COMPARTMENT[spec.side]
    ax, az = ax - 0.5, az - 0.5  # just inside the cartilage outline
    phi = np.linspace(spec.half_opening, 360.0 - spec.half_opening, spec.rows + 1)
    dx, dz = _meniscus_dirs(spec, phi)
    end_dist = np.minimum(phi - phi[0], phi[-1] - phi)
    taper = smoothstep(0.0, spec.horn_length, end_dist)
    # The horns curl inwards towards their attachments beside the tibial spine.
    r_out = (1.0 - spec.horn_curl * (1.0 - taper)) / np.sqrt((dx / ax) ** 2 + (dz / az) ** 2)
    w_ant, w_post = spec.width
    width = 0.5 * (w_ant + w_post) + 0.5 * (w_ant - w_post) * np.sin(np.radians(phi))
    width = width * (0.65 + 0.35 * taper)
    steps = np.arange(0.0, width.max() + 0.26, 0.5)
    r = r_out[:, None] - steps[None, :]
    room = _clearance(cx + r * dx[:, None], cz + r * dz[:, None], spec.side)
    too_tight = (room < MENISCUS_INNER_CLEARANCE) | (steps[None, :] > width[:, None])
    first = np.where(too_tight.any(axis=1), too_tight.argmax(axis=1), len(steps) - 1)
    width = np.maximum(steps[np.maximum(first - 1, 0)], 0.4 * width)
    nu = np.linspace(0.0, 1.0, cols + 1)
    r = r_out[:, None] - nu[None, :] * width[:, None]
    return cx + r * dx[:, None], cz + r * dz[:, None], taper, nu


def meniscus(side: str):
    """The meniscus mesh and its named points (horn ends, transverse-ligament points), mm."""
    spec = MENISCI[side]
    x, z, taper, nu = meniscus_footprint(spec)
    bottom = S.tibial_cartilage_top(x, z, side) + S.MENISCUS_GAP
    height = spec.height * (0.45 + 0.55 * taper)[:, None]
    wedge = spec.inner_height + (height - spec.inner_height) * (1.0 - nu[None, :]) ** 1.2
    top = np.minimum(bottom + wedge, S.femur_bottom_y(x, z) - S.MENISCUS_GAP)
    top = np.maximum(top, bottom + 0.35)
    upper = np.stack([x, top, z], axis=-1)
    lower = np.stack([x, bottom, z], axis=-1)
    v, f = grid_shell(upper, lower)
    points = {
        "anterior_horn": 0.5 * (upper[0].mean(axis=0) + lower[0].mean(axis=0)),
        "posterior_horn": 0.5 * (upper[-1].mean(axis=0) + lower[-1].mean(axis=0)),
        "transverse": 0.5 * (upper[4, 0] + lower[4, 0]),
    }
    return Part(f"meniscus_{side}", f"meniscus_{side}", "cartilage", v, f), points


def meniscus_centre(side: str) -> np.ndarray:
    """Centre of the meniscus's C in the plateau plane (mm): compartment centre on the cartilage."""
    (cx, cz), _ = S.TIBIAL_COMPARTMENT[side]
    return np.array([cx, float(S.tibial_cartilage_top(cx, cz, side)), cz])
