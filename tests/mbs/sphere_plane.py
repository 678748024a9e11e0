"""A sphere–plane Hertz contact with the mesh-contact interface, for testing the builder.

Not a stub: real physics (the tissue module's Hertz law with ramped damping), the same
``evaluate(pose_a, pose_b, vel_a, vel_b, want_jacobian)`` signature and conventions as the mesh
contact kernel: body a carries the plane, body b the sphere; forces [N] and torques [N·mm] are
global, each torque about that body's reference point (its pose position).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kneeexu.tissues import hertz_contact


@dataclass
class ContactResult:
    force_a: np.ndarray
    torque_a: np.ndarray
    force_b: np.ndarray
    torque_b: np.ndarray
    jacobian: np.ndarray | None = None
    penetration: float = 0.0


class SpherePlaneContact:
    """Plane through ``plane_point`` [mm] with outward unit ``plane_normal`` in body a's frame;
    sphere of ``radius`` [mm] centred at ``sphere_center`` [mm] in body b's frame."""

    def __init__(self, plane_point, plane_normal, sphere_center, radius,
                 params: hertz_contact.HertzParams = hertz_contact.CARTILAGE):
        self.plane_point = np.asarray(plane_point, dtype=float)
        n = np.asarray(plane_normal, dtype=float)
        self.plane_normal = n / np.linalg.norm(n)
        self.sphere_center = np.asarray(sphere_center, dtype=float)
        self.radius = float(radius)
        self.params = params
        self.calls = 0

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        self.calls += 1
        (pa, ra), (pb, rb) = pose_a, pose_b
        (va, wa), (vb, wb) = vel_a, vel_b
        n = ra @ self.plane_normal
        center = pb + rb @ self.sphere_center
        plane = pa + ra @ self.plane_point
        delta = self.radius - float(n @ (center - plane))
        contact_point = center - self.radius * n
        # Approach speed of the two material points at the contact point.
        v_sphere = vb + np.cross(wb, contact_point - pb)
        v_plane = va + np.cross(wa, contact_point - pa)
        delta_rate = -float(n @ (v_sphere - v_plane))
        f = float(hertz_contact.force(delta, delta_rate, self.params))
        force_b = f * n
        force_a = -force_b
        return ContactResult(force_a, np.cross(contact_point - pa, force_a),
                             force_b, np.cross(contact_point - pb, force_b),
                             None, delta)
