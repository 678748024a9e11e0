"""Least-squares rigid fit of a marker cluster (Kabsch / Horn), tolerant of gaps.

Convention: observed ~= R @ local + t, positions in mm.
"""

from __future__ import annotations

import numpy as np

from kneeexu.errors import InputError

#: Second/first singular value of the centred visible markers below which they count as collinear.
_COLLINEAR_TOL = 1e-6


def fit_rigid(local, observed, names=None) -> tuple[np.ndarray, np.ndarray, float]:
    """Best rigid transform with ``observed ~= R @ local + t``.

    local, observed: (M, 3) [mm]; rows of ``observed`` with any NaN are ignored. Returns
    R (3, 3) proper rotation (det +1), t (3,) [mm], rms residual [mm] over the visible markers.
    Fewer than 3 visible, or collinear visible markers, raise InputError naming the markers.
    """
    local = np.asarray(local, dtype=float)
    observed = np.asarray(observed, dtype=float)
    if local.shape != observed.shape or local.ndim != 2 or local.shape[1] != 3:
        raise InputError("local and observed marker arrays differ in shape",
                         expected="two (M, 3) arrays", got=(local.shape, observed.shape))
    m = local.shape[0]
    names = [f"marker {i}" for i in range(m)] if names is None else [str(n) for n in names]
    visible = np.all(np.isfinite(observed), axis=1)
    if visible.sum() < 3:
        missing = [n for n, v in zip(names, visible) if not v]
        raise InputError(f"only {int(visible.sum())} markers visible, missing: "
                         f"{', '.join(missing)}", expected=">= 3 non-collinear visible markers")
    p, q = local[visible], observed[visible]
    pc, qc = p.mean(axis=0), q.mean(axis=0)
    a, b = p - pc, q - qc
    s = np.linalg.svd(a, compute_uv=False)
    if not s[0] > 0 or s[1] < _COLLINEAR_TOL * s[0]:
        seen = [n for n, v in zip(names, visible) if v]
        raise InputError(f"visible markers are collinear: {', '.join(seen)}",
                         expected=">= 3 non-collinear visible markers")
    u, _, vt = np.linalg.svd(b.T @ a)
    # The sign fix keeps a proper rotation when noise would make the best orthogonal fit a mirror.
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    r = u @ np.diag([1.0, 1.0, d]) @ vt
    t = qc - r @ pc
    rms = float(np.sqrt(np.mean(np.sum((p @ r.T + t - q) ** 2, axis=1))))
    return r, t, rms


def fit_track(local, observed, names=None):
    """Fit every frame of ``observed`` (N, M, 3) [mm] to ``local`` (M, 3) [mm].

    Returns R (N, 3, 3), t (N, 3) [mm], rms (N,) [mm] and ok (N,) bool. Frames that cannot be
    fitted (< 3 visible or collinear markers) have ok False and NaN pose and rms -- never a
    guessed pose.
    """
    observed = np.asarray(observed, dtype=float)
    if observed.ndim != 3:
        raise InputError("observed marker track", expected="an (N, M, 3) array",
                         got=observed.shape)
    n = observed.shape[0]
    rs = np.full((n, 3, 3), np.nan)
    ts = np.full((n, 3), np.nan)
    rms = np.full(n, np.nan)
    ok = np.zeros(n, dtype=bool)
    for i in range(n):
        try:
            rs[i], ts[i], rms[i] = fit_rigid(local, observed[i], names)
        except InputError:
            if np.asarray(local).shape != observed[i].shape:
                raise  # a shape mismatch is a bug in the call, not a bad frame
            continue
        ok[i] = True
    return rs, ts, rms, ok
