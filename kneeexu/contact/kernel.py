"""Compiled (numba) contact kernel: B's surface points against the SDF of A's surface.

Units: mm, N, s, MPa (N/mm²); poses: position [mm] and rotation matrix (body → global);
velocities: linear [mm/s] of the body's reference point, angular [rad/s], both in global.

Per point i (s_i in B's frame): x = p_B + R_B s_i (global), x_A = R_Aᵀ(x − p_A), d = φ(x_A) the
trilinear SDF, G = R_A ∇φ its global gradient, n = G/|G| the contact normal (out of A, towards
B). Penetration δ = −d where d < 0; its rate δ̇ = −G·v_rel (positive while approaching), with
v_rel = (v_B + ω_B×(x − p_B)) − (v_A + ω_A×(x − p_A)) the velocity of B's material point
relative to A's coincident point; with the unnormalised G this is the exact time derivative of δ.
A point counts only if B's surface faces A there (R_B n_i · n < 0), so a closed B shell does not
touch with its back side. The force on B is +f along n at x, the one on A is −f at the same x, so
action equals reaction about any point.

Modes (the per-point force F ≥ 0; laws as kneeexu.tissues):
  ELEMENT (1): each point is a Hertz contact, F_i = kδ_iⁿ + B(δ_i)δ̇_i.
  ELASTIC_FOUNDATION (2): F_i = A_i·p_i, p_i = K_i·δ_i + c·S(δ_i)·δ̇_i, K_i = M/h_i with
    M = E(1−ν)/((1+ν)(1−2ν)) and h_i the (per-point) layer thickness; S the cubic step over d_max.
  PATCH (0): one Hertz force per region label (Adams style): δ_r = max δ_i over the region, δ̇_r
    the rate at that deepest point, F_r = kδ_rⁿ + B(δ_r)δ̇_r along the δ-weighted mean normal,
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
the exact derivatives of what this kernel computes (the trilinear field's mixed second
derivatives give the rotation of the normal, and δ̇'s dependence on the pose is included), except
where the computation itself is not differentiable: a point entering or leaving contact, the F ≥ 0
clamp, the grid-cell boundaries, and in PATCH mode a change of the deepest point. Nothing is
neglected because the normal's rotation is not small: 7–30 % of the largest entry in the tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit

PATCH, ELEMENT, ELASTIC_FOUNDATION = 0, 1, 2
MODES = {"patch": PATCH, "element": ELEMENT, "elastic_foundation": ELASTIC_FOUNDATION}


@njit(cache=True, fastmath=False, inline="always")
def _trilinear(values, origin, inv_h, band, x, y, z):
    """(d, gx, gy, gz, hxy, hxz, hyz) at (x, y, z); see sdf.trilinear_numpy (same operations)."""
    nx, ny, nz = values.shape
    fx = (x - origin[0]) * inv_h
    fy = (y - origin[1]) * inv_h
    fz = (z - origin[2]) * inv_h
    if not (fx >= 0.0 and fx <= nx - 1 and fy >= 0.0 and fy <= ny - 1
            and fz >= 0.0 and fz <= nz - 1):
        return band, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    i = min(int(np.floor(fx)), nx - 2)
    j = min(int(np.floor(fy)), ny - 2)
    k = min(int(np.floor(fz)), nz - 2)
    tx, ty, tz = fx - i, fy - j, fz - k
    c000 = np.float64(values[i, j, k])
    c001 = np.float64(values[i, j, k + 1])
    c010 = np.float64(values[i, j + 1, k])
    c011 = np.float64(values[i, j + 1, k + 1])
    c100 = np.float64(values[i + 1, j, k])
    c101 = np.float64(values[i + 1, j, k + 1])
    c110 = np.float64(values[i + 1, j + 1, k])
    c111 = np.float64(values[i + 1, j + 1, k + 1])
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
    hxy = (e10 - e00) + tz * ((e11 - e01) - (e10 - e00))
    hxz = ex1 - ex0
    hyz = (c11 - c01) - (c10 - c00)
    ih2 = inv_h * inv_h
    return d, gx * inv_h, gy * inv_h, gz * inv_h, hxy * ih2, hxz * ih2, hyz * ih2


@njit(cache=True, fastmath=False, inline="always")
def _hertz(delta, rate, k, expo, bmax, dmax):
    """(F [N], dF/dδ [N/mm], dF/dδ̇ [N·s/mm]) of kδⁿ + B(δ)δ̇, δ > 0; zeros where clamped."""
    s = delta / dmax
    if s >= 1.0:
        step, dstep = 1.0, 0.0
    else:
        step, dstep = s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / dmax
    f = k * delta ** expo + bmax * step * rate
    if f <= 0.0:
        return 0.0, 0.0, 0.0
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


# Explicit signatures on the helpers called with constant arguments: otherwise numba compiles one
# copy per literal value (seconds of extra cold-start time).
_M = "float64[:, ::1]"
_V = "float64[::1]"


@njit(f"void({_M}, int64, float64, float64, float64, float64)", cache=True, fastmath=False)
def _skew_into(out, col, v0, v1, v2, sign):
    """out[:, col:col+3] += sign·[v]× (the matrix of v × ·)."""
    out[0, col + 1] += -sign * v2
    out[0, col + 2] += sign * v1
    out[1, col + 0] += sign * v2
    out[1, col + 2] += -sign * v0
    out[2, col + 0] += -sign * v1
    out[2, col + 1] += sign * v0


@njit(f"void(float64, float64, float64, {_M}, {_M}, int64, float64)", cache=True,
      fastmath=False)
def _cross_rows(v0, v1, v2, m, out, row, sign):
    """out[row:row+3, :] += sign·(v × m) column by column (= sign·[v]× m)."""
    for c in range(m.shape[1]):
        out[row + 0, c] += sign * (v1 * m[2, c] - v2 * m[1, c])
        out[row + 1, c] += sign * (v2 * m[0, c] - v0 * m[2, c])
        out[row + 2, c] += sign * (v0 * m[1, c] - v1 * m[0, c])


@njit(cache=True, fastmath=False)
def _point_derivs(x, pa, pb, Ra, G, hm, vrel, wa, wb, dX, dG, ddelta, drate, dV, Hg):
    """Pose derivatives (columns u_A, θ_A, u_B, θ_B) of one point's geometry.

    dX (3,12): R_A·dx_A/dq, i.e. the change of the point relative to A, in global;
    dG (3,12): of the global gradient G; ddelta (12,): of δ; drate (12,): of δ̇ (velocities held).
    dV (3,12) and Hg (3,3) are work arrays. Explicit loops, not ``@``: numba's matmul costs
    seconds of compile time for 3×3 products.
    """
    for a in range(3):
        for c in range(12):
            dX[a, c] = 0.0
            dV[a, c] = 0.0
        dX[a, a] = -1.0
        dX[a, 6 + a] = 1.0
    _skew_into(dX, 3, x[0] - pa[0], x[1] - pa[1], x[2] - pa[2], 1.0)
    _skew_into(dX, 9, x[0] - pb[0], x[1] - pb[1], x[2] - pb[2], -1.0)
    # Global Hessian R_A H R_Aᵀ of the trilinear field (H has a zero diagonal in A's frame).
    for a in range(3):
        for b in range(3):
            Hg[a, b] = (hm[0] * (Ra[a, 0] * Ra[b, 1] + Ra[a, 1] * Ra[b, 0])
                        + hm[1] * (Ra[a, 0] * Ra[b, 2] + Ra[a, 2] * Ra[b, 0])
                        + hm[2] * (Ra[a, 1] * Ra[b, 2] + Ra[a, 2] * Ra[b, 1]))
    for a in range(3):
        for c in range(12):
            dG[a, c] = Hg[a, 0] * dX[0, c] + Hg[a, 1] * dX[1, c] + Hg[a, 2] * dX[2, c]
    _skew_into(dG, 3, G[0], G[1], G[2], -1.0)  # rotating A rotates its gradient: dG/dθ_A += −[G]×
    # Pose derivative of v_rel with the body velocities held.
    _skew_into(dV, 0, wa[0], wa[1], wa[2], 1.0)
    _skew_into(dV, 6, wa[0], wa[1], wa[2], -1.0)
    w0, w1, w2 = wb[0] - wa[0], wb[1] - wa[1], wb[2] - wa[2]
    for c in range(9, 12):  # (ω_B − ω_A) × (−[r_b]× e)
        dV[0, c] += w1 * dX[2, c] - w2 * dX[1, c]
        dV[1, c] += w2 * dX[0, c] - w0 * dX[2, c]
        dV[2, c] += w0 * dX[1, c] - w1 * dX[0, c]
    for c in range(12):
        ddelta[c] = -(G[0] * dX[0, c] + G[1] * dX[1, c] + G[2] * dX[2, c])
        drate[c] = -(vrel[0] * dG[0, c] + vrel[1] * dG[1, c] + vrel[2] * dG[2, c]
                     + G[0] * dV[0, c] + G[1] * dV[1, c] + G[2] * dV[2, c])


@njit(cache=True, fastmath=False)
def _unit_derivative(n, norm, dv, out):
    """out = (I − n nᵀ)/|v| · dv: the derivative of n = v/|v|."""
    for c in range(dv.shape[1]):
        s = n[0] * dv[0, c] + n[1] * dv[1, c] + n[2] * dv[2, c]
        for a in range(3):
            out[a, c] = (dv[a, c] - n[a] * s) / norm


@njit(f"void({_M}, {_V}, {_V}, {_V}, {_V}, {_M}, {_M}, boolean, {_M}, {_M})", cache=True,
      fastmath=False)
def _add_wrench_jacobian(jac, f, at, pa, pb, dat, df, poses, dra, drb):
    """Add the derivative of the wrench of force f on B at ``at`` (−f on A at ``at``), given
    d(at)/dq (3,12) and df/dq (3,12), to ``jac``.

    T_A = −(at − p_A)×f, T_B = (at − p_B)×f. For pose columns (``poses``) p_A moves with u_A and
    p_B with u_B; for velocity columns the reference points stay. dra, drb: (3,12) work arrays.
    """
    for a in range(3):
        for c in range(12):
            dra[a, c] = dat[a, c]
            drb[a, c] = dat[a, c]
            jac[a, c] -= df[a, c]
            jac[6 + a, c] += df[a, c]
        if poses:
            dra[a, a] -= 1.0
            drb[a, 6 + a] -= 1.0
    # d(r×f) = −f×dr + r×df
    _cross_rows(f[0], f[1], f[2], dra, jac, 3, 1.0)
    _cross_rows(at[0] - pa[0], at[1] - pa[1], at[2] - pa[2], df, jac, 3, -1.0)
    _cross_rows(f[0], f[1], f[2], drb, jac, 9, -1.0)
    _cross_rows(at[0] - pb[0], at[1] - pb[1], at[2] - pb[2], df, jac, 9, 1.0)


@njit(cache=True, fastmath=False)
def _accumulate_point_jacobian(jac, jacv, x, n, gn, F, Fd, Fr, pa, pb, dX, dG, ddel, drate):
    """Add one point force's pose and velocity Jacobians (f = F·n at x on B, −f on A)."""
    n0, n1, n2 = n[0], n[1], n[2]
    f0, f1, f2 = F * n0, F * n1, F * n2
    a0, a1, a2 = x[0] - pa[0], x[1] - pa[1], x[2] - pa[2]
    b0, b1, b2 = x[0] - pb[0], x[1] - pb[1], x[2] - pb[2]
    for c in range(12):
        # df = n·(F_δ dδ + F_δ̇ dδ̇) + F·dn, dn = (I − n nᵀ) dG / |G|
        s = (n0 * dG[0, c] + n1 * dG[1, c] + n2 * dG[2, c])
        g = Fd * ddel[c] + Fr * drate[c]
        d0 = n0 * g + F * (dG[0, c] - n0 * s) / gn
        d1 = n1 * g + F * (dG[1, c] - n1 * s) / gn
        d2 = n2 * g + F * (dG[2, c] - n2 * s) / gn
        # d(x)/dq: columns u_B (identity) and θ_B (−[r_b]×, = dX there); zero for A's columns.
        if c < 6:
            x0 = x1 = x2 = 0.0
        elif c < 9:
            x0 = 1.0 if c == 6 else 0.0
            x1 = 1.0 if c == 7 else 0.0
            x2 = 1.0 if c == 8 else 0.0
        else:
            x0, x1, x2 = dX[0, c], dX[1, c], dX[2, c]
        # Lever arms r_a = x − p_A (p_A moves with u_A), r_b = x − p_B (p_B moves with u_B).
        ra0 = x0 - (1.0 if c == 0 else 0.0)
        ra1 = x1 - (1.0 if c == 1 else 0.0)
        ra2 = x2 - (1.0 if c == 2 else 0.0)
        rb0 = x0 - (1.0 if c == 6 else 0.0)
        rb1 = x1 - (1.0 if c == 7 else 0.0)
        rb2 = x2 - (1.0 if c == 8 else 0.0)
        jac[0, c] -= d0
        jac[1, c] -= d1
        jac[2, c] -= d2
        jac[6, c] += d0
        jac[7, c] += d1
        jac[8, c] += d2
        # T_A = −r_a×f: dT_A = f×dr_a − r_a×df;  T_B = r_b×f: dT_B = −f×dr_b + r_b×df
        jac[3, c] += (f1 * ra2 - f2 * ra1) - (a1 * d2 - a2 * d1)
        jac[4, c] += (f2 * ra0 - f0 * ra2) - (a2 * d0 - a0 * d2)
        jac[5, c] += (f0 * ra1 - f1 * ra0) - (a0 * d1 - a1 * d0)
        jac[9, c] += -(f1 * rb2 - f2 * rb1) + (b1 * d2 - b2 * d1)
        jac[10, c] += -(f2 * rb0 - f0 * rb2) + (b2 * d0 - b0 * d2)
        jac[11, c] += -(f0 * rb1 - f1 * rb0) + (b0 * d1 - b1 * d0)
        # Velocities enter through δ̇ only, and ∂δ̇/∂(v, ω) = ∂δ/∂q: df = n·F_δ̇·dδ.
        v = Fr * ddel[c]
        v0, v1, v2 = n0 * v, n1 * v, n2 * v
        jacv[0, c] -= v0
        jacv[1, c] -= v1
        jacv[2, c] -= v2
        jacv[6, c] += v0
        jacv[7, c] += v1
        jacv[8, c] += v2
        jacv[3, c] -= a1 * v2 - a2 * v1
        jacv[4, c] -= a2 * v0 - a0 * v2
        jacv[5, c] -= a0 * v1 - a1 * v0
        jacv[9, c] += b1 * v2 - b2 * v1
        jacv[10, c] += b2 * v0 - b0 * v2
        jacv[11, c] += b0 * v1 - b1 * v0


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
    """
    npts = points.shape[0]
    pen = np.zeros(npts)
    pressure = np.zeros(npts)
    pforce = np.zeros((npts, 3))
    rforce = np.zeros((n_regions, 3))
    rcentre = np.zeros((n_regions, 3))
    rweight = np.zeros(n_regions)
    jac = np.zeros((12, 12))
    jacv = np.zeros((12, 12))

    # Pass 1, all points, scalar code only: a helper call with array arguments costs ~150 ns of
    # reference counting, ten times a distance lookup. Penetrating, facing points are packed
    # into the compact arrays below (m of them).
    act = np.empty(npts, dtype=np.int64)
    X = np.empty((npts, 3))
    GG = np.empty((npts, 3))
    NN = np.empty((npts, 3))
    VR = np.empty((npts, 3))
    HM = np.empty((npts, 3))
    GN = np.empty(npts)
    DEL = np.empty(npts)
    RATE = np.empty(npts)
    m = 0
    for i in range(npts):
        s0, s1, s2 = points[i, 0], points[i, 1], points[i, 2]
        x0 = pb[0] + Rb[0, 0] * s0 + Rb[0, 1] * s1 + Rb[0, 2] * s2
        x1 = pb[1] + Rb[1, 0] * s0 + Rb[1, 1] * s1 + Rb[1, 2] * s2
        x2 = pb[2] + Rb[2, 0] * s0 + Rb[2, 1] * s1 + Rb[2, 2] * s2
        r0, r1, r2 = x0 - pa[0], x1 - pa[1], x2 - pa[2]
        d, gx, gy, gz, hxy, hxz, hyz = _trilinear(
            values, origin, inv_h, band,
            Ra[0, 0] * r0 + Ra[1, 0] * r1 + Ra[2, 0] * r2,
            Ra[0, 1] * r0 + Ra[1, 1] * r1 + Ra[2, 1] * r2,
            Ra[0, 2] * r0 + Ra[1, 2] * r1 + Ra[2, 2] * r2)
        if d >= 0.0:
            continue
        G0 = Ra[0, 0] * gx + Ra[0, 1] * gy + Ra[0, 2] * gz
        G1 = Ra[1, 0] * gx + Ra[1, 1] * gy + Ra[1, 2] * gz
        G2 = Ra[2, 0] * gx + Ra[2, 1] * gy + Ra[2, 2] * gz
        gn = np.sqrt(G0 * G0 + G1 * G1 + G2 * G2)
        if gn < 1e-12:  # clamped deep region: no direction to push along
            continue
        n0, n1, n2 = G0 / gn, G1 / gn, G2 / gn
        q0, q1, q2 = normals[i, 0], normals[i, 1], normals[i, 2]
        facing = ((Rb[0, 0] * q0 + Rb[0, 1] * q1 + Rb[0, 2] * q2) * n0
                  + (Rb[1, 0] * q0 + Rb[1, 1] * q1 + Rb[1, 2] * q2) * n1
                  + (Rb[2, 0] * q0 + Rb[2, 1] * q1 + Rb[2, 2] * q2) * n2)
        if facing >= 0.0:
            continue
        b0, b1, b2 = x0 - pb[0], x1 - pb[1], x2 - pb[2]
        v0 = vb[0] + wb[1] * b2 - wb[2] * b1 - (va[0] + wa[1] * r2 - wa[2] * r1)
        v1 = vb[1] + wb[2] * b0 - wb[0] * b2 - (va[1] + wa[2] * r0 - wa[0] * r2)
        v2 = vb[2] + wb[0] * b1 - wb[1] * b0 - (va[2] + wa[0] * r1 - wa[1] * r0)
        act[m] = i
        X[m, 0], X[m, 1], X[m, 2] = x0, x1, x2
        GG[m, 0], GG[m, 1], GG[m, 2] = G0, G1, G2
        NN[m, 0], NN[m, 1], NN[m, 2] = n0, n1, n2
        VR[m, 0], VR[m, 1], VR[m, 2] = v0, v1, v2
        HM[m, 0], HM[m, 1], HM[m, 2] = hxy, hxz, hyz
        GN[m] = gn
        DEL[m] = -d
        RATE[m] = -(G0 * v0 + G1 * v1 + G2 * v2)
        pen[i] = -d
        m += 1

    # Sums of f and of (x − p_B)×f over the applied forces give the wrench of both bodies.
    fs0 = fs1 = fs2 = 0.0
    ts0 = ts1 = ts2 = 0.0
    # Jacobian work arrays.
    dX = np.zeros((3, 12))
    dG = np.zeros((3, 12))
    ddel = np.zeros(12)
    drate = np.zeros(12)
    dn = np.zeros((3, 12))
    df = np.zeros((3, 12))
    dfv = np.zeros((3, 12))
    zero3 = np.zeros((3, 12))
    w1 = np.zeros((3, 12))
    w2 = np.zeros((3, 12))
    dV = np.zeros((3, 12))
    Hg = np.zeros((3, 3))
    f = np.empty(3)

    if mode != PATCH:
        for j in range(m):
            i = act[j]
            if mode == ELEMENT:
                F, Fd, Fr = _hertz(DEL[j], RATE[j], k, expo, bmax, dmax)
            else:
                F, Fd, Fr = _foundation(DEL[j], RATE[j], areas[i], kef[i], cef, dmax)
            if F == 0.0:
                continue
            r = labels[i]
            f0, f1, f2 = F * NN[j, 0], F * NN[j, 1], F * NN[j, 2]
            pforce[i, 0], pforce[i, 1], pforce[i, 2] = f0, f1, f2
            pressure[i] = F / areas[i]
            rforce[r, 0] += f0
            rforce[r, 1] += f1
            rforce[r, 2] += f2
            rcentre[r, 0] += F * X[j, 0]
            rcentre[r, 1] += F * X[j, 1]
            rcentre[r, 2] += F * X[j, 2]
            rweight[r] += F
            b0, b1, b2 = X[j, 0] - pb[0], X[j, 1] - pb[1], X[j, 2] - pb[2]
            fs0 += f0
            fs1 += f1
            fs2 += f2
            ts0 += b1 * f2 - b2 * f1
            ts1 += b2 * f0 - b0 * f2
            ts2 += b0 * f1 - b1 * f0
            if want_jac:
                _point_derivs(X[j], pa, pb, Ra, GG[j], HM[j], VR[j], wa, wb,
                              dX, dG, ddel, drate, dV, Hg)
                _accumulate_point_jacobian(jac, jacv, X[j], NN[j], GN[j], F, Fd, Fr,
                                           pa, pb, dX, dG, ddel, drate)
        for r in range(n_regions):
            for a in range(3):
                rcentre[r, a] = rcentre[r, a] / rweight[r] if rweight[r] > 0.0 else np.nan
    else:
        # PATCH: region sums over the penetrating points, then one force per region.
        rnormal = np.zeros((n_regions, 3))
        rdeep = np.full(n_regions, -1)
        rdelta = np.zeros(n_regions)
        rrate = np.zeros(n_regions)
        for j in range(m):
            r = labels[act[j]]
            delta = DEL[j]
            rweight[r] += delta
            for a in range(3):
                rcentre[r, a] += delta * X[j, a]
                rnormal[r, a] += delta * NN[j, a]
            if delta > rdelta[r]:
                rdelta[r] = delta
                rrate[r] = RATE[j]
                rdeep[r] = j
        rF = np.zeros(n_regions)
        rFd = np.zeros(n_regions)
        rFr = np.zeros(n_regions)
        rnn = np.zeros(n_regions)
        for r in range(n_regions):
            if rdeep[r] >= 0:
                for a in range(3):
                    rcentre[r, a] /= rweight[r]
                nn = np.sqrt(rnormal[r, 0] ** 2 + rnormal[r, 1] ** 2 + rnormal[r, 2] ** 2)
                rnn[r] = nn
                for a in range(3):
                    rnormal[r, a] /= nn
                rF[r], rFd[r], rFr[r] = _hertz(rdelta[r], rrate[r], k, expo, bmax, dmax)
            if rF[r] == 0.0:
                for a in range(3):
                    rcentre[r, a] = np.nan
                continue
            f0, f1, f2 = rF[r] * rnormal[r, 0], rF[r] * rnormal[r, 1], rF[r] * rnormal[r, 2]
            rforce[r, 0], rforce[r, 1], rforce[r, 2] = f0, f1, f2
            b0, b1, b2 = rcentre[r, 0] - pb[0], rcentre[r, 1] - pb[1], rcentre[r, 2] - pb[2]
            fs0 += f0
            fs1 += f1
            fs2 += f2
            ts0 += b1 * f2 - b2 * f1
            ts1 += b2 * f0 - b0 * f2
            ts2 += b0 * f1 - b1 * f0
        for j in range(m):
            i = act[j]
            r = labels[i]
            if rF[r] > 0.0:
                share = rF[r] * DEL[j] / rweight[r]
                for a in range(3):
                    pforce[i, a] = share * rnormal[r, a]
                pressure[i] = share / areas[i]
        if want_jac:
            # Derivatives of the region sums: centroid, normal sum, deepest point's δ and δ̇.
            dcen = np.zeros((n_regions, 3, 12))
            dnsum = np.zeros((n_regions, 3, 12))
            ddeep = np.zeros((n_regions, 12))
            drdeep = np.zeros((n_regions, 12))
            for j in range(m):
                r = labels[act[j]]
                if rF[r] == 0.0:
                    continue
                nj = NN[j]
                _point_derivs(X[j], pa, pb, Ra, GG[j], HM[j], VR[j], wa, wb,
                              dX, dG, ddel, drate, dV, Hg)
                _unit_derivative(nj, GN[j], dG, dn)
                W = rweight[r]
                delta = DEL[j]
                for a in range(3):
                    for c in range(12):
                        dxc = (1.0 if c == 6 + a else 0.0) + (dX[a, c] if c >= 9 else 0.0)
                        dcen[r, a, c] += (delta * dxc + (X[j, a] - rcentre[r, a]) * ddel[c]) / W
                        dnsum[r, a, c] += delta * dn[a, c] + nj[a] * ddel[c]
                if j == rdeep[r]:
                    for c in range(12):
                        ddeep[r, c] = ddel[c]
                        drdeep[r, c] = drate[c]
            nr = np.empty(3)
            for r in range(n_regions):
                if rF[r] == 0.0:
                    continue
                for a in range(3):
                    nr[a] = rnormal[r, a]
                _unit_derivative(nr, rnn[r], dnsum[r], dn)
                for a in range(3):
                    f[a] = rF[r] * nr[a]
                    for c in range(12):
                        df[a, c] = (nr[a] * (rFd[r] * ddeep[r, c] + rFr[r] * drdeep[r, c])
                                    + rF[r] * dn[a, c])
                        dfv[a, c] = nr[a] * rFr[r] * ddeep[r, c]
                _add_wrench_jacobian(jac, f, rcentre[r], pa, pb, dcen[r], df, True, w1, w2)
                _add_wrench_jacobian(jacv, f, rcentre[r], pa, pb, zero3, dfv, False, w1, w2)

    # T_A = −Σ(x − p_A)×f = −(Σ(x − p_B)×f + (p_B − p_A)×F_B): summed about p_B, not the
    # global origin, so no large moments cancel.
    d0, d1, d2 = pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]
    wrench = np.empty(12)
    wrench[0], wrench[1], wrench[2] = -fs0, -fs1, -fs2
    wrench[3] = -(ts0 + d1 * fs2 - d2 * fs1)
    wrench[4] = -(ts1 + d2 * fs0 - d0 * fs2)
    wrench[5] = -(ts2 + d0 * fs1 - d1 * fs0)
    wrench[6], wrench[7], wrench[8] = fs0, fs1, fs2
    wrench[9], wrench[10], wrench[11] = ts0, ts1, ts2
    return wrench, pen, pressure, pforce, rforce, rcentre, jac, jacv
