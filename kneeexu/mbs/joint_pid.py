"""PID control of a revolute's angle (the source's joint torque actuators in forward dynamics).

The torque on the joint is T = P·e + I·∫e dt + D·ė with e = q_ref − q. The joint's own
torsional spring-damper (:mod:`.joints`, k about q₀, damper c) stays, as in the source. The
proportional and derivative parts join it in the same Exudyn connector:
k·(q − q₀) + P·(q − q_ref) = (k + P)·(q − (k·q₀ + P·q_ref)/(k + P)), likewise for the damper,
so Newton sees them exactly, in its Jacobian, with the reference at the step's end. The
integral state is advanced between steps (explicit Euler on the converged error) and enters as
the connector's constant torque: its time scale P/I (30 s with the source's gains) is 3·10⁴
steps of 1 ms, so the one-step lag is far below the tracking error (the tests measure it
against a 10× finer step). The derivative is unfiltered: the source's Simulink filter
(N = 100 1/s) shapes only its derivative part, whose gain D (0.01 N·mm·s/deg) is 2000 times
below the joint's own damper.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .handles import JointHandle
from .joints import joint_angle
from .references import Table


@dataclass
class JointPID:
    """One revolute's controller: gains P [N·mm/rad], I [N·mm/(rad·s)], D [N·mm·s/rad]; the
    reference angle [rad] as a spline of the recorded angles over time [s]; the joint's own
    spring k [N·mm/rad] about q0 [rad] and damper c [N·mm·s/rad]; the integral of the error
    [rad·s] and the time it was last advanced to."""

    name: str
    joint: JointHandle
    p: float
    i: float
    d: float
    k: float
    q0: float
    c: float
    reference: object   # (t, nu=0) -> the angle [rad] or its nu-th derivative (a spline)
    integral: float = 0.0
    time: float = 0.0
    feedforward: object = None   # (t) -> a feed-forward torque [N·mm] (a spline), or None

    def ahead(self, t: float) -> float:
        """The feed-forward torque [N·mm] at t (0 without one)."""
        return float(self.feedforward(t)) if self.feedforward is not None else 0.0

    def error(self, mbs, t: float) -> float:
        """q_ref(t) − q [rad] at the current state."""
        return float(self.reference(t)) - joint_angle(mbs, self.joint)

    def torque(self, mbs, t: float, rate: float) -> float:
        """The controller's torque [N·mm] on body b at the current state, joint rate [rad/s]."""
        return (self.p * self.error(mbs, t) + self.i * self.integral
                + self.d * (float(self.reference(t, 1)) - rate) + self.ahead(t))

    def reset(self, t0: float) -> None:
        self.integral, self.time = 0.0, float(t0)


def joint_pids(joints: dict[str, JointHandle], gains, time, angles: dict,
               feedforward: dict | None = None) -> list[JointPID]:
    """Controllers on ``joints`` (name → handle, its spec giving the joint's own spring)
    tracking ``angles`` (name → (K,) [rad]) at ``time`` (K,) [s]; ``gains`` (P, I, D) in
    N·mm/rad, N·mm/(rad·s), N·mm·s/rad; ``feedforward``: name → (K,) a torque [N·mm] added to
    the controller's (none where absent)."""
    p, i, d = (float(g) for g in gains)
    time = np.asarray(time, float)
    missing = [name for name in joints if name not in angles]
    if missing:
        raise KeyError(f"no recorded angle for joint '{missing[0]}'")
    if not joints:
        return []
    references = Table(time, [angles[name] for name in joints]).columns()
    ff = {n: v for n, v in (feedforward or {}).items() if n in joints}
    ahead = dict(zip(ff, Table(time, list(ff.values())).columns())) if ff else {}
    return [JointPID(name, h, p, i, d, float(h.spec.stiffness), float(h.spec.offset),
                     float(h.spec.damping), reference, time=float(time[0]),
                     feedforward=ahead.get(name))
            for (name, h), reference in zip(joints.items(), references)]


def update_joint_pids(mbs, pids: list[JointPID], t_end: float) -> None:
    """From the pre-step function (``t_end`` the coming step's end): advance each integral from
    its last time to the converged state's (t_end − h is not known here, so the last call's
    end time is used) and set the connector for the step ahead."""
    for c in pids:
        if t_end > c.time:
            # The state now is the one converged at the last call's t_end (= c.time).
            c.integral += c.error(mbs, c.time) * (t_end - c.time)
            c.time = t_end
        q_ref, w_ref = float(c.reference(t_end)), float(c.reference(t_end, 1))
        k, damping = c.k + c.p, c.c + c.d
        spring = c.joint.spring
        mbs.SetObjectParameter(spring, "stiffness", k)
        mbs.SetObjectParameter(spring, "offset", (c.k * c.q0 + c.p * q_ref) / k)
        mbs.SetObjectParameter(spring, "damping", damping)
        mbs.SetObjectParameter(spring, "velocityOffset", c.d * w_ref / damping if damping else 0.0)
        mbs.SetObjectParameter(spring, "torque", -c.i * c.integral - c.ahead(t_end))
