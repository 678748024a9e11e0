"""Marker clusters (localizers) fixed to a bone; marker positions in the body frame [mm]."""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from scipy.spatial.transform import Rotation

from kneeexu.errors import InputError


# eq=False: positions are arrays, so field equality/hashing would be ambiguous; compare markers.
@dataclass(frozen=True, eq=False)
class Localizer:
    """A rigid marker cluster on ``body``; ``markers``: name -> (3,) position [mm], body frame."""

    name: str
    body: str
    markers: MappingProxyType

    def __post_init__(self):
        if not self.markers:
            raise InputError(f"localizer '{self.name}' has no markers", key="markers")
        pts = {}
        for k, v in dict(self.markers).items():
            p = np.array(v, dtype=float)
            if p.shape != (3,) or not np.all(np.isfinite(p)):
                raise InputError(f"localizer '{self.name}': marker '{k}' position", key=str(k),
                                 expected="3 finite numbers [mm]", got=np.asarray(v).tolist())
            p.flags.writeable = False  # frozen means frozen: no in-place edits of the positions
            pts[str(k)] = p
        object.__setattr__(self, "markers", MappingProxyType(pts))

    @property
    def names(self) -> list[str]:
        return list(self.markers)

    def local(self) -> np.ndarray:
        """(M, 3) marker positions [mm] in the body frame, in ``names`` order."""
        return np.array([self.markers[n] for n in self.markers])

    def centroid(self) -> np.ndarray:
        return self.local().mean(axis=0)

    def to_json(self) -> dict:
        return {"name": self.name, "body": self.body,
                "markers": {k: v.tolist() for k, v in self.markers.items()}}


def _plate_axes(normal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = np.asarray(normal, dtype=float)
    norm = np.linalg.norm(n)
    if n.shape != (3,) or not norm > 0:
        raise InputError("cluster normal", key="normal", expected="a non-zero 3-vector",
                         got=np.asarray(normal).tolist())
    n = n / norm
    # Any helper not parallel to n gives a valid in-plane basis; pick the least aligned axis.
    helper = np.eye(3)[np.argmin(np.abs(n))]
    e1 = np.cross(n, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1), n


def localizer_cluster(name: str, body: str, centre, normal, size: float = 40.0,
                      height: float = 10.0) -> Localizer:
    """Four markers on the corners of a ``size`` x ``size`` [mm] plate centred at ``centre``
    (body frame, mm) with plate normal ``normal``; marker 4 is raised by ``height`` [mm] along the
    normal so the cluster is not coplanar. Names ``f"{name}{i}"``, i = 1..4."""
    if not size > 0:
        raise InputError("cluster size", key="size", expected="> 0 mm", got=size)
    c = np.asarray(centre, dtype=float)
    if c.shape != (3,):
        raise InputError("cluster centre", key="centre", expected="a 3-vector [mm]",
                         got=np.asarray(centre).tolist())
    e1, e2, n = _plate_axes(normal)
    h = size / 2.0
    corners = [(h, h, 0.0), (-h, h, 0.0), (-h, -h, 0.0), (h, -h, height)]
    markers = {f"{name}{i}": c + a * e1 + b * e2 + z * n
               for i, (a, b, z) in enumerate(corners, start=1)}
    return Localizer(name, body, markers)


def misplaced(localizer: Localizer, translation=(0.0, 0.0, 0.0),
              rotation_deg=(0.0, 0.0, 0.0)) -> Localizer:
    """The same cluster moved rigidly in the body frame: rotated by the rotation vector
    ``rotation_deg`` [deg] about its centroid, then translated by ``translation`` [mm].
    Models the strap sitting elsewhere on the leg than where it was imaged."""
    t = np.asarray(translation, dtype=float).reshape(3)
    r = Rotation.from_rotvec(np.asarray(rotation_deg, dtype=float).reshape(3),
                             degrees=True).as_matrix()
    c = localizer.centroid()
    moved = {k: r @ (p - c) + c + t for k, p in localizer.markers.items()}
    return Localizer(localizer.name, localizer.body, moved)
