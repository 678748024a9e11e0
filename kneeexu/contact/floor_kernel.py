"""Compiled floor contact: the loads of :class:`kneeexu.contact.floor.FloorContact` for one
body state, in one numba call (the Python/numpy form of the same law is the reference it is
tested against). Exudyn calls it for every Newton iteration and every column of the numerical
load Jacobian, so per-call overhead matters: about 200 µs in numpy, a few µs here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernel import _hertz

# Per-sphere law columns: stiffness, exponent, damping_max, damping_depth.
LAW_COLUMNS = 4


@njit(cache=True, fastmath=False)
def floor_loads(p, r, v, w, centres, radii, laws, anchors, height, mu_s, mu_d, v_s, v_f,
                presliding, tau, out_normal, out_friction, out_depth):
    """Force and torque [N, N·mm] on the body (about its reference point ``p``), global; fills
    the per-sphere normal force [N], friction force (n, 3) [N] and penetration [mm].
    ``anchors`` (n, 3): NaN where a sphere had no anchor at the last commit (the contact point
    itself is then the anchor)."""
    f = np.zeros(3)
    tq = np.zeros(3)
    for i in range(centres.shape[0]):
        c0 = p[0] + r[0, 0] * centres[i, 0] + r[0, 1] * centres[i, 1] + r[0, 2] * centres[i, 2]
        c1 = p[1] + r[1, 0] * centres[i, 0] + r[1, 1] * centres[i, 1] + r[1, 2] * centres[i, 2]
        c2 = p[2] + r[2, 0] * centres[i, 0] + r[2, 1] * centres[i, 1] + r[2, 2] * centres[i, 2]
        q1 = c1 - radii[i]                     # the sphere's lowest point (floor normal +y)
        depth = height - q1
        out_depth[i] = depth
        out_normal[i] = 0.0
        out_friction[i, 0] = 0.0
        out_friction[i, 1] = 0.0
        out_friction[i, 2] = 0.0
        if depth <= 0.0:
            continue
        a0, a1, a2 = c0 - p[0], q1 - p[1], c2 - p[2]
        pv0 = v[0] + w[1] * a2 - w[2] * a1
        pv1 = v[1] + w[2] * a0 - w[0] * a2
        pv2 = v[2] + w[0] * a1 - w[1] * a0
        fn, _, _ = _hertz(depth, -pv1, laws[i, 0], laws[i, 1], laws[i, 2], laws[i, 3], False)
        if fn <= 0.0:
            continue
        # Presliding friction (kneeexu.tissues.presliding_friction): s = slip + τ·v_t.
        ax = anchors[i, 0]
        az = anchors[i, 2]
        if math.isnan(ax):
            ax, az = c0, c2
        s0 = (c0 - ax) + tau * pv0
        s2 = (c2 - az) + tau * pv2
        rr = math.sqrt(s0 * s0 + s2 * s2) / presliding
        gain = math.tanh(rr) / rr if rr > 1e-8 else 1.0 - rr * rr / 3.0
        speed = math.sqrt(pv0 * pv0 + pv2 * pv2)
        u = (speed - v_s) / (v_f - v_s)
        u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
        mu = mu_s + (mu_d - mu_s) * u * u * (3.0 - 2.0 * u)
        k = -mu * fn * gain / presliding
        ft0, ft2 = k * s0, k * s2
        out_normal[i] = fn
        out_friction[i, 0] = ft0
        out_friction[i, 2] = ft2
        f[0] += ft0
        f[1] += fn
        f[2] += ft2
        tq[0] += a1 * ft2 - a2 * fn
        tq[1] += a2 * ft0 - a0 * ft2
        tq[2] += a0 * fn - a1 * ft0
    return f, tq


@njit(cache=True, fastmath=False)
def _small_rotation(axis, angle, r):
    # exp(angle·e_axis) @ r: a rotation about a global axis, as the batch's columns perturb.
    c, s = math.cos(angle), math.sin(angle)
    out = r.copy()
    i, j = (axis + 1) % 3, (axis + 2) % 3
    for k in range(3):
        out[i, k] = c * r[i, k] - s * r[j, k]
        out[j, k] = s * r[i, k] + c * r[j, k]
    return out


@njit(cache=True, fastmath=False)
def _wrench_b(p, r, v, w, pa, centres, radii, laws, anchors, height, mu_s, mu_d, v_s, v_f,
              presliding, tau, normal, friction, depth):
    f, tq = floor_loads(p, r, v, w, centres, radii, laws, anchors, height, mu_s, mu_d, v_s,
                        v_f, presliding, tau, normal, friction, depth)
    d0, d1, d2 = p[0] - pa[0], p[1] - pa[1], p[2] - pa[2]
    out = np.empty(12)
    out[0], out[1], out[2] = -f[0], -f[1], -f[2]
    out[3] = -(tq[0] + d1 * f[2] - d2 * f[1])
    out[4] = -(tq[1] + d2 * f[0] - d0 * f[2])
    out[5] = -(tq[2] + d0 * f[1] - d1 * f[0])
    out[6], out[7], out[8] = f[0], f[1], f[2]
    out[9], out[10], out[11] = tq[0], tq[1], tq[2]
    return out


@njit(cache=True, fastmath=False)
def floor_jacobians(p, r, v, w, pa, centres, radii, laws, anchors, height, mu_s, mu_d, v_s, v_f,
                    presliding, tau, hu, ht, hv, hw):
    """(12, 12) pose and velocity Jacobians of the wrench (f_a, τ_a, f_b, τ_b) by central
    differences, columns (u_A, θ_A, u_B, θ_B) and (v_A, ω_A, v_B, ω_B) as the batched coupling
    takes them; the floor (A) is fixed, so its columns are zero."""
    n = centres.shape[0]
    nrm, fr, dp = np.empty(n), np.empty((n, 3)), np.empty(n)
    jac = np.zeros((12, 12))
    jacv = np.zeros((12, 12))
    args = (pa, centres, radii, laws, anchors, height, mu_s, mu_d, v_s, v_f, presliding, tau,
            nrm, fr, dp)
    for axis in range(3):
        for kind in range(4):
            h = (hu, ht, hv, hw)[kind]
            plus = np.empty(12)
            minus = np.empty(12)
            for sgn in range(2):
                e = h if sgn == 0 else -h
                pp, rr, vv, ww = p.copy(), r, v.copy(), w.copy()
                if kind == 0:
                    pp[axis] += e
                elif kind == 1:
                    rr = _small_rotation(axis, e, r)
                elif kind == 2:
                    vv[axis] += e
                else:
                    ww[axis] += e
                out = _wrench_b(pp, rr, vv, ww, *args)
                if sgn == 0:
                    plus[:] = out
                else:
                    minus[:] = out
            col = 6 + (3 if kind % 2 == 1 else 0) + axis
            target = jac if kind < 2 else jacv
            for k in range(12):
                target[k, col] = (plus[k] - minus[k]) / (2.0 * h)
    return jac, jacv


@njit(cache=True, fastmath=False)
def floor_batch(pos, rot, vel, omega, rows, body_a, body_b, starts, centres, radii, laws,
                anchors, heights, friction, want_jac, hu, ht, hv, hw, wrench, jac, jacv):
    """Every floor pair of a contact batch in one call: pair k (its sphere rows
    ``starts[k]:starts[k + 1]`` of ``centres``, ``radii``, ``laws`` (already scaled by the
    floor's ramp) and ``anchors``; ``friction[k]``: static, dynamic, stiction velocity, friction
    velocity, presliding, damping time) writes row ``rows[k]`` of ``wrench`` and, with
    ``want_jac``, of ``jac`` and ``jacv``: the same numbers as one :func:`_wrench_b` and
    :func:`floor_jacobians` per pair, without a Python call per pair."""
    for k in range(rows.shape[0]):
        a, b, s, e = body_a[k], body_b[k], starts[k], starts[k + 1]
        n = e - s
        nrm, fr, dp = np.empty(n), np.empty((n, 3)), np.empty(n)
        fp = friction[k]
        out = _wrench_b(pos[b], rot[b], vel[b], omega[b], pos[a], centres[s:e], radii[s:e],
                        laws[s:e], anchors[s:e], heights[k], fp[0], fp[1], fp[2], fp[3],
                        fp[4], fp[5], nrm, fr, dp)
        wrench[rows[k]] = out
        if want_jac:
            # floor_jacobians perturbs copies: the batch's states stay as they are.
            j, jv = floor_jacobians(pos[b], rot[b], vel[b], omega[b], pos[a], centres[s:e],
                                    radii[s:e], laws[s:e], anchors[s:e], heights[k], fp[0],
                                    fp[1], fp[2], fp[3], fp[4], fp[5], hu, ht, hv, hw)
            jac[rows[k]] = j
            jacv[rows[k]] = jv
