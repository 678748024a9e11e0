"""Triangle-mesh files in and out, converted to and from internal millimetres.

Mesh files carry no unit; the caller declares it (the Lenhart/Smith knee meshes are in metres,
hence the default). Loading merges coincident corners, so an STL triangle soup comes back as a
connected surface whose topology (open/closed) can be checked.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import trimesh

from ..errors import GeometryError, InputError
from ..units import parse_unit

FORMATS = (".stl", ".ply", ".obj")


def _length_factor(units: str, path) -> float:
    try:
        unit = parse_unit(units)
    except InputError as exc:
        raise InputError(str(exc), file=path, key="units") from None
    if unit.dim != (1, 0, 0):
        raise InputError(f"'{units}' is not a length unit", file=path, key="units",
                         expected="a length unit such as 'm' or 'mm'", got=units)
    return unit.factor


def _format_of(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise InputError("unknown mesh format", file=path,
                         expected="a file ending in " + ", ".join(FORMATS), got=path.suffix or "")
    return suffix[1:]


def load_mesh(path, units: str = "m") -> trimesh.Trimesh:
    """Read an STL, PLY or OBJ surface; return it in mm with coincident vertices merged.

    ``units`` is the length unit the file's coordinates are in. Raises ``InputError`` naming the
    file for a missing file, an unknown extension or an unreadable file, and ``GeometryError``
    (an ``InputError``) for a file without triangles.
    """
    path = Path(path)
    file_type = _format_of(path)
    factor = _length_factor(units, path)
    if not path.is_file():
        raise InputError("mesh file not found", file=path,
                         expected=f"an existing {file_type.upper()} file")
    try:
        loaded = trimesh.load(str(path), file_type=file_type, force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for corrupt files; all are input errors
        raise InputError(f"cannot read mesh: {type(exc).__name__}: {exc}", file=path,
                         expected=f"a valid {file_type.upper()} surface") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise GeometryError("empty mesh: the file holds no triangles", file=path,
                            expected="a surface with at least one triangle")
    vertices = np.asarray(loaded.vertices, dtype=np.float64) * factor
    if not np.isfinite(vertices).all():
        raise GeometryError("mesh has non-finite vertex coordinates", file=path,
                            expected="finite coordinates")
    # OBJ/PLY corners split by texture or normal attributes must still be merged for topology.
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.asarray(loaded.faces, dtype=np.int64),
                           process=True)
    mesh.metadata["source_file"] = str(path)
    mesh.metadata["source_units"] = units
    return mesh


def save_mesh(mesh: trimesh.Trimesh, path, units: str = "mm") -> Path:
    """Write ``mesh`` (internal mm) to STL/PLY/OBJ with coordinates in ``units``; return the path.

    Binary STL stores float32, so a round trip through STL is exact only to about 1e-7 relative.
    """
    path = Path(path)
    file_type = _format_of(path)
    factor = _length_factor(units, path)
    out = trimesh.Trimesh(vertices=np.asarray(mesh.vertices, dtype=np.float64) / factor,
                          faces=np.asarray(mesh.faces, dtype=np.int64), process=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    out.export(str(path), file_type=file_type)
    return path


def mesh_hash(mesh: trimesh.Trimesh) -> str:
    """Hex sha256 of the vertex (float64) and face (int64) arrays: a stable cache key.

    Depends on vertex order and exact coordinates, not on cached trimesh state or platform
    byte order.
    """
    v = np.ascontiguousarray(mesh.vertices, dtype="<f8")
    f = np.ascontiguousarray(mesh.faces, dtype="<i8")
    h = hashlib.sha256()
    h.update(f"v{v.shape[0]}f{f.shape[0]};".encode())
    h.update(v.tobytes())
    h.update(f.tobytes())
    return h.hexdigest()
