"""A knee's surfaces and reference pose, from the generated default knee or the real MRI knee.

Both sources give the same description, so one code path serves both: bodies ``femur``,
``tibia``, ``patella``, ``meniscus_medial``, ``meniscus_lateral``; surfaces by role (meshes in mm,
each in its body's frame); each body's frame pose in the femur frame at the reference (imaging)
pose; and notes saying what was derived rather than read (e.g. the Lenhart femoral cartilage,
built by offsetting the subchondral bone). Frame convention: x anterior, y superior, z lateral
(right knee). No Exudyn here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
import scipy.sparse as sp
import trimesh
from scipy.sparse.csgraph import connected_components

from ..errors import GeometryError
from ..io.mesh import load_mesh
from ..paths import jam_knee_dir, shared_data_dir

BODIES = ("femur", "tibia", "patella", "meniscus_medial", "meniscus_lateral")
ROLES = ("femur_cartilage", "tibia_cartilage", "tibia_cartilage_medial", "tibia_cartilage_lateral",
         "patella_cartilage", "meniscus_medial", "meniscus_lateral",
         "femur_bone", "tibia_bone", "patella_bone")

# Lenhart/Smith OpenSim body names -> ours.
LENHART_BODIES = {"femur_distal_r": "femur", "tibia_proximal_r": "tibia", "patella_r": "patella",
                  "meniscus_medial_r": "meniscus_medial", "meniscus_lateral_r": "meniscus_lateral"}


@dataclass(frozen=True)
class Surface:
    role: str
    body: str
    mesh: trimesh.Trimesh  # mm, in the body's frame
    origin: str  # the file read, or how it was derived


@dataclass(frozen=True)
class Pose:
    """A body frame in the femur frame: x_femur = rotation @ x_body + translation [mm]."""

    rotation: np.ndarray
    translation: np.ndarray

    @staticmethod
    def identity() -> "Pose":
        return Pose(np.eye(3), np.zeros(3))

    def apply(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points, float) @ self.rotation.T + self.translation


@dataclass(frozen=True)
class KneeGeometry:
    source: str
    surfaces: MappingProxyType
    reference_poses: MappingProxyType  # body -> Pose at the imaging pose
    # Knee flexion: tibia rotates by +angle about this axis (point [mm], unit direction) in the
    # femur frame, so that flexion moves the distal tibia posteriorly.
    flexion_axis: tuple = ((0.0, 0.0, 0.0), (0.0, 0.0, -1.0))
    notes: tuple[str, ...] = ()
    landmarks: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    # What is derived from the meshes alone, by key (see derived); not copied by replace().
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def derived(self, key, build):
        """``build()``, computed once per geometry and ``key``: a knee is described again for
        every run of a loop or sweep, and its articular sheets and meniscus wedges cost
        three times the simulation of a short flexion. Callers treat the result as read-only."""
        if key not in self._derived:
            self._derived[key] = build()
        return self._derived[key]

    def flexed_pose(self, body: str, angle: float) -> Pose:
        """``body``'s reference pose with the knee flexed by ``angle`` [rad] as a rigid rotation
        about the flexion axis (the femur, and bodies carried by it, stay put)."""
        base = self.reference_poses[body]
        if body in ("femur", "patella"):
            return base
        point, direction = (np.asarray(v, float) for v in self.flexion_axis)
        r = rotation_about(direction, angle)
        return Pose(r @ base.rotation, r @ (base.translation - point) + point)

    def surface(self, role: str) -> Surface:
        if role not in self.surfaces:
            raise GeometryError(f"knee '{self.source}' has no surface '{role}'",
                                expected="one of " + ", ".join(self.surfaces))
        return self.surfaces[role]

    def contact_surface(self, role: str) -> trimesh.Trimesh:
        """The surface a contact's signed-distance field is built from: the mesh itself, or for a
        closed cartilage solid on a body that also has a ``<body>_bone`` surface, its articular
        sheet (:func:`kneeexu.anatomy.cartilage.articular_surface`: depth then grows past
        half the cartilage thickness)."""
        from ..anatomy.cartilage import articular_surface
        from ..anatomy.topology import topology

        s = self.surface(role)
        bone = f"{s.body}_bone"
        if role == bone or bone not in self.surfaces:
            return s.mesh
        return self.derived(("contact_surface", role), lambda: (
            articular_surface(s.mesh, self.surfaces[bone].mesh, source=s.origin)
            if topology(s.mesh).is_closed else s.mesh))

    def in_femur_frame(self, role: str) -> trimesh.Trimesh:
        """The surface placed at the reference pose, in the femur frame."""
        s = self.surface(role)
        pose = self.reference_poses[s.body]
        m = s.mesh.copy()
        m.vertices = pose.apply(m.vertices)
        return m


def rotation_about(direction, angle: float) -> np.ndarray:
    """Rotation matrix of ``angle`` [rad] about unit ``direction`` (right hand)."""
    a = np.asarray(direction, float) / np.linalg.norm(direction)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def face_components(mesh: trimesh.Trimesh) -> list[np.ndarray]:
    """Face index arrays of the mesh's edge-connected pieces, largest first."""
    n = len(mesh.faces)
    adj = mesh.face_adjacency
    graph = sp.coo_matrix((np.ones(len(adj)), (adj[:, 0], adj[:, 1])), shape=(n, n))
    k, labels = connected_components(graph, directed=False)
    parts = [np.flatnonzero(labels == i) for i in range(k)]
    return sorted(parts, key=len, reverse=True)


def split_medial_lateral(mesh: trimesh.Trimesh, *, source: str) -> tuple[trimesh.Trimesh, trimesh.Trimesh]:
    """Split a tibial cartilage mesh of two plateaus into (medial, lateral) by its two largest
    pieces; medial is the one at smaller z (z lateral for a right knee)."""
    parts = face_components(mesh)
    if len(parts) < 2 or len(parts[1]) < 0.2 * len(parts[0]):
        raise GeometryError("tibial cartilage is not two separate plateaus", file=source,
                            expected="two edge-connected pieces (medial and lateral)",
                            got=f"{len(parts)} piece(s)")
    a, b = (mesh.submesh([p], append=True, repair=False) for p in parts[:2])
    return (a, b) if a.triangles_center[:, 2].mean() < b.triangles_center[:, 2].mean() else (b, a)


# Loaded knees by geometry section and data folder (see load_knee).
_LOADED: dict = {}


def load_knee(spec) -> KneeGeometry:
    """The knee a scenario's ``geometry`` section names, loaded once per process and data
    folder: a loop, sweep or study describes the knee again for every run, and a loaded
    geometry keeps what it derives (:meth:`KneeGeometry.derived`)."""
    key = (spec, str(shared_data_dir()))
    if key not in _LOADED:
        _LOADED[key] = _load_knee(spec)
    return _LOADED[key]


def _load_knee(spec) -> KneeGeometry:
    if spec.knee == "lenhart2015":
        return lenhart2015(femoral_cartilage_thickness=spec.femoral_cartilage_thickness)
    if spec.knee == "default":
        return default_knee()
    if spec.knee == "gc4_jw":
        from .implant import gc4_jw

        return gc4_jw()
    raise GeometryError(f"unknown knee '{spec.knee}'", key="geometry.knee",
                        expected="default, lenhart2015 or gc4_jw")


# Manifest mesh name -> (role, body) of the generated default knee; the tibial cartilage of both
# plateaus ("tibia_cartilage") is the union of the two plateau meshes.
DEFAULT_KNEE_MESHES = ("femur_bone", "femur_cartilage", "tibia_bone", "tibia_cartilage_medial",
                       "tibia_cartilage_lateral", "patella_bone", "patella_cartilage",
                       "meniscus_medial", "meniscus_lateral")


def default_knee(manifest: Path | None = None) -> KneeGeometry:
    """The embedded default knee generated by :mod:`kneeexu.anatomy.default_knee`.

    ``manifest``: a ``default_knee.yaml`` to read; by default the project's copy under
    ``geometry/default_knee``, generated first if missing or stale (about 2 s). Meshes are in mm
    and every body frame coincides with the knee frame at the imaging pose (full extension), so
    every reference pose is the identity. Landmarks (ligament, tendon, horn and muscle lines,
    axes) are the manifest's :class:`~kneeexu.anatomy.default_knee.Landmark` objects, in the
    knee frame = each body's frame. The flexion axis is the ``flexion_axis`` landmark's line,
    through its midpoint, directed so that +angle moves the distal tibia posteriorly.
    """
    from ..anatomy.default_knee import ensure_default_knee, load_manifest

    path = Path(manifest) if manifest is not None else ensure_default_knee()
    knee = load_manifest(path)
    surfaces = {}
    for name in DEFAULT_KNEE_MESHES:
        entry = knee.mesh(name)
        if entry.body not in BODIES:
            raise GeometryError(f"mesh '{name}' is on unknown body '{entry.body}'", file=path,
                                key=f"meshes.{name}.body", expected="one of " + ", ".join(BODIES))
        if not entry.path.is_file():
            raise GeometryError("default knee mesh file missing", file=entry.path,
                                expected="a file written with the manifest (regenerate with "
                                         "python -m kneeexu.anatomy.default_knee)")
        surfaces[name] = Surface(name, entry.body, load_mesh(entry.path, units=entry.unit),
                                 entry.path.name)
    med, lat = surfaces["tibia_cartilage_medial"], surfaces["tibia_cartilage_lateral"]
    both = trimesh.util.concatenate([med.mesh, lat.mesh])
    surfaces["tibia_cartilage"] = Surface("tibia_cartilage", "tibia", both,
                                          f"{med.origin} + {lat.origin}")
    poses = {b: Pose.identity() for b in BODIES}
    if "flexion_axis" not in knee.landmarks:
        raise GeometryError("default knee manifest has no flexion axis", file=path,
                            key="landmarks.flexion_axis", expected="an axis landmark")
    lm = knee.landmarks["flexion_axis"]
    direction = (lm.point2 - lm.point1) / np.linalg.norm(lm.point2 - lm.point1)
    # Orient the axis so +angle carries a point far down the tibia posteriorly (-x).
    distal = np.array([0.0, -300.0, 0.0])
    centre = 0.5 * (lm.point1 + lm.point2)
    moved = rotation_about(direction, 0.1) @ (distal - centre) + centre
    if moved[0] > distal[0]:
        direction = -direction
    axis = (tuple(float(x) for x in centre), tuple(float(x) for x in direction))
    notes = (f"default knee generated by kneeexu.anatomy.default_knee (version "
             f"{knee.generator_version}, source {knee.source_sha256[:12]}): {path}",
             "reference pose: the imaging pose (full extension); every body frame is the knee frame",
             "tibial cartilage of both plateaus = the medial and lateral plateau meshes together")
    return KneeGeometry("default", MappingProxyType(surfaces), MappingProxyType(poses), axis,
                        notes, MappingProxyType(dict(knee.landmarks)))


def lenhart2015(*, femoral_cartilage_thickness: float = 2.0, data_dir: Path | None = None) -> KneeGeometry:
    """The Lenhart 2015 / Smith 2019 MRI knee from ``../shared/data/jam_healthy_knee``.

    Meshes are in metres in their OpenSim body frames; reference poses come from the models'
    joint default coordinates (``smith2019.osim``, which adds the menisci). The data set lacks a
    femoral cartilage surface: it is the subchondral bone offset along its vertex normals.
    """
    from ..anatomy.cartilage import offset_surface
    from ..io.osim import read_osim
    from ..io.osim_joints import child_pose_in_parent_body

    d = Path(data_dir) if data_dir else jam_knee_dir()
    if not d.is_dir():
        raise GeometryError("real knee data folder not found", file=d,
                            expected="../shared/data/jam_healthy_knee (or $KNEEEXU_SHARED_DATA)")
    # Reference pose: smith2019.osim's joint defaults (knee 2 mm anterior, 3 mm distal, 1 deg
    # abduction; patella as in Lenhart). Its meniscus meshes were placed for that knee pose: at
    # Lenhart's all-zero knee they overlap the femoral cartilage by more than 3 mm (7.4 kN).
    lenhart = read_osim(d / "lenhart2015.osim")
    smith = read_osim(d / "smith2019.osim")
    poses = {"femur": Pose.identity()}
    for model in (smith, lenhart):
        for joint in model.joints.values():
            child = LENHART_BODIES.get(joint.child.body)
            if joint.parent.body == "femur_distal_r" and child and child not in poses:
                poses[child] = Pose(*child_pose_in_parent_body(joint))
    for joint in smith.joints.values():
        child = LENHART_BODIES.get(joint.child.body)
        if joint.parent.body == "tibia_proximal_r" and child:
            r, t = child_pose_in_parent_body(joint)
            tib = poses["tibia"]
            poses[child] = Pose(tib.rotation @ r, tib.apply(t))
    missing = [b for b in BODIES if b not in poses]
    if missing:
        raise GeometryError(f"no joint places bodies {missing}", file=d / "smith2019.osim")

    def read(name):
        return load_mesh(d / name, units="m")

    surfaces = {}
    thickness = femoral_cartilage_thickness
    bone = read("lenhart2015-R-femur-subchondral-bone.stl")
    surfaces["femur_cartilage"] = Surface(
        "femur_cartilage", "femur", offset_surface(bone, thickness),
        f"lenhart2015-R-femur-subchondral-bone.stl offset {thickness:g} mm along vertex normals")
    tibial = read("lenhart2015-R-tibia-cartilage.stl")
    surfaces["tibia_cartilage"] = Surface("tibia_cartilage", "tibia", tibial,
                                          "lenhart2015-R-tibia-cartilage.stl")
    med, lat = split_medial_lateral(tibial, source=str(d / "lenhart2015-R-tibia-cartilage.stl"))
    surfaces["tibia_cartilage_medial"] = Surface("tibia_cartilage_medial", "tibia", med,
                                                 "lenhart2015-R-tibia-cartilage.stl (medial piece)")
    surfaces["tibia_cartilage_lateral"] = Surface("tibia_cartilage_lateral", "tibia", lat,
                                                  "lenhart2015-R-tibia-cartilage.stl (lateral piece)")
    for role, body, name in [("patella_cartilage", "patella", "lenhart2015-R-patella-cartilage.stl"),
                             ("patella_bone", "patella", "lenhart2015-R-patella-bone.stl"),
                             ("tibia_bone", "tibia", "lenhart2015-R-tibia-bone.stl"),
                             ("meniscus_medial", "meniscus_medial", "smith2019-R-medial-meniscus.stl"),
                             ("meniscus_lateral", "meniscus_lateral", "smith2019-R-lateral-meniscus.stl")]:
        surfaces[role] = Surface(role, body, read(name), name)
    notes = (f"femoral cartilage is not in the data set: built by offsetting "
             f"lenhart2015-R-femur-subchondral-bone.stl by {thickness:g} mm along its vertex normals",
             "reference pose: smith2019.osim knee and patellofemoral joint defaults (the pose its "
             "meniscus meshes fit); menisci placed on the tibia by its meniscus joints",
             "source: Lenhart et al. 2015, Smith et al. 2019 (jam-resources, Apache-2.0)")
    flex = lenhart.joints["knee_r"].spatial_transform[0]
    # OpenSim's knee_flex_r drives rotation1 with slope -1 about +z: flexion is about -z.
    direction = np.sign(flex.function.slope) * np.asarray(flex.axis, float)
    axis = ((0.0, 0.0, 0.0), tuple(direction))
    return KneeGeometry("lenhart2015", MappingProxyType(surfaces), MappingProxyType(poses),
                        axis, notes)
