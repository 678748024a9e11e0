"""All mesh-contact pairs of a model as ONE ``ObjectGenericODE2`` with user force and Jacobian.

The loads coupling (:mod:`kneeexu.mbs.contact_loads`) costs four Python load callbacks per pair
per residual and a numerical load Jacobian (1 + 2·14 states per pair). Here one object with a
zero (empty sparse) mass matrix spans the nodes of every moving body in a contact pair; its
``forceUserFunction`` evaluates every pair once per call — the kernel's mesh contacts in one
compiled loop (:mod:`kneeexu.mbs.contact_batch_kernel`), the floor contacts in another
(:func:`kneeexu.contact.floor_kernel.floor_batch`), other contact objects (e.g. the tests'
sphere–plane) in a Python loop — and its ``jacobianUserFunction`` maps the contacts'
analytic 12×12 Jacobians to node coordinates, so Newton needs no numerical differentiation.
A contact object without a Jacobian (``jacobian`` None in its result) is differentiated here
by central differences in global increments (24 extra evaluations of that pair per Jacobian).
``jacobian="numerical"`` leaves the Jacobian to Exudyn's own numerical differentiation of the
whole object (for comparison: it evaluates every pair ≈ 2·n times per Jacobian).

Fixed bodies are ObjectGround (no coordinates): their pose is constant and they get no force.
Conventions (Euler parameters, the right-hand-side force, the Jacobian's sign) are in
:mod:`kneeexu.mbs.contact_batch_kernel`.

Outputs: one ``SensorUserFunction`` records every pair's wrench; each pair's handle exposes its
channels force_a, torque_a, force_b, torque_b (moving bodies only, as the loads coupling) as
:class:`kneeexu.mbs.handles.SensorColumns` of it, so ``sensor_data`` gives the same keys
and layout for both couplings.
"""

from __future__ import annotations

import time

import exudyn as exu
import numpy as np
from exudyn import itemInterface as eii

from ..contact import floor_kernel, kernel
from ..contact.floor import FD_STEPS as FLOOR_FD_STEPS
from ..contact.floor import FloorContact
from ..contact.mesh_contact import MeshContact
from ..errors import InputError
from ..parts import MeshContactPairSpec
from . import contact_batch_kernel as K
from .handles import BodyHandle, ContactHandle, SensorColumns

JACOBIANS = ("analytic", "numerical")
CHANNELS = ("force_a", "torque_a", "force_b", "torque_b")

# Central-difference steps for contact objects without an analytic Jacobian: small against
# cartilage penetrations (0.01–1 mm) and rotations, large against float64 round-off of forces.
_FD_STEPS = (1e-6, 1e-7, 1e-4, 1e-5)  # mm, rad, mm/s, rad/s


class BatchedPair:
    """One pair's view of the batch (the ``coupling`` of its :class:`ContactHandle`)."""

    def __init__(self, batch: "ContactBatch", index: int, name: str, contact):
        self.batch, self.index, self.name, self.contact = batch, index, name, contact

    @property
    def last(self):
        """(time [s], (force_a, torque_a, force_b, torque_b)) of the last force evaluation,
        or None before the first."""
        if self.batch.last_time is None:
            return None
        w = self.batch.last_wrench[self.index]
        return self.batch.last_time, (w[0:3], w[3:6], w[6:9], w[9:12])

    @property
    def evaluations(self) -> int:
        return self.batch.evaluations


def _rotation(theta):
    """Rotation matrix of the rotation vector ``theta`` (Rodrigues)."""
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return np.eye(3)
    k = np.asarray(theta) / angle
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * kx @ kx


def _wrench(contact, pa, ra, pb, rb, va, wa, vb, wb, want_jac):
    r = contact.evaluate((pa, ra), (pb, rb), (va, wa), (vb, wb), want_jac)
    w = np.concatenate([np.asarray(getattr(r, k), dtype=float).reshape(3) for k in CHANNELS])
    return w, r


def numerical_wrench_jacobians(contact, pa, ra, pb, rb, va, wa, vb, wb):
    """(12, 12) pose and velocity Jacobians of a contact object's wrench by central differences,
    in the kernel's columns (u_A, θ_A, u_B, θ_B) and (v_A, ω_A, v_B, ω_B)."""
    hu, ht, hv, hw = _FD_STEPS
    jac = np.zeros((12, 12))
    jacv = np.zeros((12, 12))
    for c in range(12):
        side, kind, axis = c // 6, (c % 6) // 3, c % 3
        cols = []
        for sign in (1.0, -1.0):
            p = [pa.copy(), pb.copy()]
            r = [ra, rb]
            unit = np.zeros(3)
            unit[axis] = sign * (hu if kind == 0 else ht)
            if kind == 0:
                p[side] = p[side] + unit
            else:
                r[side] = _rotation(unit) @ r[side]
            cols.append(_wrench(contact, p[0], r[0], p[1], r[1], va, wa, vb, wb, False)[0])
        jac[:, c] = (cols[0] - cols[1]) / (2.0 * (hu if kind == 0 else ht))
        cols = []
        for sign in (1.0, -1.0):
            v = [va.copy(), wa.copy(), vb.copy(), wb.copy()]
            v[2 * side + kind][axis] += sign * (hv if kind == 0 else hw)
            cols.append(_wrench(contact, pa, ra, pb, rb, *v, False)[0])
        jacv[:, c] = (cols[0] - cols[1]) / (2.0 * (hv if kind == 0 else hw))
    return jac, jacv


class ContactBatch:
    """Collects contact pairs, then adds them to ``mbs`` as one ObjectGenericODE2.

    Use :meth:`add_pair` for every pair (returns its handle), then :meth:`add_to_mbs` once,
    before ``Assemble()``; :meth:`add_sensors` before ``Assemble()`` too if output is wanted.
    Needs no step after ``Assemble()``: the node reference coordinates it uses are read when
    the object is added.
    """

    def __init__(self, name: str = "contacts", jacobian: str = "analytic"):
        if jacobian not in JACOBIANS:
            raise InputError(f"unknown contact Jacobian '{jacobian}'", key="jacobian",
                             expected=" or ".join(JACOBIANS), got=jacobian)
        self.name = name
        self.jacobian_mode = jacobian
        self.pairs: list[tuple[str, object, BodyHandle, BodyHandle]] = []
        self.object = None
        self.sensor = None
        self.evaluations = 0
        self.jacobian_evaluations = 0
        self.seconds = 0.0      # wall time in the solver's force and Jacobian callbacks
        self.sensor_misses = 0  # sensor records that needed their own evaluation
        self.last_time: float | None = None
        self.last_wrench = np.zeros((0, 12))
        self._last_key = None

    # -- building ------------------------------------------------------------------------------
    def add_pair(self, spec: MeshContactPairSpec, contact, body_a: BodyHandle,
                 body_b: BodyHandle) -> ContactHandle:
        if self.object is not None:
            raise InputError("pairs must be added before the batch object is created",
                             key=spec.name)
        coupling = BatchedPair(self, len(self.pairs), spec.name, contact)
        self.pairs.append((spec.name, contact, body_a, body_b))
        return ContactHandle(spec.name, {}, coupling, spec=spec)

    def add_to_mbs(self, mbs):
        """Add the ObjectGenericODE2 (before Assemble); returns its object number."""
        if not self.pairs:
            raise InputError("a contact batch needs at least one pair", key=self.name)
        bodies: dict[str, BodyHandle] = {}
        for _, _, a, b in self.pairs:
            bodies.setdefault(a.name, a)
            bodies.setdefault(b.name, b)
        names = list(bodies)
        nb = len(names)
        self._offset = np.full(nb, -1, dtype=np.int64)
        self._ref = np.zeros((nb, 7))
        self._fixed_pos = np.zeros((nb, 3))
        self._fixed_rot = np.tile(np.eye(3), (nb, 1, 1))
        nodes = []
        for j, name in enumerate(names):
            h = bodies[name]
            if h.fixed:
                self._fixed_pos[j] = h.reference_position
                self._fixed_rot[j] = h.reference_rotation
                continue
            ref = np.asarray(mbs.GetNodeParameter(h.node, "referenceCoordinates"), dtype=float)
            if ref.shape != (7,):
                raise InputError("batched contact needs Euler-parameter nodes (7 coordinates)",
                                 key=name, got=ref.shape)
            self._offset[j] = 7 * len(nodes)
            self._ref[j] = ref
            nodes.append(h.node)
        self.n = 7 * len(nodes)
        index = {name: j for j, name in enumerate(names)}
        pa = np.array([index[a.name] for _, _, a, _ in self.pairs], dtype=np.int64)
        pb = np.array([index[b.name] for _, _, _, b in self.pairs], dtype=np.int64)
        mesh = [i for i, (_, c, _, _) in enumerate(self.pairs) if isinstance(c, MeshContact)]
        self._mesh = np.array(mesh, dtype=np.int64)
        floor = [i for i, (_, c, _, _) in enumerate(self.pairs) if isinstance(c, FloorContact)]
        self._other = [i for i in range(len(self.pairs)) if i not in set(mesh) | set(floor)]
        self._pair_a, self._pair_b = pa, pb
        self._mesh_args = self._pack_mesh([self.pairs[i][1] for i in mesh], pa[mesh], pb[mesh])
        self._floor = self._pack_floor(floor, pa, pb)
        self._pos = np.zeros((nb, 3))
        self._vel = np.zeros((nb, 3))
        self._rot = np.zeros((nb, 3, 3))
        self._omega = np.zeros((nb, 3))
        self.last_wrench = np.zeros((len(self.pairs), 12))

        mass = exu.MatrixContainer()
        mass.Initialize(self.n, self.n, False)  # empty sparse: no inertia, no dense n×n block
        self._jac_container = exu.MatrixContainer()
        kwargs = {}
        if self.jacobian_mode == "analytic":
            kwargs["jacobianUserFunction"] = self._jacobian_function
        self.object = mbs.AddObject(eii.ObjectGenericODE2(
            name=f"{self.name}:batch", nodeNumbers=nodes, massMatrix=mass,
            forceUserFunction=self._force_function,
            visualization=eii.VObjectGenericODE2(show=False), **kwargs))
        return self.object

    def _pack_mesh(self, contacts, pa, pb):
        """What :func:`kneeexu.contact.kernel.evaluate_pairs` needs besides the body states,
        from each contact's public ``kernel_args`` (the kernel's positional arguments), and its
        output and work buffers, allocated once here: an evaluation allocates nothing per pair.
        """
        zero, eye = np.zeros(3), np.eye(3)
        args = [c.kernel_args((zero, eye), (zero, eye), (zero, zero), (zero, zero))
                for c in contacts]
        # A fixed body (ObjectGround, offset < 0) gets no force: the kernel skips its Jacobian
        # rows and columns (half of every femoral contact's).
        tables = kernel.pair_tables(args, pa, pb, self._offset[pa] >= 0, self._offset[pb] >= 0)
        offsets = tables[3]
        self._point_offsets = offsets
        n_points = int(offsets[-1])
        n_regions = sum(int(a[8]) for a in args)
        self._pressure = np.zeros(n_points)
        max_patch = max((len(a[4]) for a in args if a[17] == kernel.PATCH), default=1)
        work = kernel.make_workspace(max_patch, max((int(a[8]) for a in args), default=1))
        # Kernel outputs this coupling does not use (penetration, point forces, region forces
        # and centres), written and overwritten in place.
        self._unused = (np.empty(n_points), np.empty((n_points, 3)), np.empty((n_regions, 3)),
                        np.empty((n_regions, 3)))
        return tables, work

    def _pack_floor(self, rows, pa, pb):
        """The floor pairs' spheres and friction in flat tables for
        :func:`kneeexu.contact.floor_kernel.floor_batch` (None without floor pairs); what moves
        between steps (the anchors, the laws under the ramp) is read at each evaluation."""
        if not rows:
            return None
        contacts = [self.pairs[i][1] for i in rows]
        counts = [len(c.centres) for c in contacts]
        fric = [c.friction for c in contacts]
        return {"contacts": contacts, "rows": np.array(rows, dtype=np.int64),
                "a": pa[rows], "b": pb[rows],
                "starts": np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
                "centres": np.ascontiguousarray(np.concatenate([c.centres for c in contacts])),
                "radii": np.concatenate([c.radii for c in contacts]),
                "heights": np.array([c.height for c in contacts]),
                "friction": np.array([[f.static, f.dynamic, f.stiction_velocity,
                                       f.friction_velocity, f.presliding, f.damping_time]
                                      for f in fric])}

    def _evaluate_floor(self, want_jac, wrench, jac, jacv):
        fl = self._floor
        contacts = fl["contacts"]
        anchors = np.ascontiguousarray(np.concatenate([c.anchors for c in contacts]))
        laws = np.ascontiguousarray(np.concatenate([c.scaled_laws() for c in contacts]))
        floor_kernel.floor_batch(self._pos, self._rot, self._vel, self._omega, fl["rows"],
                                 fl["a"], fl["b"], fl["starts"], fl["centres"], fl["radii"],
                                 laws, anchors, fl["heights"], fl["friction"], bool(want_jac),
                                 *FLOOR_FD_STEPS, wrench, jac, jacv)

    def _evaluate_mesh(self, want_jac, wrench, jac, jacv):
        tables, work = self._mesh_args
        pen, pforce, rforce, rcentre = self._unused
        grid, pair_int, pair_float, offsets, points, normals, areas, labels, kef = tables
        kernel.evaluate_pairs(grid, pair_int, pair_float, offsets, points, normals, areas,
                              labels, kef, self._pos, self._rot, self._vel, self._omega,
                              bool(want_jac), work, wrench, pen, self._pressure, pforce, rforce,
                              rcentre, jac, jacv)

    def add_sensors(self, mbs, handles_by_pair: dict[str, ContactHandle]) -> None:
        """One SensorUserFunction with every pair's wrench (12 values per pair); each pair's
        handle gets its moving bodies' channels as SensorColumns."""
        self.sensor = mbs.AddSensor(eii.SensorUserFunction(
            name=f"{self.name}:wrenches", sensorUserFunction=self._sensor_function,
            storeInternal=True, writeToFile=False))
        for i, (name, _, a, b) in enumerate(self.pairs):
            h = handles_by_pair[name]
            for j, channel in enumerate(CHANNELS):
                if (a if j < 2 else b).fixed:
                    continue
                h.sensors[channel] = SensorColumns(self.sensor, 12 * i + 3 * j,
                                                   12 * i + 3 * j + 3)

    # -- evaluation ----------------------------------------------------------------------------
    def evaluate(self, q, q_t, want_jac=False):
        """Every pair's wrench (P, 12) at object coordinates ``q``, ``q_t`` [and, with
        ``want_jac``, the (P, 12, 12) pose and velocity Jacobians]."""
        q = np.ascontiguousarray(q, dtype=np.float64)
        q_t = np.ascontiguousarray(q_t, dtype=np.float64)
        K.body_states(q, q_t, self._ref, self._offset, self._fixed_pos, self._fixed_rot,
                      self._pos, self._rot, self._vel, self._omega)
        npairs = len(self.pairs)
        nm = len(self._mesh)
        wrench = np.empty((npairs, 12))
        jac = jacv = None
        if nm == npairs:
            # Only mesh pairs (the usual case): the kernel writes every output in place.
            jac = np.empty((npairs, 12, 12)) if want_jac else np.empty((0, 12, 12))
            jacv = np.empty((npairs, 12, 12)) if want_jac else np.empty((0, 12, 12))
            self._evaluate_mesh(want_jac, wrench, jac, jacv)
            return (wrench, jac, jacv) if want_jac else wrench
        if want_jac:
            jac = np.zeros((npairs, 12, 12))
            jacv = np.zeros((npairs, 12, 12))
        if nm:
            w = np.empty((nm, 12))
            jm = np.empty((nm, 12, 12)) if want_jac else np.empty((0, 12, 12))
            jv = np.empty((nm, 12, 12)) if want_jac else np.empty((0, 12, 12))
            self._evaluate_mesh(want_jac, w, jm, jv)
            wrench[self._mesh] = w
            if want_jac:
                jac[self._mesh] = jm
                jacv[self._mesh] = jv
        if self._floor is not None:
            self._evaluate_floor(want_jac, wrench, jac if want_jac else np.empty((0, 12, 12)),
                                 jacv if want_jac else np.empty((0, 12, 12)))
        for i in self._other:
            _, contact, _, _ = self.pairs[i]
            a, b = self._pair_a[i], self._pair_b[i]
            # Copies: the state arrays are overwritten by the next evaluation.
            args = tuple(x.copy() for x in (self._pos[a], self._rot[a], self._pos[b],
                                            self._rot[b], self._vel[a], self._omega[a],
                                            self._vel[b], self._omega[b]))
            wrench[i], r = _wrench(contact, *args, want_jac)
            if want_jac:
                if getattr(r, "jacobian", None) is not None and \
                        getattr(r, "jacobian_velocity", None) is not None:
                    jac[i], jacv[i] = r.jacobian, r.jacobian_velocity
                else:
                    jac[i], jacv[i] = numerical_wrench_jacobians(contact, *args)
        return (wrench, jac, jacv) if want_jac else wrench

    def generalized_force(self, q, q_t) -> np.ndarray:
        """The object's generalized force vector (right-hand side) at ``q``, ``q_t``."""
        q = np.ascontiguousarray(q, dtype=np.float64)
        wrench = self.evaluate(q, q_t)
        self.last_wrench = wrench
        return K.generalized_forces(wrench, self._pair_a, self._pair_b, self._offset,
                                    self._ref, q, self.n)

    def jacobian_triplets(self, q, q_t, fq, fv) -> np.ndarray:
        """(m, 3) sparse triplets of the object Jacobian −f_q·∂f/∂q − f_v·∂f/∂q̇."""
        q = np.ascontiguousarray(q, dtype=np.float64)
        q_t = np.ascontiguousarray(q_t, dtype=np.float64)
        wrench, jac, jacv = self.evaluate(q, q_t, True)
        return K.jacobian_triplets(jac, jacv, wrench, self._pair_a, self._pair_b, self._offset,
                                   self._ref, q, q_t, float(fq), float(fv))

    def pressure(self, index: int) -> np.ndarray:
        """Per-point pressure [MPa] of mesh pair ``index`` at the last evaluation."""
        j = int(np.flatnonzero(self._mesh == index)[0])
        return self._pressure[self._point_offsets[j]:self._point_offsets[j + 1]].copy()

    def forget_last(self) -> None:
        """Drop the wrench kept for the sensors: a contact's state changed (a commit)."""
        self._last_key = None

    # -- Exudyn callbacks ----------------------------------------------------------------------
    def _force_function(self, mbs, t, item, q, q_t):
        started = time.perf_counter()
        # Exudyn passes lists: convert once (≈15 µs each for 700 coordinates).
        q = np.array(q, dtype=np.float64)
        q_t = np.array(q_t, dtype=np.float64)
        f = self.generalized_force(q, q_t)
        self.evaluations += 1
        self.last_time = t
        self._last_key = (q.tobytes(), q_t.tobytes())
        self.seconds += time.perf_counter() - started
        return f

    def _jacobian_function(self, mbs, t, item, q, q_t, fq, fv):
        started = time.perf_counter()
        self.jacobian_evaluations += 1
        trip = self.jacobian_triplets(q, q_t, fq, fv)
        self._jac_container.SetWithSparseMatrix(trip, self.n, self.n, useDenseMatrix=False)
        self.seconds += time.perf_counter() - started
        return self._jac_container

    def _sensor_function(self, mbs, t, sensor_numbers, factors, configuration):
        # The last residual of a converged step is at the recorded state: reuse it; evaluate
        # afresh only if the state differs (e.g. the initial record before any residual).
        # (GetObjectOutput has no Coordinates for this object; read them by its LTG indices.)
        ltg = mbs.systemData.GetObjectLTGODE2(self.object)
        q = np.asarray(mbs.systemData.GetODE2Coordinates(), dtype=np.float64)[ltg]
        q_t = np.asarray(mbs.systemData.GetODE2Coordinates_t(), dtype=np.float64)[ltg]
        if self._last_key != (q.tobytes(), q_t.tobytes()):
            self.last_wrench = self.evaluate(q, q_t)
            self.last_time = t
            self._last_key = (q.tobytes(), q_t.tobytes())
            self.sensor_misses += 1
        return self.last_wrench.ravel()
