"""Compiled (numba) contact kernel: B's surface points against the SDF of A's surface.

Units: mm, N, s, MPa (N/mm²); poses: position [mm] and rotation matrix (body → global);
velocities: linear [mm/s] of the body's reference point, angular [rad/s], both in global.

Per point i (s_i in B's frame): x = p_B + R_B s_i (global), x_A = R_Aᵀ(x − p_A), d = φ(x_A) the
trilinear SDF, G = R_A g its global direction (g: the trilinearly interpolated nodal gradient of
φ, continuous across cells, where ∇φ itself jumps), n = G/|G| the contact normal (out of A,
towards B). Penetration δ = −d where d < 0; its rate δ̇ = −G·v_rel (positive while approaching), with
v_rel = (v_B + ω_B×(x − p_B)) − (v_A + ω_A×(x − p_A)) the velocity of B's material point
relative to A's coincident point; with the unnormalised G this is the exact time derivative of δ.
A point counts only if B's surface faces A there (R_B n_i · n < 0), so a closed B shell does not
touch with its back side; it fades in (δ scaled by a smoothstep) over FACING_BAND. The force on B is +f along n at x, the one on A is −f at the same x, so
action equals reaction about any point.

Modes (the per-point force F ≥ 0; laws as kneeexu.tissues):
  ELEMENT (1): each point is a Hertz contact, F_i = kδ_iⁿ + B(δ_i)δ̇_i.
  ELASTIC_FOUNDATION (2): F_i = A_i·p_i, p_i = K_i·δ_i + c·S(δ_i)·δ̇_i, K_i = M/h_i with
    M = E(1−ν)/((1+ν)(1−2ν)) and h_i the (per-point) layer thickness; S the cubic step over d_max.
  PATCH (0): one Hertz force per region label (Adams style): δ_r = the soft maximum of δ_i over
    the region (softmax-weighted mean, PATCH_SOFTNESS), δ̇_r its rate, F_r = kδ_rⁿ + B(δ_r)δ̇_r along the δ-weighted mean normal,
    applied at the δ-weighted centroid c_r = Σδ_i x_i/Σδ_i. Weighting by δ makes c_r and the
    normal continuous as points enter and leave contact (a count-weighted mean would jump). For
    output, F_r is shared among the region's points in proportion to δ_i along the common
    normal; those point forces sum to F_r and have the same moment as F_r at c_r. Regions are the
    caller's fixed labels (e.g. medial/lateral compartment), not connected components found at
    run time: cheaper, and the number of forces never changes; two separate spots inside one
    label merge into one force at their δ-weighted centroid.

Jacobians (want_jac): 12×12 matrices, rows (F_A, T_A, F_B, T_B) (torques about each body's
reference point), columns (u_A, θ_A, u_B, θ_B): a small global translation of a body and a small
global rotation about its reference point; ``jac_vel`` has columns (v_A, ω_A, v_B, ω_B). They are
the derivatives of what this kernel computes (the direction's derivative gives the rotation of
the normal, and δ̇'s dependence on the pose is included), with two approximations of
O(spacing × curvature): the direction G stands in for ∇φ in element-mode ∂δ and in the patch
centroid/normal sums (the patch depth uses ∇φ itself), and its derivative is symmetrised. Not
differentiable: a point entering or leaving contact, the F ≥ 0 clamp and the grid-cell
boundaries (for ∇φ). Nothing is
neglected because the normal's rotation is not small: 7–30 % of the largest entry in the tests.

How the Jacobians are summed (element and elastic-foundation modes): each column block of a
point's force derivative is a 3×3 matrix of that point times −I, [r]× or a constant, e.g.
∂f/∂u_B = K + (a⊗G)[ω_A]× and ∂f/∂θ_B = −K[ρ]× + a⊗((G×(ω_B−ω_A))×ρ), with ρ = x − p_B,
a = F_δ̇·n, K = (F/|G|)(I − nnᵀ)H_g − n⊗((F/|G|)H_g n + F_δ G) − a⊗(H_g v_rel) and H_g the global
Hessian. The kernel sums 13 such 3×3 products over the points (``_SK``…``_FR``) and forms the
12×12 blocks once per pair; torques about p_A follow from those about p_B through the constant
lever p_B − p_A, and ∂/∂u_A = −∂/∂u_B (a common translation changes nothing). It is the same
derivative as differentiating each point's wrench column by column, regrouped (the tests compare
it with the numpy reference, which works column by column, and with finite differences), at
about a quarter of the time for the benchmarks' 50-point pairs. Patch mode sums the derivatives
of each region's centroid and normal sum the same way (``_PL``…``_PYGR``).

Fixed bodies (``moving_a`` / ``moving_b`` False in :func:`pair_tables`): the rows and columns of
a body that does not move are not computed and stay zero; no coupling uses them (e.g. the
femur's, in every femoral contact).

Calls: :func:`evaluate_pairs` evaluates any number of pairs in one compiled loop, writing into
caller-owned outputs and work buffers (:func:`make_workspace`), so the batched coupling allocates
nothing per residual. It takes whole arrays plus offsets: a non-inlined numba call costs ~15 ns
per array *view* it is passed (reference counting), ~0.8 µs per pair for one call per pair with
sliced arguments. :func:`evaluate_kernel` (one pair, allocating) keeps the original interface.
Element and elastic-foundation modes need no per-point buffer: lookup, force and Jacobian sums
happen in one pass over the points; patch mode keeps its penetrating points for the region pass.
"""

from __future__ import annotations

import numpy as np
from numba import njit

PATCH, ELEMENT, ELASTIC_FOUNDATION = 0, 1, 2
# A point whose normal is within acos(FACING_BAND) ≈ 80° of facing away counts partly (smoothstep
# of −n_b·n_a over [0, FACING_BAND]), fully beyond.
FACING_BAND = 0.17
MODES = {"patch": PATCH, "element": ELEMENT, "elastic_foundation": ELASTIC_FOUNDATION}


@njit(cache=True, fastmath=False, inline="always")
def _trilinear(values, start, nx, ny, nz, o0, o1, o2, inv_h, band, x, y, z):
    """(d, i, j, k, tx, ty, tz, gx, gy, gz) at (x, y, z) of the grid ``values[start:]`` (flat,
    C order, shape (nx, ny, nz), origin o): the trilinear interpolant d, its cell and position
    in it (:func:`_direction` takes them) and its own gradient (patch depth's Jacobian); see sdf.trilinear_numpy (same operations). Outside the grid
    d = band. The direction g is the trilinearly interpolated nodal gradient (continuous; the
    Jacobian also uses it for ∂d/∂x, which differs by O(spacing × curvature)), h its
    symmetrised derivative."""
    fx = (x - o0) * inv_h
    fy = (y - o1) * inv_h
    fz = (z - o2) * inv_h
    if not (fx >= 0.0 and fx <= nx - 1 and fy >= 0.0 and fy <= ny - 1
            and fz >= 0.0 and fz <= nz - 1):
        return band, 0, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    i = min(int(np.floor(fx)), nx - 2)
    j = min(int(np.floor(fy)), ny - 2)
    k = min(int(np.floor(fz)), nz - 2)
    tx, ty, tz = fx - i, fy - j, fz - k
    c000_ = start + (i * ny + j) * nz + k
    c100_ = c000_ + ny * nz
    c000 = np.float64(values[c000_])
    c001 = np.float64(values[c000_ + 1])
    c010 = np.float64(values[c000_ + nz])
    c011 = np.float64(values[c000_ + nz + 1])
    c100 = np.float64(values[c100_])
    c101 = np.float64(values[c100_ + 1])
    c110 = np.float64(values[c100_ + nz])
    c111 = np.float64(values[c100_ + nz + 1])
    e00 = c100 - c000
    e10 = c110 - c010
    e01 = c101 - c001
    e11 = c111 - c011
    c00 = c000 + tx * e00
    c10 = c010 + tx * e10
    c01 = c001 + tx * e01
    c11 = c011 + tx * e11
    c0 = c00 + ty * (c10 - c00)
    c1 = c01 + ty * (c11 - c01)
    d = c0 + tz * (c1 - c0)
    ex0 = e00 + ty * (e10 - e00)
    ex1 = e01 + ty * (e11 - e01)
    gx = ex0 + tz * (ex1 - ex0)
    gy = (c10 - c00) + tz * ((c11 - c01) - (c10 - c00))
    gz = c1 - c0
    return d, i, j, k, tx, ty, tz, gx * inv_h, gy * inv_h, gz * inv_h


@njit(cache=True, fastmath=False, inline="always")
def _direction(values, start, nx, ny, nz, inv_h, i, j, k, tx, ty, tz):
    """(gx, gy, gz, hxx, hyy, hzz, hxy, hxz, hyz) in cell (i, j, k) at (tx, ty, tz); only for
    penetrating points (it reads 32 nodes where the value reads 8)."""
    ih2 = inv_h * inv_h
    # Direction: the nodal gradients (central differences) interpolated trilinearly, continuous
    # across cell faces, where the interpolant's own gradient jumps (by degrees where the field
    # bends: a rim, a ridge), which made the force direction, not its size, jump. Its derivative
    # J (per grid step²) stands in for the Hessian, symmetrised.
    w0x, w0y, w0z = 1.0 - tx, 1.0 - ty, 1.0 - tz
    g0, g1, g2 = 0.0, 0.0, 0.0
    j00, j01, j02, j10, j11, j12, j20, j21, j22 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for a in range(2):
        wx, sx = (tx, 1.0) if a else (w0x, -1.0)
        for b in range(2):
            wy, sy = (ty, 1.0) if b else (w0y, -1.0)
            for c in range(2):
                wz, sz = (tz, 1.0) if c else (w0z, -1.0)
                ux, uy, uz = _node_gradient(values, start, nx, ny, nz, i + a, j + b, k + c)
                w = wx * wy * wz
                dx, dy, dz = sx * wy * wz, wx * sy * wz, wx * wy * sz
                g0 += w * ux
                g1 += w * uy
                g2 += w * uz
                j00 += ux * dx
                j01 += ux * dy
                j02 += ux * dz
                j10 += uy * dx
                j11 += uy * dy
                j12 += uy * dz
                j20 += uz * dx
                j21 += uz * dy
                j22 += uz * dz
    return (g0 * inv_h, g1 * inv_h, g2 * inv_h, j00 * ih2, j11 * ih2, j22 * ih2,
            0.5 * (j01 + j10) * ih2, 0.5 * (j02 + j20) * ih2, 0.5 * (j12 + j21) * ih2)


@njit(cache=True, fastmath=False, inline="always")
def _node_gradient(values, start, nx, ny, nz, i, j, k):
    """Central-difference gradient (per grid step) at node (i, j, k); one-sided at the edges."""
    base = start + (i * ny + j) * nz + k
    sx, sy, sz = ny * nz, nz, 1
    il, ih = (0, 1) if i == 0 else ((-1, 0) if i == nx - 1 else (-1, 1))
    jl, jh = (0, 1) if j == 0 else ((-1, 0) if j == ny - 1 else (-1, 1))
    kl, kh = (0, 1) if k == 0 else ((-1, 0) if k == nz - 1 else (-1, 1))
    gx = (np.float64(values[base + ih * sx]) - np.float64(values[base + il * sx])) / (ih - il)
    gy = (np.float64(values[base + jh * sy]) - np.float64(values[base + jl * sy])) / (jh - jl)
    gz = (np.float64(values[base + kh * sz]) - np.float64(values[base + kl * sz])) / (kh - kl)
    return gx, gy, gz


@njit(cache=True, fastmath=False, inline="always")
def _hertz(delta, rate, k, expo, bmax, dmax, want_slope):
    """(F [N], dF/dδ [N/mm], dF/dδ̇ [N·s/mm]) of kδⁿ + B(δ)δ̇, δ > 0; zeros where clamped.

    dF/dδ only with ``want_slope`` (else 0): its δ^(n−1) is a second pow that a force-only
    call does not need."""
    s = delta / dmax
    if s >= 1.0:
        step, dstep = 1.0, 0.0
    else:
        step, dstep = s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / dmax
    f = k * delta ** expo + bmax * step * rate
    if f <= 0.0:
        return 0.0, 0.0, 0.0
    if not want_slope:
        return f, 0.0, bmax * step
    return f, k * expo * delta ** (expo - 1.0) + bmax * dstep * rate, bmax * step


@njit(cache=True, fastmath=False, inline="always")
def _foundation(delta, rate, area, kef, cef, dmax):
    """(F [N], dF/dδ, dF/dδ̇) of area·(K_ef δ + c S(δ) δ̇); zeros where the pressure is clamped."""
    s = delta / dmax
    if s >= 1.0:
        step, dstep = 1.0, 0.0
    else:
        step, dstep = s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / dmax
    p = kef * delta + cef * step * rate
    if p <= 0.0:
        return 0.0, 0.0, 0.0
    return area * p, area * (kef + cef * dstep * rate), area * cef * step


# Work-buffer layout (make_workspace). Patch mode packs a pair's penetrating, facing points into
# rows of ``pt``: x (3), G (3), n (3), v_rel (3), (hxx, hyy, hzz, hxy, hxz, hyz), |G|, δ, δ̇,
# ∂δ_r/∂δ (the point's share of its region's depth).
_X, _G, _N, _VR, _H, _GN, _DEL, _RATE, _CW, _SW, _EW, _GT = (0, 3, 6, 9, 12, 18, 19, 20, 21, 22,
                                                             23, 24)
# _SW: the point's softmax weight s; _EW: ∂δ̇_r/∂δ through the weights; _GT (3): the trilinear
# value's own gradient, global (∂δ = −G_T·∂x exactly; the shares c_i amplify any error there).
_PT_COLS = 27
# Patch depth δ_r: the softmax-weighted mean of the points' δ, weights exp((δ_i − max δ)/τ),
# instead of the max: equal to it when one point is deepest by more than a few τ, within τ of it
# otherwise, and smooth where the deepest point changes (the max's kink made Newton cycle).
PATCH_SOFTNESS = 0.002  # τ [mm]: 1 % of Hertz force at 0.4 mm depth, smooth over 2 µm
# Per-region scalars ``reg`` (patch mode; the first column also in the other modes): weight
# (Σδ; ΣF outside patch mode), normal sum (3), deepest δ and its δ̇, F, dF/dδ, dF/dδ̇, |normal sum|.
_RW, _RN, _RDEL, _RRATE, _RF, _RFD, _RFR, _RNN, _RSR = 0, 1, 4, 5, 6, 7, 8, 9, 10
_REG_COLS = 11  # _RSR: Σ s_i δ̇_i
# 3×3 point sums of the element / elastic-foundation Jacobian (module docstring), ρ = x − p_B,
# a = F_δ̇·n, q = ρ×a, w = ω_B − ω_A: ΣK, ΣK[ρ]×, Σ[ρ]×K, Σ[ρ]×K[ρ]×, Σa⊗G, Σq⊗G,
# Σa⊗(v_rel×G), Σq⊗(v_rel×G), Σa⊗((G×w)×ρ), Σq⊗((G×w)×ρ), Σa⊗(G×ρ), Σq⊗(G×ρ), Σf⊗ρ.
(_SK, _SKR, _SRK, _SRKR, _AG, _BG, _AVG, _BVG, _AWR, _BWR, _AGR, _BGR, _FR) = range(13)
_N_SUMS = 13
# 3×3 sums per patch region (L = (δ/|G|)(I − nnᵀ)H_g, y = x − c_r): ΣL, ΣL[ρ]×, Σn⊗G,
# Σn⊗(G×ρ), Σy⊗G, Σy⊗(G×ρ); with the vectors Σδn, Σδρ (``pvecs``).
_PL, _PLR, _PNG, _PNGR, _PYG, _PYGR = range(6)
_N_PSUMS = 6

# One row per pair in :func:`evaluate_pairs`' tables (built by :func:`pair_tables`).
# ``pair_int``: body index of A and B (into pos/rot/vel/omega), whether each moves (0/1), mode,
# number of regions, start of A's grid in the flat ``grid`` and its shape.
_TA, _TB, _TMA, _TMB, _TMODE, _TNREG, _TSTART, _TNX, _TNY, _TNZ = range(10)
_INT_COLS = 10
# ``pair_float``: grid origin (3) [mm], 1/spacing [1/mm], band [mm]; k, n, B_max, d_max, c_ef.
_TO, _TIH, _TBAND, _TK, _TEXP, _TBMAX, _TDMAX, _TCEF = 0, 3, 4, 5, 6, 7, 8, 9
_FLOAT_COLS = 10

# Explicit signatures: one compiled copy each (no retyping for literal arguments, which would
# compile a helper again: seconds of cold-start time), and cheap calls (whole arrays, no views).
_M = "float64[:, ::1]"
_M3 = "float64[:, :, ::1]"
_M4 = "float64[:, :, :, ::1]"
_I = "int64[::1]"


@njit(cache=True, fastmath=False, inline="always")
def _rotated_hessian(out, rot, a, hxx, hyy, hzz, hxy, hxz, hyz):
    """out = R_A H R_Aᵀ: the field's (symmetric) second derivative in global axes."""
    for i in range(3):
        r0, r1, r2 = rot[a, i, 0], rot[a, i, 1], rot[a, i, 2]
        u0 = r0 * hxx + r1 * hxy + r2 * hxz
        u1 = r0 * hxy + r1 * hyy + r2 * hyz
        u2 = r0 * hxz + r1 * hyz + r2 * hzz
        for j in range(3):
            out[i, j] = u0 * rot[a, j, 0] + u1 * rot[a, j, 1] + u2 * rot[a, j, 2]


@njit(cache=True)
def make_workspace(max_patch_points, max_regions):
    """Work buffers for :func:`evaluate_pairs`: enough for any pair with at most
    ``max_patch_points`` points if it is in patch mode (other modes need none per point) and
    ``max_regions`` regions. One tuple, reusable for any number of calls and pairs."""
    p = max(max_patch_points, 1)
    r = max(max_regions, 1)
    return (np.empty((p, _PT_COLS)), np.empty(p, dtype=np.int64), np.empty((r, _REG_COLS)),
            np.empty(r, dtype=np.int64), np.empty((r, _N_PSUMS, 3, 3)), np.empty((r, 6)),
            np.empty((_N_SUMS, 3, 3)), np.empty((8, 3, 3)), np.empty((8, 3, 12)),
            np.empty((4, 12)))


@njit(f"void({_M}, float64, float64, float64, {_M})", cache=True, fastmath=False)
def _times_skew(m, v0, v1, v2, out):
    """out = m·[v]× (row i: m_i × v); out may be m."""
    for i in range(3):
        a0, a1, a2 = m[i, 0], m[i, 1], m[i, 2]
        out[i, 0] = a1 * v2 - a2 * v1
        out[i, 1] = a2 * v0 - a0 * v2
        out[i, 2] = a0 * v1 - a1 * v0


@njit(f"void(float64, float64, float64, {_M}, {_M})", cache=True, fastmath=False)
def _skew_times(v0, v1, v2, m, out):
    """out = [v]×·m (column j: v × m_j); out may be m."""
    for j in range(3):
        a0, a1, a2 = m[0, j], m[1, j], m[2, j]
        out[0, j] = v1 * a2 - v2 * a1
        out[1, j] = v2 * a0 - v0 * a2
        out[2, j] = v0 * a1 - v1 * a0


@njit(f"void({_M}, float64, float64, float64, float64)", cache=True, fastmath=False)
def _add_skew(m, v0, v1, v2, sign):
    """m += sign·[v]×."""
    m[0, 1] -= sign * v2
    m[0, 2] += sign * v1
    m[1, 0] += sign * v2
    m[1, 2] -= sign * v0
    m[2, 0] -= sign * v1
    m[2, 1] += sign * v0


@njit(f"void({_M3}, int64, float64, float64, float64, float64, float64, float64)", cache=True,
      fastmath=False)
def _add_outer(sums, s, a0, a1, a2, c0, c1, c2):
    """sums[s] += a⊗c."""
    sums[s, 0, 0] += a0 * c0
    sums[s, 0, 1] += a0 * c1
    sums[s, 0, 2] += a0 * c2
    sums[s, 1, 0] += a1 * c0
    sums[s, 1, 1] += a1 * c1
    sums[s, 1, 2] += a1 * c2
    sums[s, 2, 0] += a2 * c0
    sums[s, 2, 1] += a2 * c1
    sums[s, 2, 2] += a2 * c2


@njit(f"void({_M3}, {_M3}, {_M3}, int64, boolean, boolean, " + ", ".join(["float64"] * 25)
      + ")", cache=True, fastmath=False)
def _point_sums(sums, scr, rot, a, moving_a, moving_b, F, Fd, Fr, gn, n0, n1, n2, G0, G1, G2,
                v0, v1, v2, hxx, hyy, hzz, hxy, hxz, hyz, b0, b1, b2, w0, w1, w2):
    """Add one point's terms to the element-mode Jacobian sums (``_SK``…``_FR``).

    Point force F·n (dF/dδ = Fd, dF/dδ̇ = Fr), gradient G (|G| = gn), v_rel, the field's mixed
    second derivatives (symmetric) in A's frame (A's rotation ``rot[a]``), ρ = b = x − p_B,
    w = ω_B − ω_A.
    Terms only a fixed body's columns need are skipped (v_rel×G: θ_A; (G×w)×ρ: θ_B).
    ``scr[0:3]``: 3×3 work (H_g, K, K[ρ]×)."""
    _rotated_hessian(scr[0], rot, a, hxx, hyy, hzz, hxy, hxz, hyz)  # H_g
    cg = F / gn
    a0, a1, a2 = Fr * n0, Fr * n1, Fr * n2
    # e = (F/|G|)·H_g n + F_δ·G and h = H_g v_rel: K = (F/|G|)H_g − n⊗e − a⊗h.
    e0 = cg * (scr[0, 0, 0] * n0 + scr[0, 0, 1] * n1 + scr[0, 0, 2] * n2) + Fd * G0
    e1 = cg * (scr[0, 1, 0] * n0 + scr[0, 1, 1] * n1 + scr[0, 1, 2] * n2) + Fd * G1
    e2 = cg * (scr[0, 2, 0] * n0 + scr[0, 2, 1] * n1 + scr[0, 2, 2] * n2) + Fd * G2
    h0 = scr[0, 0, 0] * v0 + scr[0, 0, 1] * v1 + scr[0, 0, 2] * v2
    h1 = scr[0, 1, 0] * v0 + scr[0, 1, 1] * v1 + scr[0, 1, 2] * v2
    h2 = scr[0, 2, 0] * v0 + scr[0, 2, 1] * v1 + scr[0, 2, 2] * v2
    for i in range(3):
        ni = n0 if i == 0 else (n1 if i == 1 else n2)
        ai = a0 if i == 0 else (a1 if i == 1 else a2)
        k0 = cg * scr[0, i, 0] - ni * e0 - ai * h0
        k1 = cg * scr[0, i, 1] - ni * e1 - ai * h1
        k2 = cg * scr[0, i, 2] - ni * e2 - ai * h2
        scr[1, i, 0], scr[1, i, 1], scr[1, i, 2] = k0, k1, k2
        # K[ρ]×, row i = K_i × ρ
        scr[2, i, 0] = k1 * b2 - k2 * b1
        scr[2, i, 1] = k2 * b0 - k0 * b2
        scr[2, i, 2] = k0 * b1 - k1 * b0
    for j in range(3):
        k0, k1, k2 = scr[1, 0, j], scr[1, 1, j], scr[1, 2, j]
        sums[_SK, 0, j] += k0
        sums[_SK, 1, j] += k1
        sums[_SK, 2, j] += k2
        sums[_SRK, 0, j] += b1 * k2 - b2 * k1  # [ρ]×K, column j = ρ × K_j
        sums[_SRK, 1, j] += b2 * k0 - b0 * k2
        sums[_SRK, 2, j] += b0 * k1 - b1 * k0
        k0, k1, k2 = scr[2, 0, j], scr[2, 1, j], scr[2, 2, j]
        sums[_SKR, 0, j] += k0
        sums[_SKR, 1, j] += k1
        sums[_SKR, 2, j] += k2
        sums[_SRKR, 0, j] += b1 * k2 - b2 * k1
        sums[_SRKR, 1, j] += b2 * k0 - b0 * k2
        sums[_SRKR, 2, j] += b0 * k1 - b1 * k0
    q0, q1, q2 = b1 * a2 - b2 * a1, b2 * a0 - b0 * a2, b0 * a1 - b1 * a0  # ρ × a
    gr0, gr1, gr2 = G1 * b2 - G2 * b1, G2 * b0 - G0 * b2, G0 * b1 - G1 * b0  # G × ρ
    _add_outer(sums, _AG, a0, a1, a2, G0, G1, G2)
    _add_outer(sums, _BG, q0, q1, q2, G0, G1, G2)
    _add_outer(sums, _AGR, a0, a1, a2, gr0, gr1, gr2)
    _add_outer(sums, _BGR, q0, q1, q2, gr0, gr1, gr2)
    _add_outer(sums, _FR, F * n0, F * n1, F * n2, b0, b1, b2)
    if moving_a:
        c0, c1, c2 = v1 * G2 - v2 * G1, v2 * G0 - v0 * G2, v0 * G1 - v1 * G0  # v_rel × G
        _add_outer(sums, _AVG, a0, a1, a2, c0, c1, c2)
        _add_outer(sums, _BVG, q0, q1, q2, c0, c1, c2)
    if moving_b:
        g0, g1, g2 = G1 * w2 - G2 * w1, G2 * w0 - G0 * w2, G0 * w1 - G1 * w0  # G × w
        c0, c1, c2 = g1 * b2 - g2 * b1, g2 * b0 - g0 * b2, g0 * b1 - g1 * b0  # (G×w) × ρ
        _add_outer(sums, _AWR, a0, a1, a2, c0, c1, c2)
        _add_outer(sums, _BWR, q0, q1, q2, c0, c1, c2)


@njit(f"void({_M3}, float64, float64, float64, float64, float64, float64, float64, float64, "
      f"float64, float64, boolean, boolean, {_M3}, {_M3}, int64, {_M3})", cache=True,
      fastmath=False)
def _assemble_point_sums(sums, fr, fs0, fs1, fs2, d0, d1, d2, wa0, wa1, wa2, moving_a, moving_b,
                         jac, jacv, p, scr):
    """Pair ``p``'s 12×12 pose and velocity Jacobians ``jac[p]``, ``jacv[p]`` (zero on entry)
    from the element-mode point sums; fs = Σf on B, fr = Σf·ρ, d = p_B − p_A, ω_A = wa. Writes
    only the blocks of moving bodies.

    Per column block: S = Σ∂f, R = Σ[ρ]×∂f (torque about p_B), Sv, Rv likewise for the velocity
    columns; rows F_A = −S, T_A = −R − [d]×S + Σ[f]×∂r_a, F_B = S, T_B = R − Σ[f]×∂ρ (∂r_a, ∂ρ:
    the change of the lever arms themselves).
    """
    S, R, Sv, Rv, EA, EB, T = scr[0], scr[1], scr[2], scr[3], scr[4], scr[5], scr[6]
    for blk in range(4):  # column blocks u_A, θ_A, u_B, θ_B
        if not (moving_a if blk < 2 else moving_b):
            continue
        for i in range(3):
            for j in range(3):
                EA[i, j] = 0.0
                EB[i, j] = 0.0
        if blk == 0 or blk == 2:
            # ∂/∂u_B = ΣK + Σa⊗(G×ω_A); ∂/∂u_A = −∂/∂u_B.
            sign = 1.0 if blk == 2 else -1.0
            _times_skew(sums[_AG], wa0, wa1, wa2, T)
            for i in range(3):
                for j in range(3):
                    S[i, j] = sign * (sums[_SK, i, j] + T[i, j])
                    Sv[i, j] = -sign * sums[_AG, i, j]
            _times_skew(sums[_BG], wa0, wa1, wa2, T)
            for i in range(3):
                for j in range(3):
                    R[i, j] = sign * (sums[_SRK, i, j] + T[i, j])
                    Rv[i, j] = -sign * sums[_BG, i, j]
            _add_skew(EA, fs0, fs1, fs2, sign)  # ∂r_a = −I for u_A (p_A moves), +I for u_B
        elif blk == 1:
            # ∂f/∂θ_A = K[r_a]× + a⊗(v_rel×G) − [f]×, r_a = ρ + d.
            _times_skew(sums[_SK], d0, d1, d2, T)
            for i in range(3):
                for j in range(3):
                    S[i, j] = sums[_SKR, i, j] + T[i, j] + sums[_AVG, i, j]
            _add_skew(S, fs0, fs1, fs2, -1.0)
            _times_skew(sums[_SRK], d0, d1, d2, T)
            for i in range(3):
                for j in range(3):  # Σ[ρ]×[f]× = Σ(f⊗ρ) − Σ(f·ρ)·I
                    R[i, j] = (sums[_SRKR, i, j] + T[i, j] + sums[_BVG, i, j]
                               - sums[_FR, i, j])
                R[i, i] += fr
            # ∂δ̇/∂ω_A = −(G×r_a)ᵀ
            _times_skew(sums[_AG], d0, d1, d2, T)
            for i in range(3):
                for j in range(3):
                    Sv[i, j] = -(sums[_AGR, i, j] + T[i, j])
            _times_skew(sums[_BG], d0, d1, d2, T)
            for i in range(3):
                for j in range(3):
                    Rv[i, j] = -(sums[_BGR, i, j] + T[i, j])
        else:
            # ∂f/∂θ_B = −K[ρ]× + a⊗((G×w)×ρ); the lever ρ turns too: Σ[f]×[ρ]× = Σρ⊗f − Σf·ρ·I.
            for i in range(3):
                for j in range(3):
                    S[i, j] = -sums[_SKR, i, j] + sums[_AWR, i, j]
                    R[i, j] = -sums[_SRKR, i, j] + sums[_BWR, i, j]
                    Sv[i, j] = sums[_AGR, i, j]
                    Rv[i, j] = sums[_BGR, i, j]
                    EB[i, j] = sums[_FR, j, i]
                EB[i, i] -= fr
            for i in range(3):
                for j in range(3):
                    EA[i, j] = -EB[i, j]
        col = 3 * blk
        if moving_a:
            _skew_times(d0, d1, d2, S, T)
            for i in range(3):
                for j in range(3):
                    jac[p, i, col + j] = -S[i, j]
                    jac[p, 3 + i, col + j] = -R[i, j] - T[i, j] + EA[i, j]
            _skew_times(d0, d1, d2, Sv, T)
            for i in range(3):
                for j in range(3):
                    jacv[p, i, col + j] = -Sv[i, j]
                    jacv[p, 3 + i, col + j] = -Rv[i, j] - T[i, j]
        if moving_b:
            for i in range(3):
                for j in range(3):
                    jac[p, 6 + i, col + j] = S[i, j]
                    jac[p, 9 + i, col + j] = R[i, j] + EB[i, j]
                    jacv[p, 6 + i, col + j] = Sv[i, j]
                    jacv[p, 9 + i, col + j] = Rv[i, j]


@njit(f"void(float64, float64, float64, {_M}, {_M3}, int64, int64, float64)", cache=True,
      fastmath=False)
def _cross_rows(v0, v1, v2, m, out, p, row, sign):
    """out[p, row:row+3, :] += sign·(v × m) column by column (= sign·[v]× m)."""
    for c in range(m.shape[1]):
        out[p, row + 0, c] += sign * (v1 * m[2, c] - v2 * m[1, c])
        out[p, row + 1, c] += sign * (v2 * m[0, c] - v0 * m[2, c])
        out[p, row + 2, c] += sign * (v0 * m[1, c] - v1 * m[0, c])


@njit(f"void({_M3}, int64, float64, float64, float64, float64, float64, float64, float64, "
      f"float64, float64, float64, float64, float64, {_M}, {_M}, boolean, {_M}, {_M})",
      cache=True, fastmath=False)
def _add_wrench_jacobian(jac, p, f0, f1, f2, at0, at1, at2, pa0, pa1, pa2, pb0, pb1, pb2, dat,
                         df, poses, dra, drb):
    """Add to ``jac[p]`` the derivative of the wrench of force f on B at ``at`` (−f on A at
    ``at``), given d(at)/dq (3,12) and df/dq (3,12).

    T_A = −(at − p_A)×f, T_B = (at − p_B)×f. For pose columns (``poses``) p_A moves with u_A and
    p_B with u_B; for velocity columns the reference points stay. dra, drb: (3,12) work arrays.
    """
    for a in range(3):
        for c in range(12):
            dra[a, c] = dat[a, c]
            drb[a, c] = dat[a, c]
            jac[p, a, c] -= df[a, c]
            jac[p, 6 + a, c] += df[a, c]
        if poses:
            dra[a, a] -= 1.0
            drb[a, 6 + a] -= 1.0
    # d(r×f) = −f×dr + r×df
    _cross_rows(f0, f1, f2, dra, jac, p, 3, 1.0)
    _cross_rows(at0 - pa0, at1 - pa1, at2 - pa2, df, jac, p, 3, -1.0)
    _cross_rows(f0, f1, f2, drb, jac, p, 9, -1.0)
    _cross_rows(at0 - pb0, at1 - pb1, at2 - pb2, df, jac, p, 9, 1.0)


@njit(f"void({_M4}, {_M}, int64, {_M3}, {_M3}, int64, " + ", ".join(["float64"] * 20) + ")",
      cache=True, fastmath=False)
def _patch_point_sums(psums, pvecs, r, scr, rot, a, delta, gn, n0, n1, n2, G0, G1, G2, hxx, hyy,
                      hzz, hxy, hxz, hyz, b0, b1, b2, y0, y1, y2):
    """Add one point's terms to region r's patch sums (``_PL``…``_PYGR``, ``pvecs[r]`` = Σδn,
    Σδρ); ρ = b = x − p_B, y = x − c_r. ``scr[0]``: 3×3 work."""
    _rotated_hessian(scr[0], rot, a, hxx, hyy, hzz, hxy, hxz, hyz)  # H_g
    s = delta / gn
    hn0 = scr[0, 0, 0] * n0 + scr[0, 0, 1] * n1 + scr[0, 0, 2] * n2  # H_g n
    hn1 = scr[0, 1, 0] * n0 + scr[0, 1, 1] * n1 + scr[0, 1, 2] * n2
    hn2 = scr[0, 2, 0] * n0 + scr[0, 2, 1] * n1 + scr[0, 2, 2] * n2
    gr0, gr1, gr2 = G1 * b2 - G2 * b1, G2 * b0 - G0 * b2, G0 * b1 - G1 * b0  # G × ρ
    for i in range(3):
        ni = n0 if i == 0 else (n1 if i == 1 else n2)
        yi = y0 if i == 0 else (y1 if i == 1 else y2)
        l0 = s * (scr[0, i, 0] - ni * hn0)  # L = (δ/|G|)(H_g − n⊗H_g n)
        l1 = s * (scr[0, i, 1] - ni * hn1)
        l2 = s * (scr[0, i, 2] - ni * hn2)
        psums[r, _PL, i, 0] += l0
        psums[r, _PL, i, 1] += l1
        psums[r, _PL, i, 2] += l2
        psums[r, _PLR, i, 0] += l1 * b2 - l2 * b1
        psums[r, _PLR, i, 1] += l2 * b0 - l0 * b2
        psums[r, _PLR, i, 2] += l0 * b1 - l1 * b0
        psums[r, _PNG, i, 0] += ni * G0
        psums[r, _PNG, i, 1] += ni * G1
        psums[r, _PNG, i, 2] += ni * G2
        psums[r, _PNGR, i, 0] += ni * gr0
        psums[r, _PNGR, i, 1] += ni * gr1
        psums[r, _PNGR, i, 2] += ni * gr2
        psums[r, _PYG, i, 0] += yi * G0
        psums[r, _PYG, i, 1] += yi * G1
        psums[r, _PYG, i, 2] += yi * G2
        psums[r, _PYGR, i, 0] += yi * gr0
        psums[r, _PYGR, i, 1] += yi * gr1
        psums[r, _PYGR, i, 2] += yi * gr2
    pvecs[r, 0] += delta * n0
    pvecs[r, 1] += delta * n1
    pvecs[r, 2] += delta * n2
    pvecs[r, 3] += delta * b0
    pvecs[r, 4] += delta * b1
    pvecs[r, 5] += delta * b2


@njit(cache=True, fastmath=False)
def _unit_derivative(n0, n1, n2, norm, dv, out):
    """out = (I − n nᵀ)/|v| · dv: the derivative of n = v/|v|."""
    for c in range(dv.shape[1]):
        s = n0 * dv[0, c] + n1 * dv[1, c] + n2 * dv[2, c]
        out[0, c] = (dv[0, c] - n0 * s) / norm
        out[1, c] = (dv[1, c] - n1 * s) / norm
        out[2, c] = (dv[2, c] - n2 * s) / norm


@njit(cache=True, fastmath=False)
def _soft_depth(pt, act, m, labels, n_regions, reg, deep):
    """Replace each region's max δ in ``reg`` by the soft depth (PATCH_SOFTNESS), set its rate
    δ̇_r = Σ c_i δ̇_i and each point's c_i = ∂δ_r/∂δ_i in ``pt[:, _CW]``; the region's _RFD and
    _RFR slots serve as Σw and Σwδ meanwhile (zero on entry and on return)."""
    tau = PATCH_SOFTNESS
    for j in range(m):
        r = labels[act[j]]
        w = np.exp((pt[j, _DEL] - reg[r, _RDEL]) / tau)
        pt[j, _CW] = w
        reg[r, _RFD] += w            # Σw (the slot is overwritten by _hertz afterwards)
        reg[r, _RFR] += w * pt[j, _DEL]  # Σwδ
    for r in range(n_regions):
        if deep[r] >= 0:
            reg[r, _RDEL] = reg[r, _RFR] / reg[r, _RFD]
            reg[r, _RRATE] = 0.0
    for j in range(m):
        r = labels[act[j]]
        sw = pt[j, _CW] / reg[r, _RFD]
        c = sw * (1.0 + (pt[j, _DEL] - reg[r, _RDEL]) / tau)
        pt[j, _SW], pt[j, _CW] = sw, c
        reg[r, _RRATE] += c * pt[j, _RATE]
        reg[r, _RSR] += sw * pt[j, _RATE]
    # δ̇_r = Σc_iδ̇_i also moves with the shares c_i(δ): ∂δ̇_r/∂δ_k = (c_k(δ̇_k − Σsδ̇)
    # + s_k(δ̇_k − δ̇_r))/τ.
    for j in range(m):
        r = labels[act[j]]
        rate = pt[j, _RATE]
        pt[j, _EW] = (pt[j, _CW] * (rate - reg[r, _RSR])
                      + pt[j, _SW] * (rate - reg[r, _RRATE])) / tau
    for r in range(n_regions):
        reg[r, _RFD], reg[r, _RFR] = 0.0, 0.0


@njit(cache=True, fastmath=False)
def _add_point_rows(rows, coef, ecoef, pt, j, HG, rot, a, moving_a, moving_b, pa0, pa1, pa2,
                    pb0, pb1, pb2, wa0, wa1, wa2, w0, w1, w2):
    """rows[0] += coef·∂δ_j, rows[1] += coef·∂δ̇_j + ecoef·∂δ_j over the columns
    (u_A, θ_A, u_B, θ_B)."""
    for c in range(12):
        rows[2, c] = 0.0
    _point_rows(rows, coef, pt, j, HG, rot, a, moving_a, moving_b, pa0, pa1, pa2, pb0, pb1, pb2,
                wa0, wa1, wa2, w0, w1, w2)
    for c in range(12):
        rows[1, c] += ecoef * rows[2, c]


@njit(cache=True, fastmath=False)
def _point_rows(rows, coef, pt, j, HG, rot, a, moving_a, moving_b, pa0, pa1, pa2, pb0, pb1,
                pb2, wa0, wa1, wa2, w0, w1, w2):
    """rows[0] += coef·∂δ_j, rows[1] += coef·∂δ̇_j, rows[2] += ∂δ_j, rows[3] += coef·∂δ̇_j/∂v
    (which is ∂δ_j/∂x with the direction G in place of the value's gradient)."""
    x0, x1, x2 = pt[j, _X], pt[j, _X + 1], pt[j, _X + 2]
    G0, G1, G2 = pt[j, _G], pt[j, _G + 1], pt[j, _G + 2]
    T0, T1, T2 = pt[j, _GT], pt[j, _GT + 1], pt[j, _GT + 2]
    v0, v1, v2 = pt[j, _VR], pt[j, _VR + 1], pt[j, _VR + 2]
    b0, b1, b2 = x0 - pb0, x1 - pb1, x2 - pb2
    e0, e1, e2 = x0 - pa0, x1 - pa1, x2 - pa2
    _rotated_hessian(HG, rot, a, pt[j, _H], pt[j, _H + 1], pt[j, _H + 2], pt[j, _H + 3],
                     pt[j, _H + 4], pt[j, _H + 5])
    h0 = HG[0, 0] * v0 + HG[0, 1] * v1 + HG[0, 2] * v2  # H_g v_rel
    h1 = HG[1, 0] * v0 + HG[1, 1] * v1 + HG[1, 2] * v2
    h2 = HG[2, 0] * v0 + HG[2, 1] * v1 + HG[2, 2] * v2
    if moving_a:
        # u_A: δ: G; δ̇: −(−H_g v_rel + G×ω_A). θ_A: δ: −G×r_a; δ̇: −(H_g v_rel)×r_a + v_rel×G
        rows[0, 0] += coef * T0
        rows[3, 0] += coef * G0
        rows[2, 0] += T0
        rows[0, 1] += coef * T1
        rows[3, 1] += coef * G1
        rows[2, 1] += T1
        rows[0, 2] += coef * T2
        rows[3, 2] += coef * G2
        rows[2, 2] += T2
        rows[1, 0] -= coef * (-h0 + G1 * wa2 - G2 * wa1)
        rows[1, 1] -= coef * (-h1 + G2 * wa0 - G0 * wa2)
        rows[1, 2] -= coef * (-h2 + G0 * wa1 - G1 * wa0)
        rows[0, 3] -= coef * (T1 * e2 - T2 * e1)
        rows[3, 3] -= coef * (G1 * e2 - G2 * e1)
        rows[2, 3] -= T1 * e2 - T2 * e1
        rows[0, 4] -= coef * (T2 * e0 - T0 * e2)
        rows[3, 4] -= coef * (G2 * e0 - G0 * e2)
        rows[2, 4] -= T2 * e0 - T0 * e2
        rows[0, 5] -= coef * (T0 * e1 - T1 * e0)
        rows[3, 5] -= coef * (G0 * e1 - G1 * e0)
        rows[2, 5] -= T0 * e1 - T1 * e0
        rows[1, 3] += coef * (-(h1 * e2 - h2 * e1) + (v1 * G2 - v2 * G1))
        rows[1, 4] += coef * (-(h2 * e0 - h0 * e2) + (v2 * G0 - v0 * G2))
        rows[1, 5] += coef * (-(h0 * e1 - h1 * e0) + (v0 * G1 - v1 * G0))
    if moving_b:
        # u_B: δ: −G; δ̇: −H_g v_rel + G×ω_A. θ_B: δ: G×ρ; δ̇: (H_g v_rel + G×w)×ρ
        rows[0, 6] -= coef * T0
        rows[3, 6] -= coef * G0
        rows[2, 6] -= T0
        rows[0, 7] -= coef * T1
        rows[3, 7] -= coef * G1
        rows[2, 7] -= T1
        rows[0, 8] -= coef * T2
        rows[3, 8] -= coef * G2
        rows[2, 8] -= T2
        rows[1, 6] += coef * (-h0 + G1 * wa2 - G2 * wa1)
        rows[1, 7] += coef * (-h1 + G2 * wa0 - G0 * wa2)
        rows[1, 8] += coef * (-h2 + G0 * wa1 - G1 * wa0)
        rows[0, 9] += coef * (T1 * b2 - T2 * b1)
        rows[3, 9] += coef * (G1 * b2 - G2 * b1)
        rows[2, 9] += T1 * b2 - T2 * b1
        rows[0, 10] += coef * (T2 * b0 - T0 * b2)
        rows[3, 10] += coef * (G2 * b0 - G0 * b2)
        rows[2, 10] += T2 * b0 - T0 * b2
        rows[0, 11] += coef * (T0 * b1 - T1 * b0)
        rows[3, 11] += coef * (G0 * b1 - G1 * b0)
        rows[2, 11] += T0 * b1 - T1 * b0
        g0 = h0 + G1 * w2 - G2 * w1
        g1 = h1 + G2 * w0 - G0 * w2
        g2 = h2 + G0 * w1 - G1 * w0
        rows[1, 9] += coef * (g1 * b2 - g2 * b1)
        rows[1, 10] += coef * (g2 * b0 - g0 * b2)
        rows[1, 11] += coef * (g0 * b1 - g1 * b0)


@njit(f"void({_M}, {_I}, int64, {_I}, int64, {_M}, {_M4}, {_M}, {_M}, "
      f"int64, {_M}, {_M3}, {_M}, int64, int64, boolean, boolean, {_M3}, {_M3}, int64, {_M3}, "
      f"{_M3}, {_M})", cache=True, fastmath=False)
def _patch_jacobian(pt, act, m, labels, n_regions, reg, psums, pvecs, rcentre, ro, pos,
                    rot, omega, a, b, moving_a, moving_b, jac, jacv, p, scr, cols, rows):
    """Patch-mode Jacobians ``jac[p]``, ``jacv[p]`` (zero on entry) of a pair whose m packed
    points are in ``pt`` (region centres from ``rcentre[ro]``).

    Per region with a force: the centroid c_r = Σδx/W, the normal sum N = Σδn and the deepest
    point's δ, δ̇ are what the force depends on. Their column blocks come from region sums, e.g.
    ∂N/∂u_B = ΣL − Σn⊗G and ∂c/∂θ_B = (Σy⊗(G×ρ) − [Σδρ]×)/W; the region force's wrench is then
    differentiated column by column (one force per region, so that part is cheap).
    """
    for r in range(n_regions):
        for s in range(_N_PSUMS):
            for i in range(3):
                for c in range(3):
                    psums[r, s, i, c] = 0.0
        for i in range(6):
            pvecs[r, i] = 0.0
    pb0, pb1, pb2 = pos[b, 0], pos[b, 1], pos[b, 2]
    for j in range(m):
        r = labels[act[j]]
        if reg[r, _RF] == 0.0:
            continue
        _patch_point_sums(psums, pvecs, r, scr, rot, a, pt[j, _DEL], pt[j, _GN], pt[j, _N],
                          pt[j, _N + 1], pt[j, _N + 2], pt[j, _G], pt[j, _G + 1], pt[j, _G + 2],
                          pt[j, _H], pt[j, _H + 1], pt[j, _H + 2], pt[j, _H + 3],
                          pt[j, _H + 4], pt[j, _H + 5], pt[j, _X] - pb0,
                          pt[j, _X + 1] - pb1, pt[j, _X + 2] - pb2,
                          pt[j, _X] - rcentre[ro + r, 0], pt[j, _X + 1] - rcentre[ro + r, 1],
                          pt[j, _X + 2] - rcentre[ro + r, 2])

    pa0, pa1, pa2 = pos[a, 0], pos[a, 1], pos[a, 2]
    d0, d1, d2 = pb0 - pa0, pb1 - pa1, pb2 - pa2
    wa0, wa1, wa2 = omega[a, 0], omega[a, 1], omega[a, 2]
    w0, w1, w2 = omega[b, 0] - wa0, omega[b, 1] - wa1, omega[b, 2] - wa2
    dcen, dnsum, dn, df, dfv, zero3, wk1, wk2 = (cols[0], cols[1], cols[2], cols[3], cols[4],
                                                 cols[5], cols[6], cols[7])
    C, N, T, HG = scr[0], scr[1], scr[2], scr[3]
    for i in range(3):
        for c in range(12):
            zero3[i, c] = 0.0
    for r in range(n_regions):
        F = reg[r, _RF]
        if F == 0.0:
            continue
        W = reg[r, _RW]
        for i in range(3):
            for c in range(12):
                dcen[i, c] = 0.0
                dnsum[i, c] = 0.0
        for c in range(12):
            rows[0, c] = 0.0  # ∂δ_r
            rows[1, c] = 0.0  # ∂δ̇_r
            rows[3, c] = 0.0  # ∂δ̇_r/∂v
        for j in range(m):
            if labels[act[j]] == r and (pt[j, _CW] != 0.0 or pt[j, _EW] != 0.0):
                _add_point_rows(rows, pt[j, _CW], pt[j, _EW], pt, j, HG, rot, a, moving_a,
                                moving_b, pa0, pa1, pa2, pb0, pb1, pb2, wa0, wa1, wa2, w0, w1, w2)
        for blk in range(4):  # column blocks u_A, θ_A, u_B, θ_B
            if not (moving_a if blk < 2 else moving_b):
                continue
            col = 3 * blk
            if blk == 0 or blk == 2:
                sign = 1.0 if blk == 2 else -1.0
                for i in range(3):
                    for c in range(3):
                        C[i, c] = -sign * psums[r, _PYG, i, c] / W
                        N[i, c] = sign * (psums[r, _PL, i, c] - psums[r, _PNG, i, c])
                    if blk == 2:
                        C[i, i] += 1.0
            elif blk == 1:
                # c: −(Σy⊗(G×ρ) + Σy⊗G·[d]×)/W;
                # N: ΣL[ρ]× + ΣL[d]× − [Σδn]× − Σn⊗(G×ρ) − Σn⊗G·[d]×
                _times_skew(psums[r, _PYG], d0, d1, d2, T)
                for i in range(3):
                    for c in range(3):
                        C[i, c] = -(psums[r, _PYGR, i, c] + T[i, c]) / W
                _times_skew(psums[r, _PL], d0, d1, d2, N)
                _times_skew(psums[r, _PNG], d0, d1, d2, T)
                for i in range(3):
                    for c in range(3):
                        N[i, c] += psums[r, _PLR, i, c] - psums[r, _PNGR, i, c] - T[i, c]
                _add_skew(N, pvecs[r, 0], pvecs[r, 1], pvecs[r, 2], -1.0)
            else:
                # c: (Σy⊗(G×ρ) − [Σδρ]×)/W; N: −ΣL[ρ]× + Σn⊗(G×ρ)
                for i in range(3):
                    for c in range(3):
                        C[i, c] = psums[r, _PYGR, i, c]
                        N[i, c] = -psums[r, _PLR, i, c] + psums[r, _PNGR, i, c]
                _add_skew(C, pvecs[r, 3], pvecs[r, 4], pvecs[r, 5], -1.0)
                for i in range(3):
                    for c in range(3):
                        C[i, c] /= W
            for i in range(3):
                for c in range(3):
                    dcen[i, col + c] = C[i, c]
                    dnsum[i, col + c] = N[i, c]
        nr0, nr1, nr2 = reg[r, _RN], reg[r, _RN + 1], reg[r, _RN + 2]
        _unit_derivative(nr0, nr1, nr2, reg[r, _RNN], dnsum, dn)
        Fd, Fr = reg[r, _RFD], reg[r, _RFR]
        for c in range(12):
            g = Fd * rows[0, c] + Fr * rows[1, c]
            gv = Fr * rows[3, c]
            df[0, c] = nr0 * g + F * dn[0, c]
            df[1, c] = nr1 * g + F * dn[1, c]
            df[2, c] = nr2 * g + F * dn[2, c]
            dfv[0, c] = nr0 * gv
            dfv[1, c] = nr1 * gv
            dfv[2, c] = nr2 * gv
        c0, c1, c2 = rcentre[ro + r, 0], rcentre[ro + r, 1], rcentre[ro + r, 2]
        _add_wrench_jacobian(jac, p, F * nr0, F * nr1, F * nr2, c0, c1, c2, pa0, pa1, pa2,
                             pb0, pb1, pb2, dcen, df, True, wk1, wk2)
        _add_wrench_jacobian(jacv, p, F * nr0, F * nr1, F * nr2, c0, c1, c2, pa0, pa1, pa2,
                             pb0, pb1, pb2, zero3, dfv, False, wk1, wk2)
    # The region-force wrench terms above fill every row, and T_A's u_A columns even for a
    # fixed A (its lever moves with p_A): clear a fixed body's rows and columns, as in the
    # other modes.
    for side in range(2):
        if moving_a if side == 0 else moving_b:
            continue
        o = 6 * side
        for i in range(6):
            for c in range(12):
                jac[p, o + i, c] = 0.0
                jacv[p, o + i, c] = 0.0
                jac[p, c, o + i] = 0.0
                jacv[p, c, o + i] = 0.0


@njit(cache=True, fastmath=False)
def evaluate_pairs(grid, pair_int, pair_float, offsets, points, normals, areas, labels, kef,
                   pos, rot, vel, omega, want_jac, work, wrench, pen, pressure, pforce, rforce,
                   rcentre, jac, jacv):
    """Contact of every pair p: body ``pair_int[p, _TB]``'s points ``offsets[p]:offsets[p+1]``
    against the SDF of body ``pair_int[p, _TA]`` (tables from :func:`pair_tables`).

    ``grid``: all pairs' SDF grids, flat float32; ``points, normals`` (N, 3) in B's frame,
    ``areas`` (N,) [mm²], ``labels`` (N,) region per point, ``kef`` (N,) foundation stiffness
    M/h [N/mm³], all pairs' points concatenated; ``pos, rot, vel, omega``: every body's
    position [mm], rotation (body → global), velocity [mm/s] and angular velocity [rad/s],
    global; ``work``: :func:`make_workspace` for the largest pair. Writes (overwriting; nothing
    allocated): ``wrench`` (P, 12) = F_A, T_A, F_B, T_B; per point ``pen`` [mm], ``pressure``
    [MPa], ``pforce`` (N, 3) on B [N]; per region, the pairs' regions concatenated, ``rforce``
    (ΣR, 3) on B and ``rcentre`` (ΣR, 3) [mm] (NaN without force); with ``want_jac`` ``jac``,
    ``jacv`` (P, 12, 12) as in the module docstring, zero in the rows and columns of a body
    that does not move.
    """
    pt, act, reg, deep, psums, pvecs, sums, scr, cols, rows = work
    ro = 0  # the pair's first region in rforce / rcentre
    for p in range(pair_int.shape[0]):
        a, b = pair_int[p, _TA], pair_int[p, _TB]
        moving_a, moving_b = pair_int[p, _TMA] != 0, pair_int[p, _TMB] != 0
        mode, n_regions = pair_int[p, _TMODE], pair_int[p, _TNREG]
        start, nx = pair_int[p, _TSTART], pair_int[p, _TNX]
        ny, nz = pair_int[p, _TNY], pair_int[p, _TNZ]
        o0, o1, o2 = pair_float[p, _TO], pair_float[p, _TO + 1], pair_float[p, _TO + 2]
        inv_h, band = pair_float[p, _TIH], pair_float[p, _TBAND]
        k, expo = pair_float[p, _TK], pair_float[p, _TEXP]
        bmax, dmax, cef = pair_float[p, _TBMAX], pair_float[p, _TDMAX], pair_float[p, _TCEF]
        s, e = offsets[p], offsets[p + 1]
        jac_on = want_jac and (moving_a or moving_b)
        pa0, pa1, pa2 = pos[a, 0], pos[a, 1], pos[a, 2]
        pb0, pb1, pb2 = pos[b, 0], pos[b, 1], pos[b, 2]
        ra00, ra01, ra02 = rot[a, 0, 0], rot[a, 0, 1], rot[a, 0, 2]
        ra10, ra11, ra12 = rot[a, 1, 0], rot[a, 1, 1], rot[a, 1, 2]
        ra20, ra21, ra22 = rot[a, 2, 0], rot[a, 2, 1], rot[a, 2, 2]
        rb00, rb01, rb02 = rot[b, 0, 0], rot[b, 0, 1], rot[b, 0, 2]
        rb10, rb11, rb12 = rot[b, 1, 0], rot[b, 1, 1], rot[b, 1, 2]
        rb20, rb21, rb22 = rot[b, 2, 0], rot[b, 2, 1], rot[b, 2, 2]
        va0, va1, va2 = vel[a, 0], vel[a, 1], vel[a, 2]
        vb0, vb1, vb2 = vel[b, 0], vel[b, 1], vel[b, 2]
        wa0, wa1, wa2 = omega[a, 0], omega[a, 1], omega[a, 2]
        wb0, wb1, wb2 = omega[b, 0], omega[b, 1], omega[b, 2]
        w0, w1, w2 = wb0 - wa0, wb1 - wa1, wb2 - wa2
        for i in range(s, e):
            pen[i] = 0.0
            pressure[i] = 0.0
            pforce[i, 0] = 0.0
            pforce[i, 1] = 0.0
            pforce[i, 2] = 0.0
        for r in range(n_regions):
            for c in range(_REG_COLS):
                reg[r, c] = 0.0
            deep[r] = -1
            for c in range(3):
                rforce[ro + r, c] = 0.0
                rcentre[ro + r, c] = 0.0
        if want_jac:
            for r in range(12):
                for c in range(12):
                    jac[p, r, c] = 0.0
                    jacv[p, r, c] = 0.0
        if jac_on and mode != PATCH:
            for t in range(_N_SUMS):
                for r in range(3):
                    for c in range(3):
                        sums[t, r, c] = 0.0
        # Sums of f and of (x − p_B)×f over the applied forces give the wrench of both bodies;
        # fr = Σf·(x − p_B) for the Jacobian.
        fs0 = fs1 = fs2 = 0.0
        ts0 = ts1 = ts2 = 0.0
        fr = 0.0

        # One pass over the pair's points, scalar code: element and foundation modes apply each
        # point's force (and add its Jacobian sums) at once; patch mode packs the penetrating,
        # facing points into ``pt`` (m of them) for the region pass.
        m = 0
        for i in range(s, e):
            s0, s1, s2 = points[i, 0], points[i, 1], points[i, 2]
            x0 = pb0 + rb00 * s0 + rb01 * s1 + rb02 * s2
            x1 = pb1 + rb10 * s0 + rb11 * s1 + rb12 * s2
            x2 = pb2 + rb20 * s0 + rb21 * s1 + rb22 * s2
            r0, r1, r2 = x0 - pa0, x1 - pa1, x2 - pa2
            d, ci, cj, ck, tx, ty, tz, tgx, tgy, tgz = _trilinear(
                grid, start, nx, ny, nz, o0, o1, o2, inv_h, band,
                ra00 * r0 + ra10 * r1 + ra20 * r2,
                ra01 * r0 + ra11 * r1 + ra21 * r2,
                ra02 * r0 + ra12 * r1 + ra22 * r2)
            if d >= 0.0:
                continue
            gx, gy, gz, hxx, hyy, hzz, hxy, hxz, hyz = _direction(
                grid, start, nx, ny, nz, inv_h, ci, cj, ck, tx, ty, tz)
            G0 = ra00 * gx + ra01 * gy + ra02 * gz
            G1 = ra10 * gx + ra11 * gy + ra12 * gz
            G2 = ra20 * gx + ra21 * gy + ra22 * gz
            gn = np.sqrt(G0 * G0 + G1 * G1 + G2 * G2)
            if gn < 1e-12:  # clamped deep region: no direction to push along
                continue
            n0, n1, n2 = G0 / gn, G1 / gn, G2 / gn
            q0, q1, q2 = normals[i, 0], normals[i, 1], normals[i, 2]
            facing = ((rb00 * q0 + rb01 * q1 + rb02 * q2) * n0
                      + (rb10 * q0 + rb11 * q1 + rb12 * q2) * n1
                      + (rb20 * q0 + rb21 * q1 + rb22 * q2) * n2)
            if facing >= 0.0:
                continue
            # Fade a point in as its normal turns to face the other surface, instead of
            # switching a penetrating point on at facing = 0 (a force jump Newton cannot cross).
            # The Jacobian treats the weight as constant: exact wherever facing < -FACING_BAND.
            fade = 1.0
            if facing > -FACING_BAND:
                sf = -facing / FACING_BAND
                fade = sf * sf * (3.0 - 2.0 * sf)
            b0, b1, b2 = x0 - pb0, x1 - pb1, x2 - pb2
            v0 = vb0 + wb1 * b2 - wb2 * b1 - (va0 + wa1 * r2 - wa2 * r1)
            v1 = vb1 + wb2 * b0 - wb0 * b2 - (va1 + wa2 * r0 - wa0 * r2)
            v2 = vb2 + wb0 * b1 - wb1 * b0 - (va2 + wa0 * r1 - wa1 * r0)
            delta = -d * fade
            rate = -(G0 * v0 + G1 * v1 + G2 * v2) * fade
            pen[i] = delta
            if mode == PATCH:
                act[m] = i
                pt[m, _X], pt[m, _X + 1], pt[m, _X + 2] = x0, x1, x2
                pt[m, _G], pt[m, _G + 1], pt[m, _G + 2] = G0, G1, G2
                pt[m, _GT] = ra00 * tgx + ra01 * tgy + ra02 * tgz
                pt[m, _GT + 1] = ra10 * tgx + ra11 * tgy + ra12 * tgz
                pt[m, _GT + 2] = ra20 * tgx + ra21 * tgy + ra22 * tgz
                pt[m, _N], pt[m, _N + 1], pt[m, _N + 2] = n0, n1, n2
                pt[m, _VR], pt[m, _VR + 1], pt[m, _VR + 2] = v0, v1, v2
                pt[m, _H], pt[m, _H + 1], pt[m, _H + 2] = hxx, hyy, hzz
                pt[m, _H + 3], pt[m, _H + 4], pt[m, _H + 5] = hxy, hxz, hyz
                pt[m, _GN] = gn
                pt[m, _DEL] = delta
                pt[m, _RATE] = rate
                m += 1
                continue
            if mode == ELEMENT:
                F, Fd, Fr = _hertz(delta, rate, k, expo, bmax, dmax, jac_on)
            else:
                F, Fd, Fr = _foundation(delta, rate, areas[i], kef[i], cef, dmax)
            if F == 0.0:
                continue
            r = labels[i]
            f0, f1, f2 = F * n0, F * n1, F * n2
            pforce[i, 0], pforce[i, 1], pforce[i, 2] = f0, f1, f2
            pressure[i] = F / areas[i]
            rforce[ro + r, 0] += f0
            rforce[ro + r, 1] += f1
            rforce[ro + r, 2] += f2
            rcentre[ro + r, 0] += F * x0
            rcentre[ro + r, 1] += F * x1
            rcentre[ro + r, 2] += F * x2
            reg[r, _RW] += F
            fs0 += f0
            fs1 += f1
            fs2 += f2
            ts0 += b1 * f2 - b2 * f1
            ts1 += b2 * f0 - b0 * f2
            ts2 += b0 * f1 - b1 * f0
            if jac_on:
                _point_sums(sums, scr, rot, a, moving_a, moving_b, F, Fd, Fr, gn, n0, n1, n2,
                            G0, G1, G2, v0, v1, v2, hxx, hyy, hzz, hxy, hxz, hyz, b0, b1, b2,
                            w0, w1, w2)
                fr += f0 * b0 + f1 * b1 + f2 * b2

        if mode != PATCH:
            for r in range(n_regions):
                for c in range(3):
                    rcentre[ro + r, c] = (rcentre[ro + r, c] / reg[r, _RW] if reg[r, _RW] > 0.0
                                          else np.nan)
            if jac_on:
                _assemble_point_sums(sums, fr, fs0, fs1, fs2, pb0 - pa0, pb1 - pa1, pb2 - pa2,
                                     wa0, wa1, wa2, moving_a, moving_b, jac, jacv, p, scr)
        else:
            # PATCH: region sums over the penetrating points, then one force per region.
            for j in range(m):
                r = labels[act[j]]
                delta = pt[j, _DEL]
                reg[r, _RW] += delta
                for c in range(3):
                    rcentre[ro + r, c] += delta * pt[j, _X + c]
                    reg[r, _RN + c] += delta * pt[j, _N + c]
                if delta > reg[r, _RDEL]:
                    reg[r, _RDEL] = delta
                    deep[r] = j
            _soft_depth(pt, act, m, labels, n_regions, reg, deep)
            for r in range(n_regions):
                if deep[r] >= 0:
                    for c in range(3):
                        rcentre[ro + r, c] /= reg[r, _RW]
                    nn = np.sqrt(reg[r, _RN] ** 2 + reg[r, _RN + 1] ** 2 + reg[r, _RN + 2] ** 2)
                    reg[r, _RNN] = nn
                    for c in range(3):
                        reg[r, _RN + c] /= nn
                    reg[r, _RF], reg[r, _RFD], reg[r, _RFR] = _hertz(
                        reg[r, _RDEL], reg[r, _RRATE], k, expo, bmax, dmax, jac_on)
                if reg[r, _RF] == 0.0:
                    for c in range(3):
                        rcentre[ro + r, c] = np.nan
                    continue
                F = reg[r, _RF]
                f0, f1, f2 = F * reg[r, _RN], F * reg[r, _RN + 1], F * reg[r, _RN + 2]
                rforce[ro + r, 0], rforce[ro + r, 1], rforce[ro + r, 2] = f0, f1, f2
                b0 = rcentre[ro + r, 0] - pb0
                b1 = rcentre[ro + r, 1] - pb1
                b2 = rcentre[ro + r, 2] - pb2
                fs0 += f0
                fs1 += f1
                fs2 += f2
                ts0 += b1 * f2 - b2 * f1
                ts1 += b2 * f0 - b0 * f2
                ts2 += b0 * f1 - b1 * f0
            for j in range(m):
                i = act[j]
                r = labels[i]
                if reg[r, _RF] > 0.0:
                    share = reg[r, _RF] * pt[j, _DEL] / reg[r, _RW]
                    for c in range(3):
                        pforce[i, c] = share * reg[r, _RN + c]
                    pressure[i] = share / areas[i]
            if jac_on:
                _patch_jacobian(pt, act, m, labels, n_regions, reg, psums, pvecs, rcentre,
                                ro, pos, rot, omega, a, b, moving_a, moving_b, jac, jacv, p,
                                scr, cols, rows)

        # T_A = −Σ(x − p_A)×f = −(Σ(x − p_B)×f + (p_B − p_A)×F_B): summed about p_B, not the
        # global origin, so no large moments cancel.
        d0, d1, d2 = pb0 - pa0, pb1 - pa1, pb2 - pa2
        wrench[p, 0], wrench[p, 1], wrench[p, 2] = -fs0, -fs1, -fs2
        wrench[p, 3] = -(ts0 + d1 * fs2 - d2 * fs1)
        wrench[p, 4] = -(ts1 + d2 * fs0 - d0 * fs2)
        wrench[p, 5] = -(ts2 + d0 * fs1 - d1 * fs0)
        wrench[p, 6], wrench[p, 7], wrench[p, 8] = fs0, fs1, fs2
        wrench[p, 9], wrench[p, 10], wrench[p, 11] = ts0, ts1, ts2
        ro += n_regions


@njit(cache=True, fastmath=False)
def evaluate_kernel_work(values, origin, inv_h, band, points, normals, areas, labels, n_regions,
                         pa, Ra, pb, Rb, va, wa, vb, wb, mode, k, expo, bmax, dmax, kef, cef,
                         want_jac, work):
    """:func:`evaluate_kernel` with the caller's :func:`make_workspace` (e.g. one kept per
    contact object): allocates only the returned arrays and the one-pair tables."""
    npts = points.shape[0]
    pos = np.empty((2, 3))
    rot = np.empty((2, 3, 3))
    vel = np.empty((2, 3))
    omega = np.empty((2, 3))
    for i in range(3):
        pos[0, i], pos[1, i] = pa[i], pb[i]
        vel[0, i], vel[1, i] = va[i], vb[i]
        omega[0, i], omega[1, i] = wa[i], wb[i]
        for j in range(3):
            rot[0, i, j], rot[1, i, j] = Ra[i, j], Rb[i, j]
    pair_int = np.empty((1, _INT_COLS), dtype=np.int64)
    pair_int[0, _TA], pair_int[0, _TB], pair_int[0, _TMA], pair_int[0, _TMB] = 0, 1, 1, 1
    pair_int[0, _TMODE], pair_int[0, _TNREG], pair_int[0, _TSTART] = mode, n_regions, 0
    pair_int[0, _TNX], pair_int[0, _TNY], pair_int[0, _TNZ] = values.shape
    pair_float = np.empty((1, _FLOAT_COLS))
    for i in range(3):
        pair_float[0, _TO + i] = origin[i]
    pair_float[0, _TIH], pair_float[0, _TBAND], pair_float[0, _TK] = inv_h, band, k
    pair_float[0, _TEXP], pair_float[0, _TBMAX], pair_float[0, _TDMAX] = expo, bmax, dmax
    pair_float[0, _TCEF] = cef
    offsets = np.empty(2, dtype=np.int64)
    offsets[0], offsets[1] = 0, npts
    wrench = np.empty((1, 12))
    pen = np.empty(npts)
    pressure = np.empty(npts)
    pforce = np.empty((npts, 3))
    rforce = np.empty((n_regions, 3))
    rcentre = np.empty((n_regions, 3))
    jac = np.zeros((1, 12, 12))
    jacv = np.zeros((1, 12, 12))
    evaluate_pairs(values.reshape(-1), pair_int, pair_float, offsets, points, normals, areas,
                   labels, kef, pos, rot, vel, omega, want_jac, work, wrench, pen, pressure,
                   pforce, rforce, rcentre, jac, jacv)
    return wrench[0], pen, pressure, pforce, rforce, rcentre, jac[0], jacv[0]


@njit(cache=True, fastmath=False)
def evaluate_kernel(values, origin, inv_h, band, points, normals, areas, labels, n_regions,
                    pa, Ra, pb, Rb, va, wa, vb, wb, mode, k, expo, bmax, dmax, kef, cef,
                    want_jac):
    """Contact of B's points with A's SDF.

    ``values, origin, inv_h, band``: the SDF grid; ``points, normals`` (N, 3) in B's frame,
    ``areas`` (N,) [mm²], ``labels`` (N,) region 0..n_regions−1; poses and velocities as in the
    module docstring; ``mode`` PATCH/ELEMENT/ELASTIC_FOUNDATION; Hertz k [N/mm^n], n, B_max
    [N·s/mm], d_max [mm] (also the ramp depth of the foundation damping); ``kef`` (N,) foundation
    stiffness M/h per point [N/mm³]; ``cef`` foundation damping [MPa·s/mm]. Returns
    (wrench (12,) = F_A, T_A, F_B, T_B; penetration (N,) [mm]; pressure (N,) [MPa];
    point_force (N, 3) on B [N]; region_force (R, 3) on B; region_centre (R, 3) [mm] (NaN where a
    region carries no force); jac (12, 12); jac_vel (12, 12)) — see the module docstring.

    Allocates its work buffers (only patch mode needs per-point ones); repeated callers keep a
    :func:`make_workspace` for :func:`evaluate_kernel_work`, or batch pairs in
    :func:`evaluate_pairs`.
    """
    work = make_workspace(points.shape[0] if mode == PATCH else 1, n_regions)
    return evaluate_kernel_work(values, origin, inv_h, band, points, normals, areas, labels,
                                n_regions, pa, Ra, pb, Rb, va, wa, vb, wb, mode, k, expo, bmax,
                                dmax, kef, cef, want_jac, work)


def pair_tables(kernel_args, pair_a, pair_b, moving_a, moving_b):
    """The pair-dependent arguments of :func:`evaluate_pairs` for the contacts whose
    :func:`evaluate_kernel` arguments (pose and velocity entries ignored) are ``kernel_args``,
    body A of pair p being body ``pair_a[p]`` of the state arrays (moving if ``moving_a[p]``),
    B likewise: ``(grid, pair_int, pair_float, offsets, points, normals, areas, labels, kef)``.

    Grids shared by several contacts (the same array, or equal arrays: e.g. the femoral SDF of
    every femoral contact) are stored once in ``grid``.
    """
    grids, starts, pair_int, pair_float = [], [], [], []
    size = 0
    for args, a, b, ma, mb in zip(kernel_args, pair_a, pair_b, moving_a, moving_b):
        values = np.ascontiguousarray(args[0], dtype=np.float32)
        for j, g in enumerate(grids):
            if g is values or (g.shape == values.shape and np.array_equal(g, values)):
                start = starts[j]
                break
        else:
            grids.append(values)
            starts.append(size)
            start = size
            size += values.size
        nx, ny, nz = values.shape
        pair_int.append((a, b, int(bool(ma)), int(bool(mb)), args[17], args[8], start, nx, ny,
                         nz))
        origin = np.asarray(args[1], dtype=np.float64).reshape(3)
        pair_float.append((*origin, args[2], args[3], args[18], args[19], args[20], args[21],
                           args[23]))
    flat = (np.concatenate([g.ravel() for g in grids]) if grids
            else np.zeros(8, dtype=np.float32))

    def cat(j, width, dtype=np.float64):
        if not kernel_args:
            return np.zeros((0,) + width, dtype=dtype)
        return np.ascontiguousarray(np.concatenate([a[j] for a in kernel_args]), dtype=dtype)

    offsets = np.concatenate([[0], np.cumsum([len(a[4]) for a in kernel_args])])
    return (np.ascontiguousarray(flat, dtype=np.float32),
            np.array(pair_int, dtype=np.int64).reshape(-1, _INT_COLS),
            np.array(pair_float, dtype=np.float64).reshape(-1, _FLOAT_COLS),
            offsets.astype(np.int64), cat(4, (3,)), cat(5, (3,)), cat(6, ()),
            cat(7, (), np.int64), cat(22, ()))
