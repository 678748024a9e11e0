"""Mesh contact between rigid bodies: signed-distance fields and a compiled contact kernel.

Units: mm, N, s, MPa. No Exudyn here; the model builder wraps :class:`MeshContact`.
"""

from .mesh_contact import ContactResult, MeshContact
from .points import vertex_points
from .sdf import SignedDistanceField, build_sdf

__all__ = ["ContactResult", "MeshContact", "SignedDistanceField", "build_sdf", "vertex_points"]
