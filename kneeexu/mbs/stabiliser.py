"""The source's pelvis stabiliser in forward dynamics: a bushing from a massless frame that
follows the pelvis path recorded in IK to the pelvis, free vertically (the body carries its own
weight through its feet), 100 N/mm, 0.5 N·s/mm, 1000 N·mm/deg, 50 N·mm·s/deg.

Translation: a Cartesian spring-damper from the lab (stiffness 0 along y) whose offset is the
recorded position; rotation: a rigid-body spring-damper (rotational part only) whose lab-side
frame (its marker's localHT) is turned to the recorded orientation, so its angles are those of R_recordedᵀ·R_pelvis.
Both are set before each step from the record at the step's end; as with the marker bushings
(:mod:`.marker_bushings`), loads d·v_target and d_r·ω_target make the dampers act on the
velocity relative to the record. While the body settles onto its own feet at the start of a
run (the IK's marker bushings carried part of its weight), the vertical axis may be held too
and let go smoothly (``vertical``). A feed-forward wrench, where given, is added to the same
loads: the residual an inverse dynamics leaves on the pelvis, carried as OpenSim's residual
actuators carry it.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn import itemInterface as eii
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from .handles import BodyHandle


@dataclass
class Stabiliser:
    spring: int
    rotary: int
    force_load: int
    torque_load: int
    stiffness: float
    damping: float
    rotational_damping: float
    position: CubicSpline
    rotation: RotationSpline
    rotational_stiffness: float
    frame_marker: int   # the lab-side frame, turned to the recorded orientation
    free_axis: int = 1
    vertical: float = 0.0
    # The record's position (3,) [mm] and rotation (3, 3) last set by follow_stabiliser.
    reference: tuple | None = None
    # (t) -> (6,) a feed-forward force [N] and torque [N·mm] on the pelvis, global (the
    # residual an inverse dynamics leaves there), or None; never along the free axis.
    feedforward: object = None

    def ahead(self, t) -> tuple[np.ndarray, np.ndarray]:
        """The feed-forward force (…, 3) [N] (0 along the free axis) and torque (…, 3) [N·mm]
        at ``t`` (scalar or (K,)); zeros without one."""
        if self.feedforward is None:
            z = np.zeros(np.shape(t) + (3,))
            return z, z.copy()
        w = np.asarray(self.feedforward(t), float)
        f = w[..., :3].copy()
        f[..., self.free_axis] = 0.0
        return f, w[..., 3:]


def add_stabiliser(mbs, pelvis: BodyHandle, time, rotations, positions, *, stiffness: float,
                   damping: float, rotational_stiffness: float, rotational_damping: float,
                   free_axis: int = 1) -> Stabiliser:
    """The stabiliser on ``pelvis`` following ``rotations`` (K, 3, 3) and ``positions`` (K, 3)
    [mm] of the pelvis frame at ``time`` (K,) [s]; ``free_axis``: the lab axis it leaves free
    (vertical)."""
    time = np.asarray(time, float)
    pos = CubicSpline(time, np.asarray(positions, float), axis=0)
    rot = RotationSpline(time, Rotation.from_matrix(np.asarray(rotations, float)))
    ground = mbs.AddObject(eii.ObjectGround(name="stabiliser_frame"))
    g_pos = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0] * 3))
    g_rigid = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localHT=exu.HT(
        rotation=rot(time[0]).as_matrix(), translation=[0.0, 0.0, 0.0])))
    p_pos = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=pelvis.body, localPosition=[0.0] * 3))
    p_rigid = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=pelvis.body, localPosition=[0.0] * 3))
    k = [stiffness] * 3
    d = [damping] * 3
    k[free_axis] = d[free_axis] = 0.0
    spring = mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
        name="stabiliser", markerNumbers=[g_pos, p_pos], stiffness=k, damping=d,
        offset=pos(time[0]).tolist(),
        visualization=eii.VObjectConnectorCartesianSpringDamper(show=False)))
    k6 = np.diag([0.0] * 3 + [rotational_stiffness] * 3)
    d6 = np.diag([0.0] * 3 + [rotational_damping] * 3)
    rotary = mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
        name="stabiliser_rotation", markerNumbers=[g_rigid, p_rigid], stiffness=k6.tolist(),
        damping=d6.tolist(),
        visualization=eii.VObjectConnectorRigidBodySpringDamper(show=False)))
    force = mbs.AddLoad(eii.LoadForceVector(name="stabiliser_damping", markerNumber=p_pos,
                                            loadVector=[0.0] * 3))
    torque = mbs.AddLoad(eii.LoadTorqueVector(name="stabiliser_rotational_damping",
                                              markerNumber=p_rigid, loadVector=[0.0] * 3))
    out = Stabiliser(spring, rotary, force, torque, stiffness, damping, rotational_damping, pos,
                     rot, rotational_stiffness, g_rigid, free_axis)
    follow_stabiliser(mbs, out, float(time[0]))
    return out


def follow_stabiliser(mbs, s: Stabiliser, t: float, vertical: float = 0.0) -> None:
    """The stabiliser's frame at the record's time ``t`` (from the pre-step function);
    ``vertical`` ∈ [0, 1]: how much of its stiffness and damping it has along the free axis
    (1 while the body settles onto its feet, then 0)."""
    t = float(np.clip(t, s.position.x[0], s.position.x[-1]))
    p, v = s.position(t), s.position(t, 1)
    r = s.rotation(t)
    w = r.apply(s.rotation(t, 1))   # RotationSpline's rate is in the body's axes
    k = np.full(3, s.stiffness)
    d = np.full(3, s.damping)
    k[s.free_axis] *= vertical
    d[s.free_axis] *= vertical
    mbs.SetObjectParameter(s.spring, "offset", p.tolist())
    mbs.SetObjectParameter(s.spring, "stiffness", k.tolist())
    mbs.SetObjectParameter(s.spring, "damping", d.tolist())
    rm = r.as_matrix()
    mbs.SetMarkerParameter(s.frame_marker, "localHT", exu.HT(rotation=rm,
                                                             translation=[0.0, 0.0, 0.0]))
    f_ff, m_ff = s.ahead(t)
    mbs.SetLoadParameter(s.force_load, "loadVector", (d * v + f_ff).tolist())
    mbs.SetLoadParameter(s.torque_load, "loadVector", (s.rotational_damping
                                                        * np.asarray(w, float) + m_ff).tolist())
    s.vertical = float(vertical)
    s.reference = (p, rm)


def stabiliser_loads(s: Stabiliser, time, rotations, positions, velocities, angular_velocities,
                     vertical=None) -> tuple[np.ndarray, np.ndarray]:
    """The stabiliser's force [N] and torque [N·mm] on the pelvis over a run, global, from the
    pelvis's recorded states (K,) and the record it follows: −k·(p − p_ref) − d·(v − v_ref), and
    −k_r·θ − d_r·(ω − ω_ref) with θ the rotation vector of R_refᵀ·R (small angles, the
    connector's Tait–Bryan angles to first order). ``vertical`` (K,): its share along the free
    axis at each time (default 0)."""
    time = np.clip(np.asarray(time, float), s.position.x[0], s.position.x[-1])
    p_ref, v_ref = s.position(time), s.position(time, 1)
    r_ref = s.rotation(time)
    w_ref = r_ref.apply(s.rotation(time, 1))
    share = np.ones((len(time), 3))
    share[:, s.free_axis] = 0.0 if vertical is None else np.asarray(vertical, float)
    force = -share * (s.stiffness * (np.asarray(positions) - p_ref)
                      + s.damping * (np.asarray(velocities) - v_ref))
    theta = (r_ref.inv() * Rotation.from_matrix(np.asarray(rotations))).as_rotvec()
    torque = -(s.rotational_stiffness * r_ref.apply(theta)
               + s.rotational_damping * (np.asarray(angular_velocities) - w_ref))
    f_ff, m_ff = s.ahead(time)
    return force + f_ff, torque + m_ff
