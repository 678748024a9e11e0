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
  ELASTIC_FOUNDATION (2): F_i = A_i·p_i, p_i = K_ef·δ_i + c·S(δ_i)·δ̇_i, K_ef = E(1−ν)/((1+ν)(1−2ν)h).
  PATCH (0): one Hertz force per region label (Adams style): δ_r = max δ_i over the region, δ̇_r
    the rate at that deepest point, F_r = kδ_rⁿ + B(δ_r)δ̇_r along the δ-weighted mean normal,
    applied at the δ-weighted centroid c_r = Σδ_i x_i/Σδ_i. Weighting by δ makes c_r and the
    normal continuous as points enter and leave contact (a count-weighted mean would jump). For
    output, F_r is shared among the region's points in proportion to δ_i along the common
    normal; those point forces sum to F_r and have the same moment as F_r at c_r.

Jacobians (want_jac): 12×12 matrices, rows (F_A, T_A, F_B, T_B) (torques about each body's
reference point), columns (u_A, θ_A, u_B, θ_B): a small global translation of a body and a small
global rotation about its reference point; ``jac_vel`` has columns (v_A, ω_A, v_B, ω_B). They are
the exact derivatives of what this kernel computes (the trilinear field's mixed second
derivatives give the rotation of the normal, and δ̇'s dependence on the pose is included), except
where the computation itself is not differentiable: a point entering or leaving contact, the F ≥ 0
clamp, the grid-cell boundaries, and in PATCH mode a change of the deepest point.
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


@njit(cache=True, fastmath=False)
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


@njit(cache=True, fastmath=False)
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


@njit(cache=True, fastmath=False)
def _point_state(values, origin, inv_h, band, s, sn, pa, Ra, pb, Rb, va, wa, vb, wb,
                 x, G, n, vrel, hm):
    """Geometry of one B point into the work arrays x, G, n, v_rel, hm (mixed Hessian, A frame).

    Returns (active, |G|, δ, δ̇). Work arrays instead of fresh ones: this runs for every point
    and an allocation costs as much as the rest of a non-penetrating point's work.
    """
    for a in range(3):
        x[a] = pb[a] + Rb[a, 0] * s[0] + Rb[a, 1] * s[1] + Rb[a, 2] * s[2]
    r0, r1, r2 = x[0] - pa[0], x[1] - pa[1], x[2] - pa[2]
    xl = Ra[0, 0] * r0 + Ra[1, 0] * r1 + Ra[2, 0] * r2
    yl = Ra[0, 1] * r0 + Ra[1, 1] * r1 + Ra[2, 1] * r2
    zl = Ra[0, 2] * r0 + Ra[1, 2] * r1 + Ra[2, 2] * r2
    d, gx, gy, gz, hxy, hxz, hyz = _trilinear(values, origin, inv_h, band, xl, yl, zl)
    if d >= 0.0:
        return False, 0.0, 0.0, 0.0
    for a in range(3):
        G[a] = Ra[a, 0] * gx + Ra[a, 1] * gy + Ra[a, 2] * gz
    gn = np.sqrt(G[0] * G[0] + G[1] * G[1] + G[2] * G[2])
    if gn < 1e-12:  # clamped deep region: no direction to push along
        return False, 0.0, 0.0, 0.0
    for a in range(3):
        n[a] = G[a] / gn
    facing = 0.0
    for a in range(3):
        facing += (Rb[a, 0] * sn[0] + Rb[a, 1] * sn[1] + Rb[a, 2] * sn[2]) * n[a]
    if facing >= 0.0:
        return False, 0.0, 0.0, 0.0
    rbx, rby, rbz = x[0] - pb[0], x[1] - pb[1], x[2] - pb[2]
    vrel[0] = vb[0] + wb[1] * rbz - wb[2] * rby - (va[0] + wa[1] * r2 - wa[2] * r1)
    vrel[1] = vb[1] + wb[2] * rbx - wb[0] * rbz - (va[1] + wa[2] * r0 - wa[0] * r2)
    vrel[2] = vb[2] + wb[0] * rby - wb[1] * rbx - (va[2] + wa[0] * r1 - wa[1] * r0)
    rate = -(G[0] * vrel[0] + G[1] * vrel[1] + G[2] * vrel[2])
    hm[0], hm[1], hm[2] = hxy, hxz, hyz
    return True, gn, -d, rate


@njit(cache=True, fastmath=False)
def _add_wrench(wrench, f, at, pa, pb):
    """Force f on B at global point ``at`` (−f on A): rows (F_A, T_A, F_B, T_B)."""
    ra0, ra1, ra2 = at[0] - pa[0], at[1] - pa[1], at[2] - pa[2]
    rb0, rb1, rb2 = at[0] - pb[0], at[1] - pb[1], at[2] - pb[2]
    for a in range(3):
        wrench[a] -= f[a]
        wrench[6 + a] += f[a]
    wrench[3] -= ra1 * f[2] - ra2 * f[1]
    wrench[4] -= ra2 * f[0] - ra0 * f[2]
    wrench[5] -= ra0 * f[1] - ra1 * f[0]
    wrench[9] += rb1 * f[2] - rb2 * f[1]
    wrench[10] += rb2 * f[0] - rb0 * f[2]
    wrench[11] += rb0 * f[1] - rb1 * f[0]


@njit(f"void({_M}, {_V}, {_V}, {_V}, {_V}, {_M}, {_M}, boolean, {_M}, {_M})", cache=True,
      fastmath=False)
def _add_wrench_jacobian(jac, f, at, pa, pb, dat, df, poses, dra, drb):
    """Derivative of _add_wrench's output given d(at)/dq (3,12) and df/dq (3,12).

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
def evaluate_kernel(values, origin, inv_h, band, points, normals, areas, labels, n_regions,
                    pa, Ra, pb, Rb, va, wa, vb, wb, mode, k, expo, bmax, dmax, kef, cef,
                    want_jac):
    """Contact of B's points with A's SDF. Returns
    (wrench (12,) = F_A, T_A, F_B, T_B; penetration (N,) [mm]; pressure (N,) [MPa];
    point_force (N, 3) on B [N]; region_force (R, 3) on B; region_centre (R, 3) [mm] (NaN where a
    region carries no force); jac (12, 12); jac_vel (12, 12)) — see the module docstring.
    """
    npts = points.shape[0]
    wrench = np.zeros(12)
    pen = np.zeros(npts)
    pressure = np.zeros(npts)
    pforce = np.zeros((npts, 3))
    rforce = np.zeros((n_regions, 3))
    rcentre = np.zeros((n_regions, 3))
    rweight = np.zeros(n_regions)
    jac = np.zeros((12, 12))
    jacv = np.zeros((12, 12))
    dX = np.zeros((3, 12))
    dG = np.zeros((3, 12))
    ddel = np.zeros(12)
    drate = np.zeros(12)
    dn = np.zeros((3, 12))
    df = np.zeros((3, 12))
    dfv = np.zeros((3, 12))
    zero3 = np.zeros((3, 12))
    dx = np.zeros((3, 12))
    w1 = np.zeros((3, 12))
    w2 = np.zeros((3, 12))
    dV = np.zeros((3, 12))
    Hg = np.zeros((3, 3))
    f = np.empty(3)
    x = np.empty(3)
    G = np.empty(3)
    n = np.empty(3)
    vrel = np.empty(3)
    hm = np.empty(3)

    # Screen every point inline first: a call with array arguments costs ~200 ns in reference
    # counting, ten times the distance lookup, so only penetrating points pay for it.
    depth = np.empty(npts)
    for i in range(npts):
        s0, s1, s2 = points[i, 0], points[i, 1], points[i, 2]
        r0 = pb[0] + Rb[0, 0] * s0 + Rb[0, 1] * s1 + Rb[0, 2] * s2 - pa[0]
        r1 = pb[1] + Rb[1, 0] * s0 + Rb[1, 1] * s1 + Rb[1, 2] * s2 - pa[1]
        r2 = pb[2] + Rb[2, 0] * s0 + Rb[2, 1] * s1 + Rb[2, 2] * s2 - pa[2]
        depth[i] = _trilinear(values, origin, inv_h, band,
                              Ra[0, 0] * r0 + Ra[1, 0] * r1 + Ra[2, 0] * r2,
                              Ra[0, 1] * r0 + Ra[1, 1] * r1 + Ra[2, 1] * r2,
                              Ra[0, 2] * r0 + Ra[1, 2] * r1 + Ra[2, 2] * r2)[0]

    if mode != PATCH:
        for i in range(npts):
            if depth[i] >= 0.0:
                continue
            ok, gn, delta, rate = _point_state(
                values, origin, inv_h, band, points[i], normals[i], pa, Ra, pb, Rb,
                va, wa, vb, wb, x, G, n, vrel, hm)
            if not ok:
                continue
            pen[i] = delta
            if mode == ELEMENT:
                F, Fd, Fr = _hertz(delta, rate, k, expo, bmax, dmax)
            else:
                F, Fd, Fr = _foundation(delta, rate, areas[i], kef, cef, dmax)
            if F == 0.0:
                continue
            for a in range(3):
                f[a] = F * n[a]
                pforce[i, a] = f[a]
                rforce[labels[i], a] += f[a]
                rcentre[labels[i], a] += F * x[a]
            rweight[labels[i]] += F
            pressure[i] = F / areas[i]
            _add_wrench(wrench, f, x, pa, pb)
            if want_jac:
                _point_derivs(x, pa, pb, Ra, G, hm, vrel, wa, wb, dX, dG, ddel, drate, dV, Hg)
                _unit_derivative(n, gn, dG, dn)
                for a in range(3):
                    for c in range(12):
                        df[a, c] = n[a] * (Fd * ddel[c] + Fr * drate[c]) + F * dn[a, c]
                        # δ̇ depends on the velocities as δ on the poses: ∂δ̇/∂(v,ω) = ∂δ/∂q.
                        dfv[a, c] = n[a] * Fr * ddel[c]
                for a in range(3):
                    dx[a, 6 + a] = 1.0
                    for c in range(3):
                        dx[a, 9 + c] = dX[a, 9 + c]
                _add_wrench_jacobian(jac, f, x, pa, pb, dx, df, True, w1, w2)
                _add_wrench_jacobian(jacv, f, x, pa, pb, zero3, dfv, False, w1, w2)
        for r in range(n_regions):
            for a in range(3):
                rcentre[r, a] = rcentre[r, a] / rweight[r] if rweight[r] > 0.0 else np.nan
        return wrench, pen, pressure, pforce, rforce, rcentre, jac, jacv

    # PATCH: pass 1 gathers the region sums, pass 2 applies one force per region.
    rnormal = np.zeros((n_regions, 3))
    rdeep = np.full(n_regions, -1)
    rdelta = np.zeros(n_regions)
    rrate = np.zeros(n_regions)
    for i in range(npts):
        if depth[i] >= 0.0:
            continue
        ok, gn, delta, rate = _point_state(
            values, origin, inv_h, band, points[i], normals[i], pa, Ra, pb, Rb,
            va, wa, vb, wb, x, G, n, vrel, hm)
        if not ok:
            continue
        r = labels[i]
        pen[i] = delta
        rweight[r] += delta
        for a in range(3):
            rcentre[r, a] += delta * x[a]
            rnormal[r, a] += delta * n[a]
        if delta > rdelta[r]:
            rdelta[r] = delta
            rrate[r] = rate
            rdeep[r] = i
    rF = np.zeros(n_regions)
    rFd = np.zeros(n_regions)
    rFr = np.zeros(n_regions)
    rnn = np.zeros(n_regions)
    for r in range(n_regions):
        if rdeep[r] < 0:
            for a in range(3):
                rcentre[r, a] = np.nan
            continue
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
        for a in range(3):
            f[a] = rF[r] * rnormal[r, a]
            rforce[r, a] = f[a]
        _add_wrench(wrench, f, rcentre[r], pa, pb)
    for i in range(npts):
        r = labels[i]
        if pen[i] > 0.0 and rF[r] > 0.0:
            share = rF[r] * pen[i] / rweight[r]
            for a in range(3):
                pforce[i, a] = share * rnormal[r, a]
            pressure[i] = share / areas[i]
    if not want_jac:
        return wrench, pen, pressure, pforce, rforce, rcentre, jac, jacv

    # Jacobian of the region forces: sums over each region's penetrating points.
    dcen = np.zeros((n_regions, 3, 12))
    dnsum = np.zeros((n_regions, 3, 12))
    ddeep = np.zeros((n_regions, 12))
    drdeep = np.zeros((n_regions, 12))
    for i in range(npts):
        r = labels[i]
        if pen[i] == 0.0 or rF[r] == 0.0:
            continue
        ok, gn, delta, rate = _point_state(
            values, origin, inv_h, band, points[i], normals[i], pa, Ra, pb, Rb,
            va, wa, vb, wb, x, G, n, vrel, hm)
        _point_derivs(x, pa, pb, Ra, G, hm, vrel, wa, wb, dX, dG, ddel, drate, dV, Hg)
        _unit_derivative(n, gn, dG, dn)
        W = rweight[r]
        for a in range(3):
            for c in range(12):
                dxc = (1.0 if c == 6 + a else 0.0) + (dX[a, c] if c >= 9 else 0.0)
                dcen[r, a, c] += (delta * dxc + (x[a] - rcentre[r, a]) * ddel[c]) / W
                dnsum[r, a, c] += delta * dn[a, c] + n[a] * ddel[c]
        if i == rdeep[r]:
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
                df[a, c] = nr[a] * (rFd[r] * ddeep[r, c] + rFr[r] * drdeep[r, c]) + rF[r] * dn[a, c]
                dfv[a, c] = nr[a] * rFr[r] * ddeep[r, c]
        _add_wrench_jacobian(jac, f, rcentre[r], pa, pb, dcen[r], df, True, w1, w2)
        _add_wrench_jacobian(jacv, f, rcentre[r], pa, pb, zero3, dfv, False, w1, w2)
    return wrench, pen, pressure, pforce, rforce, rcentre, jac, jacv
