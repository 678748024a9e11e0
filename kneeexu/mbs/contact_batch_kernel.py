"""Compiled (numba) parts of the batched contact coupling: all pairs in one call, and the map
from body wrenches to the generalized forces and Jacobian of Exudyn Euler-parameter nodes.

No Exudyn import here (plain arrays); the conventions are Exudyn's, verified in
tests/mbs/test_contact_batch.py:

* A moving body's node has 7 ODE2 coordinates (displacement of the reference point [mm],
  Euler-parameter increments Δe); pose = reference + coordinates, rotation by Exudyn's formula
  for not necessarily unit parameters (:func:`kneeexu.mbs.contact_loads._rotation_ep`),
  global angular velocity ω = 2·G(e)·ė with G(e) = [[−e1, e0, −e3, e2], [−e2, e3, e0, −e1],
  [−e3, −e2, e1, e0]].
* A global force F at the reference point and a global torque T (free vector) are the
  generalized forces f_pos = F, f_e = 2·G(e)ᵀ·T — the virtual work F·δp + T·δθ with the small
  global rotation δθ = 2·G(e)·δe, which is what LoadForceVector / LoadTorqueVector apply.
* The contacts' Jacobians have columns (u, θ) (small global translation and rotation about the
  reference point) and (v, ω). In node coordinates: ∂/∂Δe = ∂/∂θ·2G(e) + ∂/∂ω·∂ω/∂e with
  ∂ω/∂e = 2·B(ė) (ω is linear in e at fixed ė), ∂/∂ė = ∂/∂ω·2G(e); and the torque rows
  carry 2G(e)ᵀ, whose own dependence on e adds ∂(2GᵀT)/∂e = 2·A(T) on the body's e–e block.
* ObjectGenericODE2 puts the user force on the right-hand side and wants the Jacobian of the
  left-hand side: J = −f_q·∂f/∂q − f_v·∂f/∂q̇ (f_q, f_v Exudyn's factors fODE2, fODE2_t).

The mesh contacts themselves are evaluated, all pairs in one compiled call, by
:func:`kneeexu.contact.kernel.evaluate_pairs` (their grids flattened into one array, their
per-point arrays concatenated with offsets).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .contact_loads import _rotation_ep


@njit(cache=True)
def body_states(q, q_t, ref, offset, fixed_pos, fixed_rot, pos, rot, vel, omega):
    """Pose and velocities of every body into ``pos`` (nb, 3), ``rot`` (nb, 3, 3), ``vel``,
    ``omega`` (nb, 3). Body b is fixed (pose ``fixed_pos[b]``, ``fixed_rot[b]``, at rest) if
    ``offset[b] < 0``, otherwise its node's 7 coordinates start at ``q[offset[b]]`` and its
    reference coordinates are ``ref[b]``."""
    for b in range(offset.shape[0]):
        o = offset[b]
        if o < 0:
            for i in range(3):
                pos[b, i] = fixed_pos[b, i]
                vel[b, i] = 0.0
                omega[b, i] = 0.0
                for j in range(3):
                    rot[b, i, j] = fixed_rot[b, i, j]
            continue
        for i in range(3):
            pos[b, i] = ref[b, i] + q[o + i]
            vel[b, i] = q_t[o + i]
        e0, e1 = ref[b, 3] + q[o + 3], ref[b, 4] + q[o + 4]
        e2, e3 = ref[b, 5] + q[o + 5], ref[b, 6] + q[o + 6]
        d0, d1, d2, d3 = q_t[o + 3], q_t[o + 4], q_t[o + 5], q_t[o + 6]
        _rotation_ep(e0, e1, e2, e3, rot[b])
        omega[b, 0] = 2.0 * (-e1 * d0 + e0 * d1 - e3 * d2 + e2 * d3)
        omega[b, 1] = 2.0 * (-e2 * d0 + e3 * d1 + e0 * d2 - e1 * d3)
        omega[b, 2] = 2.0 * (-e3 * d0 - e2 * d1 + e1 * d2 + e0 * d3)


@njit(cache=True)
def generalized_forces(wrench, pair_a, pair_b, offset, ref, q, n):
    """The generalized force vector (n,) of all pairs' wrenches on the moving bodies' nodes:
    F on the displacement coordinates, 2·G(e)ᵀ·T on the Euler parameters."""
    f = np.zeros(n)
    for i in range(pair_a.shape[0]):
        for side in range(2):
            body = pair_a[i] if side == 0 else pair_b[i]
            o = offset[body]
            if o < 0:
                continue
            c = 6 * side
            for a in range(3):
                f[o + a] += wrench[i, c + a]
            t0, t1, t2 = wrench[i, c + 3], wrench[i, c + 4], wrench[i, c + 5]
            e0, e1 = ref[body, 3] + q[o + 3], ref[body, 4] + q[o + 4]
            e2, e3 = ref[body, 5] + q[o + 5], ref[body, 6] + q[o + 6]
            f[o + 3] += 2.0 * (-e1 * t0 - e2 * t1 - e3 * t2)
            f[o + 4] += 2.0 * (e0 * t0 + e3 * t1 - e2 * t2)
            f[o + 5] += 2.0 * (-e3 * t0 + e0 * t1 + e1 * t2)
            f[o + 6] += 2.0 * (e2 * t0 - e1 * t1 + e0 * t2)
    return f


@njit(cache=True)
def _two_g(e0, e1, e2, e3, out):
    """out (3, 4) = 2·G(e): ω = 2·G(e)·ė and δθ = 2·G(e)·δe."""
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = -2.0 * e1, 2.0 * e0, -2.0 * e3, 2.0 * e2
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = -2.0 * e2, 2.0 * e3, 2.0 * e0, -2.0 * e1
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = -2.0 * e3, -2.0 * e2, 2.0 * e1, 2.0 * e0


@njit(cache=True)
def _two_b(d0, d1, d2, d3, out):
    """out (3, 4) = ∂ω/∂e at fixed ė = 2·B(ė), from ω = 2·G(e)·ė being linear in e."""
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = 2.0 * d1, -2.0 * d0, 2.0 * d3, -2.0 * d2
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = 2.0 * d2, -2.0 * d3, -2.0 * d0, 2.0 * d1
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = 2.0 * d3, 2.0 * d2, -2.0 * d1, -2.0 * d0


@njit(cache=True)
def _emit(rows, cols, vals, m, r, c, v):
    # Exudyn's sparse triplets must not hold zeros; duplicates are summed.
    if v != 0.0:
        rows[m] = r
        cols[m] = c
        vals[m] = v
        return m + 1
    return m


@njit(cache=True)
def jacobian_triplets(jac, jacv, wrench, pair_a, pair_b, offset, ref, q, q_t, fq, fv):
    """Sparse triplets (row, col, value) of J = −f_q·∂f/∂q − f_v·∂f/∂q̇ for the generalized
    forces of :func:`generalized_forces` (see the module docstring for the mapping).

    Duplicate (row, col) entries (a body in several pairs) are left for Exudyn to sum.
    """
    npairs = pair_a.shape[0]
    cap = npairs * (4 * 49 + 2 * 16)
    rows = np.empty(cap, dtype=np.int64)
    cols = np.empty(cap, dtype=np.int64)
    vals = np.empty(cap)
    m = 0
    g2 = np.zeros((2, 3, 4))
    b2 = np.zeros((2, 3, 4))
    kq = np.empty((6, 7))
    kv = np.empty((6, 7))
    for i in range(npairs):
        bodies = (pair_a[i], pair_b[i])
        for s in range(2):
            body = bodies[s]
            o = offset[body]
            if o < 0:
                continue
            _two_g(ref[body, 3] + q[o + 3], ref[body, 4] + q[o + 4],
                   ref[body, 5] + q[o + 5], ref[body, 6] + q[o + 6], g2[s])
            _two_b(q_t[o + 3], q_t[o + 4], q_t[o + 5], q_t[o + 6], b2[s])
        for sy in range(2):
            oy = offset[bodies[sy]]
            if oy < 0:
                continue
            c0 = 6 * sy
            for sx in range(2):
                ox = offset[bodies[sx]]
                if ox < 0:
                    continue
                r0 = 6 * sx
                # Columns to node coordinates of body Y: (u, θ) → (Δp, Δe), (v, ω) → (ṗ, ė).
                for r in range(6):
                    for c in range(3):
                        kq[r, c] = jac[i, r0 + r, c0 + c]
                        kv[r, c] = jacv[i, r0 + r, c0 + c]
                    for c in range(4):
                        sq = 0.0
                        sv = 0.0
                        for a in range(3):
                            sq += (jac[i, r0 + r, c0 + 3 + a] * g2[sy, a, c]
                                   + jacv[i, r0 + r, c0 + 3 + a] * b2[sy, a, c])
                            sv += jacv[i, r0 + r, c0 + 3 + a] * g2[sy, a, c]
                        kq[r, 3 + c] = sq
                        kv[r, 3 + c] = sv
                # Rows to generalized forces of body X: F as is, T through 2G(e_X)ᵀ.
                for c in range(7):
                    for r in range(3):
                        m = _emit(rows, cols, vals, m, ox + r, oy + c,
                                  -(fq * kq[r, c] + fv * kv[r, c]))
                    for r in range(4):
                        sq = 0.0
                        sv = 0.0
                        for a in range(3):
                            sq += g2[sx, a, r] * kq[3 + a, c]
                            sv += g2[sx, a, r] * kv[3 + a, c]
                        m = _emit(rows, cols, vals, m, ox + 3 + r, oy + c,
                                  -(fq * sq + fv * sv))
        # ∂(2G(e)ᵀT)/∂e = 2·A(T) at fixed T (2GᵀT is linear in e).
        for s in range(2):
            o = offset[bodies[s]]
            if o < 0:
                continue
            t0, t1, t2 = wrench[i, 6 * s + 3], wrench[i, 6 * s + 4], wrench[i, 6 * s + 5]
            e = o + 3
            f2 = -2.0 * fq
            m = _emit(rows, cols, vals, m, e + 0, e + 1, -f2 * t0)
            m = _emit(rows, cols, vals, m, e + 0, e + 2, -f2 * t1)
            m = _emit(rows, cols, vals, m, e + 0, e + 3, -f2 * t2)
            m = _emit(rows, cols, vals, m, e + 1, e + 0, f2 * t0)
            m = _emit(rows, cols, vals, m, e + 1, e + 2, -f2 * t2)
            m = _emit(rows, cols, vals, m, e + 1, e + 3, f2 * t1)
            m = _emit(rows, cols, vals, m, e + 2, e + 0, f2 * t1)
            m = _emit(rows, cols, vals, m, e + 2, e + 1, f2 * t2)
            m = _emit(rows, cols, vals, m, e + 2, e + 3, -f2 * t0)
            m = _emit(rows, cols, vals, m, e + 3, e + 0, f2 * t2)
            m = _emit(rows, cols, vals, m, e + 3, e + 1, -f2 * t1)
            m = _emit(rows, cols, vals, m, e + 3, e + 2, f2 * t0)
    out = np.empty((m, 3))
    for j in range(m):
        out[j, 0] = rows[j]
        out[j, 1] = cols[j]
        out[j, 2] = vals[j]
    return out
