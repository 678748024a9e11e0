"""Candidate effects: named, bounded, parameterised changes to a scenario, off by default.

An effect turns parameter values into scenario overrides (the nested mapping
:func:`kneeexu.scenario.load` takes), so the same model code runs with or without it, and the
residual loop (issue 5) can fit, rank and apply effects without knowing what they change.
Parameters are in internal units (mm, s, N, [-]) with bounds; every effect has neutral values
that leave the scenario as it is. An effect with ``comparison=True`` changes how predictions are
compared with measurements (a clock offset), not the model: its overrides are empty and the
comparison reads its value.

Effects are declared in :data:`EFFECTS`, one place; :func:`overrides` applies several at once.
No Exudyn here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from .errors import InputError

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
    """One effect parameter: internal ``unit``, bounds [lower, upper] and the neutral value."""

    name: str
    unit: str
    lower: float
    upper: float
    neutral: float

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
    comparison: bool = False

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
        return {} if self.comparison else self.build(scenario, self.values(values))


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
                  (Parameter("strain", "1", -0.08, 0.08, 0.0),), build)


def _contact_stiffness(scenario, v):
    s = v["scale"]
    out = {name: {"law": {"stiffness": pair.law.stiffness * s}}
           for name, pair in scenario.contacts.items() if hasattr(pair.law, "stiffness")}
    return {"contacts": out} if out else {}


def _quadriceps_tone(scenario, v):
    return {"knee": {"quadriceps": {"force_per_line": scenario.knee.quadriceps.force_per_line
                                    * v["scale"]}}}


def _cartilage_thickness(scenario, v):
    return {"geometry": {"femoral_cartilage_thickness": v["thickness"]}}


def _declare() -> dict[str, Effect]:
    effects = [_prestrain(g) for g in GROUPS]
    effects += [
        Effect("contact_stiffness", "cartilage contact stiffness of every pair, scaled",
               (Parameter("scale", "1", 0.3, 3.0, 1.0),), _contact_stiffness),
        Effect("quadriceps_tone", "quadriceps tone per line, scaled",
               (Parameter("scale", "1", 0.0, 5.0, 1.0),), _quadriceps_tone),
        # Neutral 2 mm: the Lenhart knee's default (scenario geometry.femoral_cartilage_thickness).
        Effect("femoral_cartilage_thickness",
               "femoral cartilage thickness built on the subchondral bone (Lenhart knee)",
               (Parameter("thickness", "mm", 1.0, 3.5, 2.0),), _cartilage_thickness),
        Effect("clock_offset", "clock offset between prediction and measurement",
               (Parameter("offset", "s", -0.25, 0.25, 0.0),), lambda s, v: {},
               comparison=True),
    ]
    return {e.name: e for e in effects}


EFFECTS: dict[str, Effect] = _declare()


def get(name: str) -> Effect:
    if name not in EFFECTS:
        raise InputError(f"unknown effect '{name}'", key="effect",
                         expected="one of " + ", ".join(EFFECTS))
    return EFFECTS[name]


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
