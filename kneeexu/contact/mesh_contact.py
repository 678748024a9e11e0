"""Mesh–mesh contact of two rigid bodies: the SDF of A's surface against B's surface points.

Units: mm, N, s, MPa; torques N·mm. Poses are ``(position (3,), rotation (3, 3))`` with the
rotation (a proper orthonormal matrix; not checked, for speed) mapping body to global
coordinates; velocities are ``(linear (3,) of the reference
point [mm/s], angular (3,) [rad/s])``, both in global. The physics and the sign conventions are
documented in :mod:`kneeexu.contact.kernel`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..tissues.elastic_foundation import foundation_modulus
from . import kernel as _k

# The pressure damping of the elastic-foundation mode ramps in over this depth, as the Hertz
# damping does, so the pressure is continuous at first touch.
DEFAULT_FOUNDATION_DAMPING_DEPTH = 0.1  # mm


@dataclass
class ContactResult:
    """One evaluation. Forces [N] and torques [N·mm] in global; torques about each body's
    reference point (its pose position). ``force_a = −force_b``.

    Per point (B's points, in input order): ``penetration`` [mm], ``pressure`` [MPa] (the point's
    force over its area), ``point_force`` (N, 3) [N] on B. Per region label: ``region_force``
    (R, 3) [N] on B and ``region_centre`` (R, 3) [mm] where it acts (patch mode) or its
    force-weighted centroid (other modes), NaN for a region without force.

    ``jacobian`` (12, 12): rows (F_A, T_A, F_B, T_B), columns (u_A, θ_A, u_B, θ_B) — small global
    translations of each body and small global rotations about its reference point;
    ``jacobian_velocity`` (12, 12): same rows, columns (v_A, ω_A, v_B, ω_B). None unless asked.
    """

    force_a: np.ndarray
    torque_a: np.ndarray
    force_b: np.ndarray
    torque_b: np.ndarray
    penetration: np.ndarray
    pressure: np.ndarray
    point_force: np.ndarray
    region_force: np.ndarray
    region_centre: np.ndarray
    jacobian: np.ndarray | None = None
    jacobian_velocity: np.ndarray | None = None

    @property
    def jacobian_a_wrt_b(self) -> np.ndarray | None:
        """d(F_A, T_A)/d(u_B, θ_B) (6, 6): the load on A as B moves relative to it."""
        return None if self.jacobian is None else self.jacobian[0:6, 6:12]


def _vec(x, name, shape):
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.shape != shape:
        raise InputError(f"{name} has the wrong shape", key=name, expected=str(shape),
                         got=a.shape)
    return a


def _pair(x, name, shape2):
    try:
        first, second = x
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a pair", key=name,
                         expected=f"(array of shape (3,), array of shape {shape2})",
                         got=type(x).__name__) from None
    return _vec(first, name + "[0]", (3,)), _vec(second, name + "[1]", shape2)


class MeshContact:
    """Contact of B's surface points (body B frame) against the SDF of A's surface (A frame).

    ``params``: for modes "patch" and "element" a Hertz parameter set (attributes stiffness
    [N/mm^n], exponent, damping_max [N·s/mm], damping_depth [mm]; e.g.
    :class:`kneeexu.tissues.hertz_contact.HertzParams`); for "elastic_foundation" an elastic
    foundation set (youngs_modulus [MPa], poissons_ratio, thickness [mm]), with an optional
    pressure damping ``foundation_damping`` [MPa·s/mm] ramped in over ``foundation_damping_depth``
    [mm]; ``thickness`` [mm] (scalar or one per point) overrides ``params.thickness``.
    ``labels``: integer region per point (0..R−1), e.g. medial/lateral; default one region.
    """

    def __init__(self, sdf, points, normals, areas, params, mode: str = "patch", labels=None,
                 foundation_damping: float = 0.0,
                 foundation_damping_depth: float = DEFAULT_FOUNDATION_DAMPING_DEPTH,
                 thickness=None):
        if mode not in _k.MODES:
            raise InputError("unknown contact mode", key="mode",
                             expected=" / ".join(_k.MODES), got=mode)
        self.sdf = sdf
        self.mode = mode
        self.points = np.ascontiguousarray(points, dtype=np.float64)
        n = len(self.points)
        if self.points.ndim != 2 or self.points.shape[1] != 3 or n == 0:
            raise InputError("contact points must be a non-empty (N, 3) array", key="points",
                             got=self.points.shape)
        self.normals = _vec(normals, "normals", (n, 3))
        norm = np.linalg.norm(self.normals, axis=1)
        if not np.all(norm > 0):
            raise InputError("every contact point needs a non-zero normal", key="normals")
        self.normals = np.ascontiguousarray(self.normals / norm[:, None])
        self.areas = _vec(areas, "areas", (n,))
        if not np.all(self.areas > 0):
            raise InputError("contact point areas must be > 0 (mm²)", key="areas",
                             got=float(self.areas.min()))
        labels = np.zeros(n, dtype=np.int64) if labels is None else np.asarray(labels)
        if labels.shape != (n,) or not np.issubdtype(labels.dtype, np.integer) or labels.min() < 0:
            raise InputError("region labels must be non-negative integers, one per point",
                             key="labels", expected=f"shape ({n},)", got=labels.shape)
        self.labels = np.ascontiguousarray(labels, dtype=np.int64)
        self.n_regions = int(self.labels.max()) + 1
        self.params = params
        self._law = self._law_numbers(params, mode, foundation_damping, foundation_damping_depth,
                                      thickness)
        # float32 always: one compiled kernel (a float64 grid would compile a second, ~6 s).
        self._grid = (np.ascontiguousarray(sdf.values, dtype=np.float32),
                      np.ascontiguousarray(sdf.origin, dtype=np.float64),
                      1.0 / float(sdf.spacing), float(sdf.band))
        # The kernel's work buffers, kept so that an evaluation allocates only its results
        # (evaluate is therefore not reentrant: one evaluation at a time per object).
        self._work = _k.make_workspace(n if mode == "patch" else 1, self.n_regions)

    def _law_numbers(self, params, mode, cef, cdepth, thickness):
        """(mode id, k, n, B_max, d_max, K per point [N/mm³], c_ef [MPa·s/mm]) for the kernel."""
        n_pts = len(self.points)
        try:
            if mode == "elastic_foundation":
                modulus = foundation_modulus(params)
                h = params.thickness if thickness is None else thickness
                try:
                    h = np.broadcast_to(np.asarray(h, dtype=np.float64), (n_pts,))
                except ValueError:
                    raise InputError("thickness must be a scalar or one value per point",
                                     key="thickness", expected=f"shape () or ({n_pts},)",
                                     got=np.shape(h)) from None
                if not (np.isfinite(modulus) and modulus > 0 and np.all(h > 0)):
                    raise InputError("elastic foundation needs a finite modulus > 0 and a "
                                     "thickness > 0", key="params",
                                     got=(modulus, float(h.min())))
                if not (cef >= 0 and cdepth > 0):
                    raise InputError("foundation damping must be >= 0 with a depth > 0",
                                     key="foundation_damping", got=(cef, cdepth))
                return (_k.MODES[mode], 0.0, 1.0, 0.0, float(cdepth),
                        np.ascontiguousarray(modulus / h), float(cef))
            k, n, bmax, dmax = (float(params.stiffness), float(params.exponent),
                                float(params.damping_max), float(params.damping_depth))
        except AttributeError as exc:
            raise InputError(f"contact parameters lack a field for mode '{mode}'",
                             key="params", got=str(exc)) from None
        if not (k > 0 and n >= 1 and bmax >= 0 and dmax > 0):
            raise InputError("Hertz contact needs k > 0, n >= 1, B_max >= 0, d_max > 0",
                             key="params", got=(k, n, bmax, dmax))
        return (_k.MODES[mode], k, n, bmax, dmax, np.zeros(n_pts), 0.0)

    @classmethod
    def from_meshes(cls, mesh_a, mesh_b, params, mode="patch", labels="components",
                    sdf_kwargs=None, **kwargs):
        """Build A's SDF (cached) and take B's vertices as contact points.

        ``labels``: "components" (one region per connected piece of B, e.g. the medial and
        lateral tibial cartilage), None (one region) or an array per vertex.
        """
        from .points import vertex_points
        from .sdf import build_sdf
        sdf = build_sdf(mesh_a, **(sdf_kwargs or {}))
        pts, nrm, area, comp = vertex_points(mesh_b)
        lab = comp if isinstance(labels, str) and labels == "components" else labels
        return cls(sdf, pts, nrm, area, params, mode=mode, labels=lab, **kwargs)

    def kernel_args(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        """The positional arguments of :func:`kneeexu.contact.kernel.evaluate_kernel`."""
        pa, Ra = _pair(pose_a, "pose_a", (3, 3))
        pb, Rb = _pair(pose_b, "pose_b", (3, 3))
        va, wa = _pair(vel_a, "vel_a", (3,))
        vb, wb = _pair(vel_b, "vel_b", (3,))
        return (*self._grid, self.points, self.normals, self.areas, self.labels,
                self.n_regions, pa, Ra, pb, Rb, va, wa, vb, wb, *self._law, bool(want_jacobian))

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False) -> ContactResult:
        """Forces, torques and per-point output by the compiled kernel."""
        out = _k.evaluate_kernel_work(*self.kernel_args(pose_a, pose_b, vel_a, vel_b,
                                                        want_jacobian), self._work)
        return _result(out, want_jacobian)

    def evaluate_numpy(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False) -> ContactResult:
        """The same computation in plain numpy (reference for tests and benchmarks)."""
        from .reference import evaluate_reference
        out = evaluate_reference(*self.kernel_args(pose_a, pose_b, vel_a, vel_b, want_jacobian))
        return _result(out, want_jacobian)

    def contact_area(self, result: ContactResult) -> float:
        """Area [mm²] of the points that carry force in ``result``."""
        return float(self.areas[result.pressure > 0].sum())


def _result(out, want_jacobian) -> ContactResult:
    wrench, pen, pressure, pforce, rforce, rcentre, jac, jacv = out
    return ContactResult(force_a=wrench[0:3], torque_a=wrench[3:6], force_b=wrench[6:9],
                         torque_b=wrench[9:12], penetration=pen, pressure=pressure,
                         point_force=pforce, region_force=rforce, region_centre=rcentre,
                         jacobian=jac if want_jacobian else None,
                         jacobian_velocity=jacv if want_jacobian else None)
