"""Plain-numpy reference of :func:`kneeexu.contact.kernel.evaluate_kernel` (same arguments, same
outputs), vectorised over points. Used by the tests and as the benchmark's baseline.

Units: mm, N, s, MPa (see kernel.py for the definitions and sign conventions).
"""

from __future__ import annotations

import numpy as np

from .kernel import ELEMENT, FACING_BAND, PATCH, PATCH_SOFTNESS
from .sdf import trilinear_numpy


def _skew(v):
    """[v]× for v (..., 3): the matrices of v × ·, shape (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    s = np.zeros(v.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -v[..., 2], v[..., 1]
    s[..., 1, 0], s[..., 1, 2] = v[..., 2], -v[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -v[..., 1], v[..., 0]
    return s


def _step(delta, dmax):
    s = delta / dmax
    inside = s < 1.0
    step = np.where(inside, s * s * (3.0 - 2.0 * s), 1.0)
    dstep = np.where(inside, 6.0 * s * (1.0 - s) / dmax, 0.0)
    return step, dstep


def _hertz(delta, rate, k, expo, bmax, dmax):
    step, dstep = _step(delta, dmax)
    f = k * delta ** expo + bmax * step * rate
    on = f > 0.0
    slope = k * expo * delta ** (expo - 1.0) + bmax * dstep * rate
    return np.where(on, f, 0.0), np.where(on, slope, 0.0), np.where(on, bmax * step, 0.0)


def _foundation(delta, rate, area, kef, cef, dmax):
    step, dstep = _step(delta, dmax)
    p = kef * delta + cef * step * rate
    on = p > 0.0
    return (np.where(on, area * p, 0.0), np.where(on, area * (kef + cef * dstep * rate), 0.0),
            np.where(on, area * cef * step, 0.0))


def _point_derivs(x, pa, pb, Ra, G, hm, vrel, wa, wb):
    """Pose derivatives, column by column (u_A, θ_A, u_B, θ_B), of each point's geometry:
    dX (the point relative to A, in global), dG (M, 3, 12), dδ, dδ̇ (M, 12). The kernel sums
    the same derivatives in 3×3 blocks instead (kernel.py's docstring); this is the check."""
    m = len(x)
    ra, rb = x - pa, x - pb
    eye = np.broadcast_to(np.eye(3), (m, 3, 3))
    dX = np.concatenate([-eye, _skew(ra), eye, -_skew(rb)], axis=2)
    Hl = np.zeros((m, 3, 3))
    Hl[:, 0, 0], Hl[:, 1, 1], Hl[:, 2, 2] = hm[:, 0], hm[:, 1], hm[:, 2]
    Hl[:, 0, 1] = Hl[:, 1, 0] = hm[:, 3]
    Hl[:, 0, 2] = Hl[:, 2, 0] = hm[:, 4]
    Hl[:, 1, 2] = Hl[:, 2, 1] = hm[:, 5]
    Hg = np.einsum("ij,mjk,lk->mil", Ra, Hl, Ra)
    dG = Hg @ dX
    dG[:, :, 3:6] -= _skew(G)
    zero = np.zeros((m, 3, 3))
    swa = np.broadcast_to(_skew(wa), (m, 3, 3))
    dV = np.concatenate([swa, zero, -swa, _skew(wb - wa) @ (-_skew(rb))], axis=2)
    ddel = -np.einsum("mi,mic->mc", G, dX)
    drate = -(np.einsum("mi,mic->mc", vrel, dG) + np.einsum("mi,mic->mc", G, dV))
    return dX, dG, ddel, drate


def _unit_derivative(n, norm, dv):
    return (dv - n[:, :, None] * np.einsum("mi,mic->mc", n, dv)[:, None, :]) / norm[:, None, None]


def _wrench_jacobian(f, at, pa, pb, dat, df, poses):
    """Sum over rows of d(F_A, T_A, F_B, T_B) for forces f (M, 3) on B at points ``at``."""
    jac = np.zeros((12, 12))
    dra, drb = dat.copy(), dat.copy()
    if poses:
        dra[:, :, 0:3] -= np.eye(3)
        drb[:, :, 6:9] -= np.eye(3)
    jac[0:3] = -df.sum(axis=0)
    jac[6:9] = df.sum(axis=0)
    jac[3:6] = (_skew(f) @ dra - _skew(at - pa) @ df).sum(axis=0)
    jac[9:12] = (-_skew(f) @ drb + _skew(at - pb) @ df).sum(axis=0)
    return jac


def facing_fade(facing):
    """The kernel's facing weight (:data:`kneeexu.contact.kernel.FACING_BAND`), vectorised."""
    s = np.clip(-np.asarray(facing, float) / FACING_BAND, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def evaluate_reference(values, origin, inv_h, band, points, normals, areas, labels, n_regions,
                       pa, Ra, pb, Rb, va, wa, vb, wb, mode, k, expo, bmax, dmax, kef, cef,
                       want_jac):
    """Same signature and return tuple as kernel.evaluate_kernel."""
    npts = len(points)
    x = pb + points @ Rb.T
    ra_all = x - pa
    d, g, hm, gt = trilinear_numpy(values, origin, inv_h, band, ra_all @ Ra, value_gradient=True)
    G = g @ Ra.T
    gn = np.linalg.norm(G, axis=1)
    active = (d < 0.0) & (gn >= 1e-12)
    n = G / np.where(active, gn, 1.0)[:, None]
    facing = np.einsum("ij,ij->i", normals @ Rb.T, n)
    active &= facing < 0.0
    idx = np.flatnonzero(active)
    x_, G_, gn_, n_, hm_ = x[idx], G[idx], gn[idx], n[idx], hm[idx]
    vrel = (vb + np.cross(wb, x_ - pb)) - (va + np.cross(wa, x_ - pa))
    fade = facing_fade(facing[idx])
    rate = -np.einsum("ij,ij->i", G_, vrel) * fade
    delta = -d[idx] * fade
    lab = labels[idx]

    pen = np.zeros(npts)
    pen[idx] = delta
    pressure = np.zeros(npts)
    pforce = np.zeros((npts, 3))
    rforce = np.zeros((n_regions, 3))
    rcentre = np.full((n_regions, 3), np.nan)
    jac = np.zeros((12, 12))
    jacv = np.zeros((12, 12))

    if mode != PATCH:
        if mode == ELEMENT:
            F, Fd, Fr = _hertz(delta, rate, k, expo, bmax, dmax)
        else:
            F, Fd, Fr = _foundation(delta, rate, areas[idx], kef[idx], cef, dmax)
        f = F[:, None] * n_
        pforce[idx] = f
        pressure[idx] = F / areas[idx]
        for r in range(n_regions):
            sel = (lab == r) & (F > 0.0)
            if sel.any():
                rforce[r] = f[sel].sum(axis=0)
                rcentre[r] = (F[sel, None] * x_[sel]).sum(axis=0) / F[sel].sum()
        wrench = np.concatenate([-f.sum(axis=0), -np.cross(x_ - pa, f).sum(axis=0),
                                 f.sum(axis=0), np.cross(x_ - pb, f).sum(axis=0)])
        if want_jac and len(idx):
            dX, dG, ddel, drate = _point_derivs(x_, pa, pb, Ra, G_, hm_, vrel, wa, wb)
            dn = _unit_derivative(n_, gn_, dG)
            df = n_[:, :, None] * (Fd[:, None] * ddel + Fr[:, None] * drate)[:, None, :] \
                + F[:, None, None] * dn
            dfv = n_[:, :, None] * (Fr[:, None] * ddel)[:, None, :]
            dx = np.zeros_like(dX)
            dx[:, :, 6:9] = np.eye(3)
            dx[:, :, 9:12] = dX[:, :, 9:12]
            jac = _wrench_jacobian(f, x_, pa, pb, dx, df, True)
            jacv = _wrench_jacobian(f, x_, pa, pb, np.zeros_like(dX), dfv, False)
        return wrench, pen, pressure, pforce, rforce, rcentre, jac, jacv

    wrench = np.zeros(12)
    if want_jac and len(idx):
        dX, dG, ddel, drate = _point_derivs(x_, pa, pb, Ra, G_, hm_, vrel, wa, wb)
        dn_all = _unit_derivative(n_, gn_, dG)
    for r in range(n_regions):
        sel = np.flatnonzero(lab == r)
        if not len(sel):
            continue
        # Soft depth (kernel.PATCH_SOFTNESS): softmax-weighted mean δ, shares c = ∂δ_r/∂δ_i.
        wts = np.exp((delta[sel] - delta[sel].max()) / PATCH_SOFTNESS)
        wts /= wts.sum()
        depth = float(wts @ delta[sel])
        share_c = wts * (1.0 + (delta[sel] - depth) / PATCH_SOFTNESS)
        depth_rate = float(share_c @ rate[sel])
        # δ̇_r also moves with the shares: ∂δ̇_r/∂δ_k (kernel._soft_depth).
        rate_e = (share_c * (rate[sel] - wts @ rate[sel])
                  + wts * (rate[sel] - depth_rate)) / PATCH_SOFTNESS
        W = delta[sel].sum()
        c = (delta[sel, None] * x_[sel]).sum(axis=0) / W
        N = (delta[sel, None] * n_[sel]).sum(axis=0)
        nn = np.linalg.norm(N)
        nr = N / nn
        F, Fd, Fr = (float(v[0]) for v in _hertz(np.array([depth]), np.array([depth_rate]), k,
                                              expo, bmax, dmax))
        if F == 0.0:
            continue
        fr = F * nr
        rforce[r], rcentre[r] = fr, c
        wrench += np.concatenate([-fr, -np.cross(c - pa, fr), fr, np.cross(c - pb, fr)])
        share = F * delta[sel] / W
        pforce[idx[sel]] = share[:, None] * nr
        pressure[idx[sel]] = share / areas[idx[sel]]
        if want_jac:
            dxs = np.zeros((len(sel), 3, 12))
            dxs[:, :, 6:9] = np.eye(3)
            dxs[:, :, 9:12] = dX[sel, :, 9:12]
            dcen = ((delta[sel, None, None] * dxs
                     + (x_[sel] - c)[:, :, None] * ddel[sel][:, None, :]).sum(axis=0) / W)
            dN = (delta[sel, None, None] * dn_all[sel]
                  + n_[sel][:, :, None] * ddel[sel][:, None, :]).sum(axis=0)
            dnr = _unit_derivative(nr[None], np.array([nn]), dN[None])[0]
            # The depth's own derivative with the value's exact gradient (the shares amplify
            # any error in it), as the kernel does.
            gt_ = (gt[idx] @ Ra.T)[sel]
            ddel_t = -np.einsum("mi,mic->mc", gt_, dX[sel])
            ddepth = share_c @ ddel_t
            ddepth_rate = share_c @ drate[sel] + rate_e @ ddel_t
            df = nr[:, None] * (Fd * ddepth + Fr * ddepth_rate)[None, :] + F * dnr
            dfv = nr[:, None] * (Fr * (share_c @ ddel[sel]))[None, :]  # δ̇ = −G·v_rel
            jac += _wrench_jacobian(fr[None], c[None], pa, pb, dcen[None], df[None], True)
            jacv += _wrench_jacobian(fr[None], c[None], pa, pb, np.zeros((1, 3, 12)),
                                     dfv[None], False)
    return wrench, pen, pressure, pforce, rforce, rcentre, jac, jacv
