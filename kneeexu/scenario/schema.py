"""What a scenario file may say: frozen dataclasses validated by :mod:`kneeexu.scenario`.

Quantities are in internal units (mm, t, s, N, rad) once validated; a scenario may write them as
``"0.5 N*s/mm"`` or ``"10 deg"``. Field metadata carries the internal unit and bounds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal, Optional

from .body_schema import Body
from .gait_schema import GaitFD, GaitIK
from .laxity_schema import LaxityEnvelope
from .loop_schema import InvivoLoop, ResidualLoop
from .validate import LawChoice


def _q(unit: str, **bounds) -> dict:
    return {"unit": unit, **bounds}


class ContactLaw(LawChoice):
    """``law: {name: hertz | elastic_foundation, ...parameters}``."""

    family = "contact law"

    @classmethod
    def registry(cls):
        from ..tissues.elastic_foundation import ElasticFoundationParams
        from ..tissues.hertz_contact import HertzParams

        return {"hertz": HertzParams, "elastic_foundation": ElasticFoundationParams}


@dataclass(frozen=True)
class ContactPair:
    """One contact between a surface (its SDF is built) and the points of another surface."""

    sdf_surface: str  # mesh role in the knee geometry, e.g. "femur_cartilage"
    point_surface: str  # e.g. "tibia_cartilage_medial"
    mode: Literal["patch", "element", "elastic_foundation"]
    law: ContactLaw
    # Element mode: the point surface is cut into element_size x element_size patches (the
    # source's 3 mm x 3 mm patellar grid), each its own contact at its centre.
    element_size: float = field(default=3.0, metadata=_q("mm", positive=True))
    enabled: bool = True
    # Which points of the point surface take part (both optional): those within points_within
    # of the SDF surface at the imaging pose, and those off points_off (farther than 0.5 mm
    # from that surface). A bone's bare parts, e.g. the tibial spines: the tibia's bone, off its
    # cartilage, near the femoral cartilage.
    points_within: Optional[float] = field(default=None, metadata=_q("mm", positive=True))
    points_off: Optional[str] = None


@dataclass(frozen=True)
class Bundle:
    """One ligament bundle of the Blankevoort 1991 law."""

    stiffness: float = field(metadata=_q("N", positive=True))
    # Zero-load length: explicit, or from the imaging length and a reference strain
    # (l0 = L_imaging / (1 + reference_strain)); calibration later replaces either.
    l0: Optional[float] = field(default=None, metadata=_q("mm", positive=True))
    reference_strain: float = field(default=0.0, metadata={"range": (-0.5, 0.5)})
    # The insertion (origin) moved [mm] in its body's geometry frame (the default knee: the knee
    # frame at the imaging pose, x anterior, y proximal, z lateral): another subject's anatomy,
    # a footprint placed from an anatomical study, or a surgeon's transfer. l0 follows the new
    # length by the same rule.
    insertion_shift: tuple[float, ...] = field(default=(0.0, 0.0, 0.0), metadata=_q("mm"))
    origin_shift: tuple[float, ...] = field(default=(0.0, 0.0, 0.0), metadata=_q("mm"))


@dataclass(frozen=True)
class ExtraStrands:
    """smith2019.osim strands the source's bundle set leaves out, added as straight Blankevoort
    lines with smith2019's stiffness × ``stiffness_scale`` (0: off, the source's model).
    ``families``: strand name prefixes (kneeexu.knee.bundles). On the default knee: pCAP, MCLp
    and PFL mapped onto it (kneeexu.knee.default_strands)."""

    families: tuple[str, ...] = ("pCAP", "MCLp", "PFL")
    stiffness_scale: float = field(default=0.0, metadata={"range": (0.0, 5.0)})


@dataclass(frozen=True)
class Ligaments:
    law: Literal["blankevoort1991"] = "blankevoort1991"
    transition_strain: float = field(default=0.03, metadata={"positive": True})
    damping_lengthening: float = field(default=0.5, metadata=_q("N*s/mm", nonnegative=True))
    damping_shortening: float = field(default=0.01, metadata=_q("N*s/mm", nonnegative=True))
    bundles: dict[str, Bundle] = field(default_factory=lambda: MappingProxyType({}))
    extra_strands: ExtraStrands = field(default_factory=ExtraStrands)
    # Where a bundle's zero-load length comes from when it gives no l0: "imaging" (the
    # source's rule: the imaging-pose length, / (1 + reference_strain)) or, on the Lenhart
    # knee, "smith2019" (also / (1 + the merged strands' mean reference strain in
    # smith2019.osim): that model's calibration of this subject; meniscal horns keep imaging).
    l0_rule: Literal["imaging", "smith2019"] = "imaging"
    # Where the lengths that l0 divides are measured: "imaging" (the MRI pose) or "contact"
    # (the tibia seated on the femur in extension, both compartments sharing seating_force;
    # kneeexu.knee.contact_pose). Meniscal horns are measured at the imaging pose either way.
    l0_pose: Literal["imaging", "contact"] = "imaging"
    seating_force: float = field(default=20.0, metadata=_q("N", positive=True))


@dataclass(frozen=True)
class Geometry:
    # gc4_jw: the Grand Challenge implant knee (kneeexu.knee.implant), no menisci.
    knee: Literal["default", "lenhart2015", "gc4_jw"] = "default"
    # The Lenhart knee has no femoral cartilage mesh: it is built from the subchondral bone.
    femoral_cartilage_thickness: float = field(default=2.0, metadata=_q("mm", positive=True))
    sdf_spacing: float = field(default=0.5, metadata=_q("mm", positive=True))
    sdf_margin: float = field(default=3.0, metadata=_q("mm", positive=True))


@dataclass(frozen=True)
class Meniscus:
    """One meniscus: cut into wedges joined by 6x6 spring-dampers derived from tissue moduli
    (kneeexu.tissues.meniscus_matrix.from_tissue_moduli) unless ``matrix`` is given."""

    wedge_angle: float = field(default=0.17453292519943295, metadata=_q("rad", positive=True))
    youngs_circumferential: float = field(default=120.0, metadata=_q("MPa", positive=True))
    shear_modulus: float = field(default=57.7, metadata=_q("MPa", positive=True))
    # Damping matrix = damping_ratio x stiffness matrix [s].
    damping_ratio: float = field(default=0.01, metadata=_q("s", nonnegative=True))
    matrix: Optional[MeniscusMatrixBlock] = None


class MeniscusMatrixBlock(LawChoice):
    """An explicit 6x6 wedge-to-wedge matrix: ``{name: explicit, k_theta: ..., ...}``."""

    family = "meniscus matrix"

    @classmethod
    def registry(cls):
        from ..tissues.meniscus_matrix import MeniscusMatrixParams

        return {"explicit": MeniscusMatrixParams}


@dataclass(frozen=True)
class Quadriceps:
    """Constant tone on the patella along each muscle's line (source: 7.5 N on four lines)."""

    force_per_line: float = field(default=7.5, metadata=_q("N", nonnegative=True))
    lines: tuple[str, ...] = ("rectus_femoris", "vastus_medialis", "vastus_lateralis",
                              "vastus_intermedius")


@dataclass(frozen=True)
class MuscleTone:
    """Tone of the knee-crossing muscles of smith2019.osim (Lenhart knee): muscle name -> share
    (of its maximum isometric force, or its activation under the Hill law). Each pulls along a
    straight line from its last path point off the shank (or patella) to the first on it, read
    with the hip and ankle at the given angles; wraps are left out. Quadriceps muscles pull on
    the patella beside the ``quadriceps`` lines, the others on the tibia. Empty (or every share
    0): off, the source's knee (kneeexu.knee.tone)."""

    muscles: dict[str, float] = field(default_factory=lambda: MappingProxyType({}))
    # "constant": share x maximum force; "hill_rigid_tendon": the share as activation, the
    # force at each muscle's current length, passive force added (kneeexu.tissues.
    # hill_rigid_tendon).
    law: Literal["constant", "hill_rigid_tendon"] = "constant"
    hip_flexion: float = field(default=0.0, metadata=_q("rad"))
    ankle_flexion: float = field(default=0.0, metadata=_q("rad"))


@dataclass(frozen=True)
class Knee:
    menisci: dict[str, Meniscus] = field(default_factory=lambda: MappingProxyType(
        {"medial": Meniscus(), "lateral": Meniscus()}))
    quadriceps: Quadriceps = field(default_factory=Quadriceps)
    muscle_tone: MuscleTone = field(default_factory=MuscleTone)
    meniscus_contact: Optional[ContactLaw] = None  # default: the source's 19 / 3.37 / 0.1
    # "patch" (the source's Adams way: one force per wedge from its deepest point) or a smooth
    # per-point sum ("element" / "elastic_foundation"), which keeps Newton's residual
    # differentiable when the deepest point of a small wedge jumps between vertices.
    meniscus_contact_mode: Literal["patch", "element", "elastic_foundation"] = "patch"


@dataclass(frozen=True)
class Solver:
    step: float = field(default=1e-3, metadata=_q("s", positive=True))
    spectral_radius: float = field(default=0.8, metadata={"range": (0.0, 1.0)})
    newton_rel_tol: float = field(default=1e-6, metadata={"positive": True})
    newton_abs_tol: float = field(default=1e-6, metadata={"positive": True})
    max_step_halvings: int = field(default=3, metadata={"nonnegative": True})
    # A new Jacobian at every step instead of when modified Newton stalls: dearer per step, but
    # the whole walking body then needs no retry at a smaller step (docs/gait_fd.md).
    jacobian_update_per_step: bool = False
    # "full": a new Jacobian at every Newton iteration. On the anatomical knee in the walking
    # body the second iteration on a step's first Jacobian diverges at most steps, so modified
    # Newton pays three Jacobians and five or six iterations a step where full Newton needs two
    # or three of each (docs/gait_fd.md). Modified Newton stays the default: on the hinge body
    # one Jacobian serves many steps.
    newton: Literal["modified", "full"] = "modified"
    ligament_backend: Literal["symbolic", "python"] = "symbolic"
    record_period: float = field(default=1e-2, metadata=_q("s", positive=True))


@dataclass(frozen=True)
class FlexionSetup:
    """What every flexion experiment may change about the knee it flexes (fields shared by
    passive_flexion and dynamic_mri)."""

    # "tibiofemoral": femur, tibia, the bundles joining them and the two tibiofemoral contacts
    # only (no patella, menisci or quadriceps): the small knee the residual-loop tests fit.
    subsystem: Literal["full", "tibiofemoral"] = "full"
    # Constant external force on the tibia [N], tibia frame (x anterior, y proximal, z
    # lateral), at its reference point, ramped in with gravity: a strap or leg holder.
    tibial_force: tuple[float, ...] = field(default=(0.0, 0.0, 0.0), metadata=_q("N"))
    # The foot held by the apparatus resisting the shank's axial rotation (0: free, as the
    # source's knee); kneeexu.experiments.knee_system.add_shank_rotation_restraint.
    shank_rotation_stiffness: float = field(default=0.0,
                                            metadata=_q("N*mm/rad", nonnegative=True))
    # The residual loop's settings where the flexion is fitted to measurements; unused by a
    # plain run.
    loop: ResidualLoop = field(default_factory=ResidualLoop)


@dataclass(frozen=True)
class PassiveFlexion(FlexionSetup):
    """Settle, then prescribe knee flexion 0 -> max -> 0; other tibial and all patellar DOF free."""

    settle_time: float = field(default=0.2, metadata=_q("s", nonnegative=True))
    max_flexion: float = field(default=2.0943951023931953, metadata=_q("rad", positive=True))
    cycle_time: float = field(default=2.0, metadata=_q("s", positive=True))
    gravity: bool = True
    # The settle ends at rest, not at a fixed time: after settle_time (loads ramped in,
    # dampers gone) the knee is held at 0 until no moving body is faster than rest_speed and
    # rest_angular_speed (kneeexu.experiments.settle.RestStart); 0 = flex at
    # settle_time. If max_settle_time passes first, the flexion starts anyway and the run's
    # notes say how fast the knee still moved.
    rest_speed: float = field(default=0.0, metadata=_q("mm/s", nonnegative=True))
    rest_angular_speed: float = field(default=0.0, metadata=_q("rad/s", nonnegative=True))
    max_settle_time: float = field(default=2.0, metadata=_q("s", positive=True))
    pressure_map_angles: tuple[float, ...] = field(default=(0.0, 0.5235987755982988,
                                                            1.0471975511965976, 1.5707963267948966),
                                                   metadata=_q("rad"))


@dataclass(frozen=True)
class PatellarIndices(PassiveFlexion):
    """The Caton–Deschamps index and TT-TG measured on the knee settled in extension (the
    passive-flexion settle, ending at rest), then the model changed until each target is met:
    patellar height by the patellar tendon's length, TT-TG by moving its tibial insertion
    (kneeexu.experiments.patellar_indices)."""

    caton_deschamps_targets: tuple[float, ...] = field(default=(1.2, 0.8), metadata={
        "range": (0.3, 2.0)})
    tt_tg_targets: tuple[float, ...] = field(default=(20.0,), metadata=_q("mm"))
    index_tolerance: float = field(default=0.01, metadata={"positive": True})
    max_iterations: int = field(default=6, metadata={"positive": True})


@dataclass(frozen=True)
class LaxityBushings:
    """The source's Table 2.1: body–localizer bushing (its rotational part per radian here),
    marker–localizer bushing during the equilibrium and, softer, during the recorded motion
    (the source's rotational values then are 0: point springs carry no torque)."""

    body_stiffness: float = field(default=80.0, metadata=_q("N/mm", positive=True))
    body_rotational_stiffness: float = field(default=572.9577951308232,
                                             metadata=_q("N*mm/rad", positive=True))
    equilibrium_marker_stiffness: float = field(default=100.0, metadata=_q("N/mm", positive=True))
    marker_stiffness: float = field(default=10.0, metadata=_q("N/mm", positive=True))
    marker_damping: float = field(default=1.0, metadata=_q("N*s/mm", nonnegative=True))


@dataclass(frozen=True)
class ExaminerMotion:
    """The virtual examiner's laxity test: flexion 0 -> max -> 0 (minimum-jerk halves) with
    varus-valgus, internal-external rotation and anterior-posterior drawer oscillations on
    top, faded in and out so that the test starts and ends at the imaging pose. The thigh is
    swung about a hip centre above the knee (the femur is not still in a lab)."""

    duration: float = field(default=12.0, metadata=_q("s", positive=True))
    # Held still at the imaging pose before moving (a static trial): the localizer equilibrium
    # is found from the mean marker positions over it, not from one noisy frame.
    rest: float = field(default=1.0, metadata=_q("s", positive=True))
    max_flexion: float = field(default=2.0943951023931953, metadata=_q("rad", positive=True))
    varus_valgus: float = field(default=0.06981317007977318, metadata=_q("rad", nonnegative=True))
    internal_external: float = field(default=0.17453292519943295,
                                     metadata=_q("rad", nonnegative=True))
    drawer: float = field(default=4.0, metadata=_q("mm", nonnegative=True))
    thigh_swing: float = field(default=0.2617993877991494, metadata=_q("rad", nonnegative=True))
    hip_distance: float = field(default=400.0, metadata=_q("mm", positive=True))


@dataclass(frozen=True)
class LabRealism:
    """What the virtual lab adds to the exact marker paths (kneeexu.virtual_lab.Realism)."""

    rate: float = field(default=100.0, metadata=_q("Hz", positive=True))
    noise_sd: float = field(default=0.3, metadata=_q("mm", nonnegative=True))
    dropout_rate: float = field(default=0.2, metadata=_q("1/s", nonnegative=True))
    dropout_duration: float = field(default=0.05, metadata=_q("s", positive=True))
    skin_artifact: float = field(default=1.0, metadata=_q("mm", nonnegative=True))
    misplacement: float = field(default=3.0, metadata=_q("mm", nonnegative=True))
    misplacement_angle: float = field(default=0.05235987755982988,
                                      metadata=_q("rad", nonnegative=True))
    max_gap: float = field(default=0.2, metadata=_q("s", positive=True))
    # Zero-lag 4th-order Butterworth low-pass applied to the markers before the replay, as labs
    # do: the replay's marker dampers act on marker velocity, which differentiation makes noisy.
    filter_cutoff: float = field(default=6.0, metadata=_q("Hz", positive=True))
    seed: int = 7


@dataclass(frozen=True)
class LaxityCalibration:
    """Replay a laxity test through localizer bushings and calibrate the tibiofemoral
    bundles' zero-load lengths (the source's chapter 2)."""

    threshold: float = field(default=50.0, metadata=_q("N", positive=True))
    target_fraction: float = field(default=0.8, metadata={"range": (0.2, 1.0)})
    methods: tuple[str, ...] = ("source_rule", "force_law", "illinois")
    max_iterations: int = field(default=12, metadata={"positive": True})
    step: float = field(default=2e-3, metadata=_q("s", positive=True))
    # Put the femur frame's functional flexion axis on the model's (kneeexu.experiments.
    # functional_axis): undoes most of a misplaced femur localizer. False: the source's way.
    align_flexion_axis: bool = True
    bushings: LaxityBushings = field(default_factory=LaxityBushings)
    examiner: ExaminerMotion = field(default_factory=ExaminerMotion)
    lab: LabRealism = field(default_factory=LabRealism)


@dataclass(frozen=True)
class DynamicMri(FlexionSetup):
    """Simulate a dynamic-MRI experiment of the Lenhart subject (kneeexu.io.dynamic_mri):
    flexion prescribed from its .mot, its external load on the tibia, gravity as in the
    scanner; then compare with the measured kinematics and run the residual loop."""

    condition: Literal["passive", "inertia", "elastic"] = "passive"
    conditions: tuple[str, ...] = ("passive", "inertia", "elastic")
    settle_time: float = field(default=0.4, metadata=_q("s", nonnegative=True))
    # The .mot starts at 5 deg, the knee at its imaging pose: after the settle, flexion eases
    # in over this time (settle + ramp must end in the .mot's first, still second).
    flexion_ramp: float = field(default=0.5, metadata=_q("s", positive=True))
    end_time: Optional[float] = field(default=None, metadata=_q("s", positive=True))
    gravity: bool = True
    # Supine in the scanner: gravity points posterior in the femur frame (x anterior).
    gravity_vector: tuple[float, ...] = field(default=(-9810.0, 0.0, 0.0),
                                              metadata=_q("mm/s^2"))
    pressure_map_angles: tuple[float, ...] = field(default=(0.0, 0.3490658503988659,
                                                            0.6981317007977318),
                                                   metadata=_q("rad"))
    # True: only the validation before any fitting (each condition run once, compared with
    # its measurement: RMS, bias and R² per channel), no residual loop.
    validate_only: bool = False


class Experiment(LawChoice):
    """``experiment: {kind: <name>, ...}``."""

    family = "experiment kind"
    tag = "kind"

    @classmethod
    def registry(cls):
        return {"contact_check": ContactCheck, "passive_flexion": PassiveFlexion,
                "laxity_calibration": LaxityCalibration, "dynamic_mri": DynamicMri,
                "gait_ik": GaitIK, "gait_fd": GaitFD, "invivo_loop": InvivoLoop,
                "laxity_envelope": LaxityEnvelope, "patellar_indices": PatellarIndices}


@dataclass(frozen=True)
class ContactCheck:
    """Push the tibia onto the fixed femur along the femoral axis and record contact forces."""

    approach: tuple[float, ...] = field(default=(0.0, 0.25, 0.5, 0.75, 1.0), metadata=_q("mm"))
    flexion_angles: tuple[float, ...] = field(default=(0.0,), metadata=_q("rad"))


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str = ""
    geometry: Geometry = field(default_factory=Geometry)
    ligaments: Ligaments = field(default_factory=Ligaments)
    contacts: dict[str, ContactPair] = field(default_factory=lambda: MappingProxyType({}))
    knee: Knee = field(default_factory=Knee)
    solver: Solver = field(default_factory=Solver)
    experiment: Optional[Experiment] = None
    body: Optional[Body] = None
