"""Candidate effects: named, bounded, parameterised changes to a scenario, off by default.

An effect turns parameter values into scenario overrides (the nested mapping
:func:`kneeexu.scenario.load` takes), so the same model code runs with or without it, and the
residual loop (kneeexu.attribution) can fit, rank and apply effects without knowing what they change.
Parameters are in internal units (mm, s, N, [-]) with bounds; every effect has neutral values
that leave the scenario as it is. A comparison effect (``adjust`` given) changes how predictions
are compared with measurements (a clock offset, a measurement frame offset), not the model: its
overrides are empty and ``adjust(predicted, values)`` returns the changed predicted channels.

Effects are declared in :data:`EFFECTS`, one place; :func:`overrides` applies several at once.
No Exudyn here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from .errors import InputError
from .knee.quadriceps import LENHART_QUADRICEPS
from .units import parse_unit

# Bundle groups, by the source's bundle names (scenario ligaments.bundles keys).
GROUPS = {
    "cruciates": ("ACL_AM", "ACL_PL", "PCL_AL", "PCL_PM"),
    "collaterals": ("LCL_A", "LCL_I", "LCL_P", "sMCL_A", "sMCL_I", "sMCL_P", "dMCL_A", "dMCL_P"),
    "patellar_tendon": ("PT_1", "PT_2", "PT_3"),
    "retinacula": ("MPFL_1", "MPFL_2", "MPFL_3", "LPFL_1", "LPFL_2", "LPFL_3"),
    "horns": ("MA", "MP", "LA", "LP", "AIML"),
}


@dataclass(frozen=True)
class Parameter:
    """One effect parameter: internal ``unit``, bounds [lower, upper], the neutral value and
    the finite-difference step a signature uses (default 5 % of the range)."""

    name: str
    unit: str
    lower: float
    upper: float
    neutral: float
    step: float | None = None

    @property
    def difference_step(self) -> float:
        return self.step if self.step is not None else 0.05 * (self.upper - self.lower)

    def check(self, value: float, effect: str) -> float:
        v = float(value)
        if not (self.lower <= v <= self.upper):
            raise InputError(f"effect '{effect}': parameter '{self.name}' out of bounds",
                             key=f"{effect}.{self.name}",
                             expected=f"{self.lower:g} ≤ value ≤ {self.upper:g} {self.unit}",
                             got=value)
        return v


@dataclass(frozen=True)
class Effect:
    """A named change: ``build(scenario, values) -> overrides`` with values by parameter name."""

    name: str
    description: str
    parameters: tuple[Parameter, ...]
    build: Callable = field(repr=False)
    # (predicted {name: Series}, values) -> predicted; None: the effect changes the model.
    adjust: Callable | None = field(default=None, repr=False)
    # What it changes: "knee" (any knee experiment) or "gait" (a gait forward dynamics).
    level: str = "knee"

    @property
    def comparison(self) -> bool:
        return self.adjust is not None

    @property
    def n_parameters(self) -> int:
        return len(self.parameters)

    def neutral(self) -> dict[str, float]:
        return {p.name: p.neutral for p in self.parameters}

    def values(self, values: Mapping[str, float] | None = None) -> dict[str, float]:
        """Checked values: the neutral ones, updated by ``values`` (unknown names refused)."""
        out = self.neutral()
        known = {p.name: p for p in self.parameters}
        for k, v in (values or {}).items():
            if k not in known:
                raise InputError(f"effect '{self.name}' has no parameter '{k}'",
                                 key=f"{self.name}.{k}", expected=", ".join(known) or "none")
            out[k] = known[k].check(v, self.name)
        return out

    def overrides(self, scenario, values: Mapping[str, float] | None = None) -> dict:
        """Scenario overrides for ``values`` (neutral where not given)."""
        if self.comparison:
            return {}
        if self.level == "gait" and not hasattr(scenario.experiment, "fd"):
            raise InputError(f"effect '{self.name}' changes a gait forward dynamics",
                             key="experiment.kind", expected="gait_fd",
                             got=type(scenario.experiment).__name__)
        return self.build(scenario, self.values(values))

    def adjusted(self, predicted: Mapping, values: Mapping[str, float] | None = None) -> dict:
        """The predicted channels as the comparison sees them (unchanged for model effects)."""
        return dict(predicted) if self.adjust is None else self.adjust(dict(predicted),
                                                                       self.values(values))


# Pre-strain bounds per group: ±8 % for ligaments; the patellar tendon's length varies more
# between people (patella alta and baja: Insall–Salvati ratio 0.8–1.2), so ±20 %.
PRESTRAIN_BOUND = {"patellar_tendon": 0.2}


def _prestrain(group: str):
    """Shorten (positive pre-strain) or lengthen every bundle of the group: l0 → l0 / (1 + Δε),
    with l0 the scenario's explicit l0 or, without one, through the reference strain."""
    def build(scenario, v):
        d = v["strain"]
        bundles = {}
        for name in GROUPS[group]:
            b = scenario.ligaments.bundles.get(name)
            if b is None:
                continue
            if b.l0 is not None:
                bundles[name] = {"l0": b.l0 / (1.0 + d)}
            else:
                bundles[name] = {"reference_strain": (1.0 + b.reference_strain) * (1.0 + d) - 1.0}
        return {"ligaments": {"bundles": bundles}} if bundles else {}
    return Effect(f"prestrain_{group}",
                  f"pre-strain of the {group.replace('_', ' ')} (zero-load lengths / (1 + Δε))",
                  (Parameter("strain", "1", -PRESTRAIN_BOUND.get(group, 0.08),
                             PRESTRAIN_BOUND.get(group, 0.08), 0.0, step=0.008),), build)


def _contact_stiffness(scenario, v):
    # Hertz pairs by their stiffness, elastic-foundation pairs by their modulus (force ∝ E).
    s, out = v["scale"], {}
    for name, pair in scenario.contacts.items():
        for key in ("stiffness", "youngs_modulus"):
            if hasattr(pair.law, key):
                out[name] = {"law": {key: getattr(pair.law, key) * s}}
    return {"contacts": out} if out else {}


def _quadriceps_tone(scenario, v):
    # Both ways a scenario gives the quadriceps tone: per line, and as the quadriceps muscles'
    # shares in knee.muscle_tone (kneeexu.knee.tone).
    knee = {"quadriceps": {"force_per_line": scenario.knee.quadriceps.force_per_line
                           * v["scale"]}}
    shares = {m: s * v["scale"] for m, s in scenario.knee.muscle_tone.muscles.items()
              if m in LENHART_QUADRICEPS.values()}
    if shares:
        knee["muscle_tone"] = {"muscles": shares}
    return {"knee": knee}


def _flexor_tone(scenario, v):
    shares = {m: s * v["scale"] for m, s in scenario.knee.muscle_tone.muscles.items()
              if m not in LENHART_QUADRICEPS.values()}
    return {"knee": {"muscle_tone": {"muscles": shares}}} if shares else {}


def _cartilage_thickness(scenario, v):
    return {"geometry": {"femoral_cartilage_thickness": v["thickness"]}}


def _extra_strands(scenario, v):
    return {"ligaments": {"extra_strands": {"stiffness_scale": v["scale"]}}}


def _shank_rotation(scenario, v):
    return {"experiment": {"shank_rotation_stiffness": v["stiffness"]}}


def _tibial_load(scenario, v):
    return {"experiment": {"tibial_force": [v["anterior"], 0.0, v["lateral"]]}}


# The knee's flexors on the right leg (lenhart2015's names): hamstrings and gastrocnemius,
# whose co-contraction with the quadriceps presses the knee together in stance.
KNEE_FLEXORS = ("bflh_r", "bfsh_r", "semimem_r", "semiten_r", "gaslat_r", "gasmed_r")


def _co_contraction(scenario, v):
    if v["share"] == 0.0:   # neutral: no tone entries at all
        return {}
    return {"experiment": {"fd": {"muscles": {"tone": {m: v["share"] for m in KNEE_FLEXORS}}}}}


def _muscle_gains(scenario, v):
    # P, I and D of every muscle scale together: P = Fmax / full_force_error.
    base = scenario.experiment.fd.muscles.full_force_error
    return {"experiment": {"fd": {"muscles": {"full_force_error": base / v["scale"]}}}}


def _stabiliser(scenario, v):
    st = scenario.experiment.fd.stabiliser
    return {"experiment": {"fd": {"stabiliser": {
        "stiffness": st.stiffness * v["scale"],
        "rotational_stiffness": st.rotational_stiffness * v["scale"]}}}}


# Half the distance between the implant's medial and lateral lines of action in the tray frame
# [mm]: the measured forces' lines cross the dish height at +21.5 and −21.3 mm on og1
# (docs/implant_knee.md).
TRAY_HALF_SPACING = 21.4


def _contact_shift(predicted, v):
    # The centre of pressure moved medially by δ with the total unchanged: the split of a total
    # F between lines at ±c moves F·δ / (2c) from the lateral line to the medial one.
    out = dict(predicted)
    med, lat, tot = (predicted.get(f"tray_{p}") for p in ("medial", "lateral", "total"))
    if med is None or lat is None or v["medial"] == 0.0:
        return out
    total = tot.values if tot is not None else med.values + lat.values
    moved = total * v["medial"] / (2.0 * TRAY_HALF_SPACING)
    out["tray_medial"] = dataclasses.replace(med, values=med.values + moved)
    out["tray_lateral"] = dataclasses.replace(lat, values=lat.values - moved)
    return out


def _shift_clock(predicted, v):
    return {k: dataclasses.replace(s, time=s.time + v["offset"]) for k, s in predicted.items()}


# Channel -> parameter of the measurement frame offset (the Grood–Suntay channel names of
# kneeexu.experiments.flexion_outputs; angles in rad inside).
FRAME_OFFSET_CHANNELS = {"tibia_anterior": "anterior", "tibia_proximal": "proximal",
                         "tibia_lateral": "lateral", "tibia_adduction": "adduction",
                         "tibia_internal_rotation": "internal_rotation"}


def _frame_offset(predicted, v):
    out = dict(predicted)
    for channel, param in FRAME_OFFSET_CHANNELS.items():
        s = predicted.get(channel)
        if s is not None and v[param] != 0.0:
            # The offset is internal (mm, rad); the channel may be in mm or deg.
            factor = parse_unit(s.unit).factor
            out[channel] = dataclasses.replace(s, values=s.values + v[param] / factor)
    return out


def _declare() -> dict[str, Effect]:
    effects = [_prestrain(g) for g in GROUPS]
    effects += [
        Effect("contact_stiffness", "cartilage contact stiffness of every pair, scaled",
               (Parameter("scale", "1", 0.3, 3.0, 1.0),), _contact_stiffness),
        Effect("quadriceps_tone", "quadriceps tone per line, scaled",
               (Parameter("scale", "1", 0.0, 5.0, 1.0),), _quadriceps_tone),
        # The relaxed leg's tone is assumed, not measured (knee.muscle_tone): how much the
        # hamstrings, gracilis, sartorius, TFL and gastrocnemii pull against the quadriceps.
        Effect("flexor_tone", "muscle tone of the knee's flexors (knee.muscle_tone, every "
               "muscle but the quadriceps), scaled",
               (Parameter("scale", "1", 0.0, 5.0, 1.0),), _flexor_tone),
        # Neutral 2 mm: the Lenhart knee's default (scenario geometry.femoral_cartilage_thickness).
        Effect("femoral_cartilage_thickness",
               "femoral cartilage thickness built on the subchondral bone (Lenhart knee)",
               (Parameter("thickness", "mm", 1.0, 3.5, 2.0),), _cartilage_thickness),
        # The posterior capsule, posterior oblique fibres and popliteofibular ligament of
        # smith2019, which the source's bundle set leaves out (on the default knee mapped onto
        # it, kneeexu.knee.default_strands).
        Effect("capsule_and_corners", "posterior capsule and posteromedial/-lateral corner "
               "strands (smith2019, left out of the source's bundles), stiffness scaled",
               (Parameter("scale", "1", 0.0, 2.0, 0.0, step=0.2),), _extra_strands),
        # The foot strapped to an apparatus or resting on the table (a knee-only model has no
        # foot) resisting axial rotation of the shank.
        Effect("shank_rotation_restraint", "axial rotation of the shank resisted (foot held): "
               "torque −k·ψ about the tibial axis",
               (Parameter("stiffness", "N*mm/rad", 0.0, 40000.0, 0.0, step=2000.0),),
               _shank_rotation),
        # A strap, leg holder or unmodelled soft tissue pushing the shank: constant force in
        # the tibia frame (x anterior, z lateral) at the tibia's reference point.
        Effect("tibial_load", "external force on the tibia (tibia frame), not modelled",
               (Parameter("anterior", "N", -40.0, 40.0, 0.0, step=4.0),
                Parameter("lateral", "N", -40.0, 40.0, 0.0, step=4.0)), _tibial_load),
        # Gait level (a gait forward dynamics with the implant knee, kneeexu.experiments.
        # gait_model): the muscles' co-contraction and controller, the implant's placement.
        Effect("co_contraction", "tone of the hamstrings and gastrocnemius (share of their "
               "maximum force) that the length PID does not make",
               (Parameter("share", "1", 0.0, 0.1, 0.0, step=0.01),), _co_contraction,
               level="gait"),
        # 0.25-4: full force at 8 down to 0.5 mm of length error (the default is 2 mm).
        Effect("muscle_gains", "the right leg's muscle PID gains (P, I, D together), scaled",
               (Parameter("scale", "1", 0.25, 4.0, 1.0, step=0.1),), _muscle_gains,
               level="gait"),
        # The pelvis stabiliser stands in for what the body's own balance does; how much of
        # the horizontal load it takes is a modelling choice, not anatomy.
        Effect("stabiliser", "the pelvis stabiliser's stiffness (translation and rotation), "
               "scaled", (Parameter("scale", "1", 0.1, 3.0, 1.0, step=0.1),), _stabiliser,
               level="gait"),
        # The tray measures where the load falls on it: an insert seated δ more laterally on
        # the tibia than modelled (or aligned otherwise) puts the load δ more medially.
        Effect("implant_ml_offset", "the contact's centre of pressure placed medially by δ in "
               "the tray frame against the model's (the implant seated or aligned otherwise), "
               "total unchanged; comparison only",
               (Parameter("medial", "mm", -6.0, 6.0, 0.0, step=0.5),), lambda s, v: {},
               adjust=_contact_shift),
        Effect("clock_offset", "clock offset between prediction and measurement",
               (Parameter("offset", "s", -0.25, 0.25, 0.0, step=0.01),), lambda s, v: {},
               adjust=_shift_clock),
        # Measurement (or model) tibial frame placed differently from the other: a constant
        # offset of each tibial Grood–Suntay coordinate. Five parameters, so it must explain
        # much to be chosen (the loop penalises parameters).
        Effect("tibial_frame_offset", "constant offset of the tibial Grood–Suntay coordinates "
               "(frame placement), comparison only",
               (Parameter("anterior", "mm", -5.0, 5.0, 0.0, step=0.5),
                Parameter("proximal", "mm", -5.0, 5.0, 0.0, step=0.5),
                Parameter("lateral", "mm", -5.0, 5.0, 0.0, step=0.5),
                Parameter("adduction", "rad", -0.09, 0.09, 0.0, step=0.009),
                Parameter("internal_rotation", "rad", -0.09, 0.09, 0.0, step=0.009)),
               lambda s, v: {}, adjust=_frame_offset),
    ]
    return {e.name: e for e in effects}


EFFECTS: dict[str, Effect] = _declare()


def get(name: str) -> Effect:
    if name not in EFFECTS:
        raise InputError(f"unknown effect '{name}'", key="effect",
                         expected="one of " + ", ".join(EFFECTS))
    return EFFECTS[name]


def model_part(chosen: Mapping[str, Mapping[str, float]]) -> dict:
    """The chosen effects that change the model (comparison effects left out)."""
    return {n: v for n, v in chosen.items() if not get(n).comparison}


def adjusted(predicted: Mapping, chosen: Mapping[str, Mapping[str, float]]) -> dict:
    """The predicted channels as the comparison sees them with every chosen effect (model
    effects leave them unchanged)."""
    out = dict(predicted)
    for n, v in chosen.items():
        out = get(n).adjusted(out, v)
    return out


def _merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def overrides(scenario, chosen: Mapping[str, Mapping[str, float]]) -> dict:
    """Overrides of several effects at once (``{effect: {parameter: value}}``); two effects
    changing the same value are refused rather than silently stacked."""
    out: dict = {}
    seen: dict[tuple, str] = {}
    for name, values in chosen.items():
        ov = get(name).overrides(scenario, values)
        for path in _paths(ov):
            if path in seen:
                raise InputError(f"effects '{seen[path]}' and '{name}' both change "
                                 f"{'.'.join(path)}", key="effects",
                                 expected="effects that change different scenario values")
            seen[path] = name
        out = _merge(out, ov)
    return out


def _paths(d: dict, prefix: tuple = ()) -> list[tuple]:
    out = []
    for k, v in d.items():
        out += _paths(v, prefix + (k,)) if isinstance(v, dict) and v else [prefix + (k,)]
    return out
