"""Muscles driven by PID on their length (the source's right leg in forward dynamics).

A muscle is its path of points on the segments it crosses (:class:`kneeexu.body.muscles.
MusclePath`). Every straight piece between points on two different segments is an Exudyn spring
connector whose user law returns the muscle's one force F, so F acts along the path on every
segment it crosses (at a via point the two pieces add up to the wrap force). Pieces with both
ends on one segment only add a constant length.

F = clip(P·(L − L_ref) + I·∫(L − L_ref) dt + D·(L̇ − L̇_ref), F_tone, F_max): a muscle pulls, never
pushes (F_tone ≥ 0, its co-contraction tone, 0 unless given), and at most with its maximum
isometric force; L_ref(t) is the length the IK recorded. A feed-forward force F_ff(t), where
given (:mod:`kneeexu.experiments.gait_feedforward`), adds inside the clip.
Newton sees F in each piece as a function of that piece's length and rate (Exudyn
differentiates the user law); the other pieces' lengths enter from the last converged state,
the reference at the step's end, and the integral is advanced between steps (explicit Euler),
as for the joint PID (:mod:`.joint_pid`).

The piece law is a Python function until :func:`attach_muscle_laws` replaces it, after
``Assemble()``, by the same law recorded with ``exudyn.symbolic`` and evaluated in C++: Newton
calls it thousands of times a step (numerical Jacobians), and a Python call each time was most
of a walk's model cost. Its one changing value, the force's offset at zero piece length, is a
symbolic variable set once a step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn import itemInterface as eii
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from .references import Table

OVT = exu.OutputVariableType
esym = exu.symbolic


@dataclass
class MusclePID:
    """One muscle: its name, pieces (connector indices), constant length of its same-segment
    pieces [mm], gains P [N/mm], I [N/(mm·s)], D [N·s/mm], F_max [N], reference length [mm]
    over time [s]; the integral [mm·s], the time it was advanced to; the pieces' last
    converged lengths and rates."""

    name: str
    pieces: list
    fixed_length: float
    p: float
    i: float
    d: float
    f_max: float
    reference: object   # (t, nu=0) -> the length [mm] or its nu-th derivative (a spline)
    integral: float = 0.0
    time: float = 0.0
    lengths: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rates: np.ndarray = field(default_factory=lambda: np.zeros(0))
    # Set once a step (update_muscles) for the piece laws Newton calls many times a step: per
    # piece, F before the clip at zero piece length and rate (the other pieces' converged
    # length and rate, the integral, the reference at the step's end).
    offsets: list = field(default_factory=list)
    tone: float = 0.0
    feedforward: object = None   # (t) -> the feed-forward force [N] (a spline), or None
    # The symbolic laws and their offset variables, once attached (kept alive here).
    symbolic: list = field(default_factory=list)

    def force(self, t: float, length: float, rate: float) -> float:
        """F [N] for a total length [mm] and rate [mm/s] at time t (the clipped PID)."""
        e = length - float(self.reference(t))
        e_dot = rate - float(self.reference(t, 1))
        f = self.p * e + self.i * self.integral + self.d * e_dot + self.ahead(t)
        return min(max(f, self.tone), self.f_max)

    def ahead(self, t: float) -> float:
        """The feed-forward force [N] at t (0 without one)."""
        return float(self.feedforward(t)) if self.feedforward is not None else 0.0

    def total(self) -> tuple[float, float]:
        return self.fixed_length + float(self.lengths.sum()), float(self.rates.sum())

    def reset(self, t0: float) -> None:
        self.integral, self.time = 0.0, float(t0)


def _piece_law(muscle: MusclePID, k: int):
    def muscle_piece(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        f = muscle.p * deltaL + muscle.d * deltaL_t + muscle.offsets[k]
        return min(max(f, muscle.tone), muscle.f_max)

    return muscle_piece


def _symbolic_piece_law(muscle: MusclePID, offset):
    """The law of :func:`_piece_law`, recorded; ``offset`` is its symbolic variable."""
    p, d, tone, f_max = muscle.p, muscle.d, muscle.tone, muscle.f_max

    def muscle_piece(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        f = p * deltaL + d * deltaL_t + offset
        return esym.min(esym.max(f, esym.Real(tone)), esym.Real(f_max))

    return muscle_piece


def attach_muscle_laws(mbs, muscles: list[MusclePID]) -> None:
    """Replace every piece's Python law by its compiled twin; call after ``mbs.Assemble()``
    and before the first :func:`update_muscles` of a run."""
    for m in muscles:
        m.symbolic = []
        for k, obj in enumerate(m.pieces):
            offset = esym.Real(f"{m.name}:{k}", float(m.offsets[k]))
            fn = CreateSymbolicUserFunction(mbs, _symbolic_piece_law(m, offset),
                                            "springForceUserFunction", obj)
            mbs.SetObjectParameter(obj, "springForceUserFunction", fn)
            m.symbolic.append((fn, offset))


def add_muscles(mbs, paths, handles, time, lengths: dict, *, gains,
                tone: dict | None = None, feedforward: dict | None = None) -> list[MusclePID]:
    """Muscles on ``paths`` (MusclePath s whose segments are all in ``handles``) tracking
    ``lengths`` (name → (K,) [mm] at ``time`` (K,) [s]); ``gains(path)`` → (P, I, D);
    ``tone``: name → the least force [N] a muscle pulls with (0 where not given);
    ``feedforward``: name → (K,) a force [N] added to the PID's at ``time`` (none if absent)."""
    time, paths = np.asarray(time, float), list(paths)
    out = []
    if not paths:
        return out
    references = Table(time, [lengths[m.name] for m in paths]).columns()
    ff = feedforward or {}
    given = [m.name for m in paths if m.name in ff]
    ahead = dict(zip(given, Table(time, [ff[n] for n in given]).columns())) if given else {}
    for m, reference in zip(paths, references):
        p, i, d = (float(g) for g in gains(m))
        mp = MusclePID(m.name, [], 0.0, p, i, d, float(m.max_force),
                       reference, time=float(time[0]),
                       tone=min(max(float((tone or {}).get(m.name, 0.0)), 0.0),
                                float(m.max_force)), feedforward=ahead.get(m.name))
        pieces = []
        for (sa, pa), (sb, pb) in zip(m.points, m.points[1:]):
            if sa == sb:
                mp.fixed_length += float(np.linalg.norm(np.subtract(pb, pa)))
                continue
            ma = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=handles[sa].body,
                                                      localPosition=[float(x) for x in pa]))
            mb = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=handles[sb].body,
                                                      localPosition=[float(x) for x in pb]))
            pieces.append((ma, mb))
        mp.lengths, mp.rates = np.zeros(len(pieces)), np.zeros(len(pieces))
        mp.offsets = [0.0] * len(pieces)   # until the first update_muscles
        for k, (ma, mb) in enumerate(pieces):
            mp.pieces.append(mbs.AddObject(eii.ObjectConnectorSpringDamper(
                name=f"muscle:{m.name}:{k}", markerNumbers=[ma, mb], referenceLength=0.0,
                stiffness=0.0, damping=0.0, springForceUserFunction=_piece_law(mp, k),
                visualization=eii.VObjectConnectorSpringDamper(show=False))))
        out.append(mp)
    return out


def update_muscles(mbs, muscles: list[MusclePID], t_end: float) -> None:
    """From the pre-step function: the pieces' converged lengths and rates, and each integral
    advanced to the coming step's end ``t_end`` on the converged error."""
    for m in muscles:
        for k, obj in enumerate(m.pieces):
            m.lengths[k], m.rates[k] = _length_and_rate(mbs, obj)
        length, rate = m.total()
        if t_end > m.time:
            m.integral += (length - float(m.reference(m.time))) * (t_end - m.time)
            m.time = t_end
        constant = (m.i * m.integral - m.p * float(m.reference(t_end))
                    - m.d * float(m.reference(t_end, 1)) + m.ahead(t_end))
        m.offsets = [m.p * float(length - m.lengths[k]) + m.d * float(rate - m.rates[k])
                     + constant for k in range(len(m.pieces))]
        for (_, offset), value in zip(m.symbolic, m.offsets):
            offset.SetValue(value)


def _length_and_rate(mbs, obj) -> tuple[float, float]:
    """L [mm] and dL/dt [mm/s] of a spring connector (relative velocity along it)."""
    d = np.asarray(mbs.GetObjectOutput(obj, OVT.Displacement), float)
    v = np.asarray(mbs.GetObjectOutput(obj, OVT.Velocity), float)
    length = float(np.linalg.norm(d))
    return length, float(d @ v) / length if length > 0 else 0.0


def muscle_forces(muscles: list[MusclePID], t: float) -> dict[str, float]:
    """Each muscle's force [N] at the last converged state."""
    return {m.name: m.force(t, *m.total()) for m in muscles}
