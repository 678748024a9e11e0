"""Two antagonist muscles on a hinge, each PID-driven on its length: the joint tracks the angle
whose muscle lengths they follow, and neither ever pushes nor passes its maximum force."""

import exudyn as exu
import numpy as np
import pytest

from kneeexu.body.muscles import MusclePath
from kneeexu.mbs import build, run_dynamic, solver_settings
from kneeexu.mbs.muscle_pid import (add_muscles, attach_muscle_laws, muscle_forces,
                                    update_muscles)
from kneeexu.parts import Parts, RevoluteSpec, RigidBodySpec

MASS, ARM = 1e-3, 300.0
F_MAX = 800.0                      # N
GAINS = (F_MAX / 2.0, 0.0, F_MAX / 2.0 * 0.01)   # full force at 2 mm of error, D = P·10 ms
INSERTION = np.array([0.0, -100.0, 0.0])
# Anterior and posterior origins on the ground; the anterior path passes a via point 20 mm up.
PATHS = (MusclePath("front", (("ground", (60.0, 20.0, 0.0)), ("ground", (60.0, 0.0, 0.0)),
                              ("link", tuple(INSERTION))), F_MAX, 100.0, 50.0),
         MusclePath("back", (("ground", (-60.0, 0.0, 0.0)), ("link", tuple(INSERTION))),
                    F_MAX, 100.0, 50.0))


def _length(path, q):
    """The path's length [mm] with the link turned by q [rad] about z."""
    c, s = np.cos(q), np.sin(q)
    ins = np.stack([c * INSERTION[0] - s * INSERTION[1], s * INSERTION[0] + c * INSERTION[1],
                    np.zeros_like(q)], axis=-1)
    total = 0.0
    pts = [np.broadcast_to(np.asarray(p, float), ins.shape) if seg == "ground" else ins
           for seg, p in path.points]
    for a, b in zip(pts, pts[1:]):
        total = total + np.linalg.norm(b - a, axis=-1)
    return total


def _swing(t):
    return 0.4 * np.sin(2 * np.pi * 0.8 * t) * np.minimum(t / 0.2, 1.0)


def _run(tone=None, compiled=True):
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    link = RigidBodySpec("link", MASS, com=(0.0, -ARM, 0.0), inertia=np.eye(3) * 1.0)
    hinge = RevoluteSpec.about_global_axis("hinge", ground, link, (0, 0, 0), (0, 0, 1),
                                           stiffness=0.0, damping=1000.0)
    mbs = exu.SystemContainer().AddSystem()
    handles = build(mbs, Parts(bodies=(ground, link), revolutes=(hinge,)), assemble=False)
    t = np.linspace(0.0, 2.0, 401)
    lengths = {p.name: _length(p, _swing(t)) for p in PATHS}
    muscles = add_muscles(mbs, PATHS, handles, t, lengths, gains=lambda m: GAINS, tone=tone)
    mbs.Assemble()
    if compiled:
        attach_muscle_laws(mbs, muscles)
    update_muscles(mbs, muscles, 0.0)
    forces = []

    def pre_step(mbs, tt):
        update_muscles(mbs, muscles, tt)
        forces.append((tt, muscle_forces(muscles, tt)))
        return True

    mbs.SetPreStepUserFunction(pre_step)
    data = run_dynamic(mbs, solver_settings(2.0, 1e-3), handles, max_halvings=0).sensor_data
    return data, muscles, forces, mbs


def test_antagonists_track_the_angle_and_never_push():
    data, muscles, forces, _ = _run()
    t, q = data["hinge/angle"][:, 0], data["hinge/angle"][:, 1]
    late = t > 0.3
    err = np.degrees(np.abs(q - _swing(t)))[late]
    assert err.max() < 0.5 and np.sqrt(np.mean(err ** 2)) < 0.2   # measured 0.11 / 0.08 deg
    f = np.array([[v[m.name] for m in muscles] for _, v in forces])
    assert f.min() >= 0.0 and f.max() <= F_MAX
    # Each pulls in its own half of the swing: the front one when the link swings back (q < 0
    # stretches it), the back one when it swings forward; never both at full force.
    assert (f[:, 0] > 1.0).any() and (f[:, 1] > 1.0).any()
    assert not np.any((f[:, 0] >= F_MAX) & (f[:, 1] >= F_MAX))


def test_the_compiled_law_is_the_python_law():
    # The symbolic twin replaces the Python law for speed only: the same swing to round-off,
    # with a tone so that the lower clip is met (the swing never reaches F_max: that clip is
    # checked by hand below).
    tone = {"front": 100.0, "back": 100.0}
    compiled, muscles, f_c, mbs = _run(tone=tone)
    python, _, f_p, _ = _run(tone=tone, compiled=False)
    q_c, q_p = compiled["hinge/angle"][:, 1], python["hinge/angle"][:, 1]
    assert np.abs(q_c - q_p).max() < 1e-9 * max(np.abs(q_p).max(), 1.0)
    fc = np.array([[v[k] for k in ("front", "back")] for _, v in f_c])
    fp = np.array([[v[k] for k in ("front", "back")] for _, v in f_p])
    assert fc.min() == pytest.approx(100.0) and fc.max() > 200.0   # clipped and not
    assert np.abs(fc - fp).max() < 1e-6
    # Both clips by hand: F = P·ΔL + D·ΔL̇ + offset, between the tone and F_max.
    back = next(m for m in muscles if m.name == "back")
    fn, offset = back.symbolic[0]
    offset.SetValue(-1000.0)
    args = (mbs, 0.0, int(back.pieces[0]))
    p, d = GAINS[0], GAINS[2]
    assert fn.Evaluate(*args, 2.0, 0.0, 0.0, 0.0, 0.0) == pytest.approx(100.0)   # 600 - 1000
    assert fn.Evaluate(*args, 2.0, 100.0, 0.0, 0.0, 0.0) == pytest.approx(p * 2.0 + d * 100.0
                                                                         - 1000.0)
    assert fn.Evaluate(*args, 6.0, 0.0, 0.0, 0.0, 0.0) == pytest.approx(F_MAX)   # 1400 N


def test_the_force_acts_along_the_path_on_the_link():
    data, muscles, forces, _ = _run()
    # Just after the start the link hangs at rest: the muscles hold it against nothing, and
    # the front muscle's via piece (both ends on the ground) is a constant 20 mm.
    front = next(m for m in muscles if m.name == "front")
    assert front.fixed_length == pytest.approx(20.0)
    assert len(front.pieces) == 1


def test_a_tone_keeps_both_antagonists_pulling_and_the_angle_tracked():
    # Co-contraction: 100 N of tone on each; where the PID would let one go slack it pulls
    # with its tone, and the other pulls harder, so the angle is still tracked.
    data, muscles, forces, _ = _run(tone={"front": 100.0, "back": 100.0})
    t, q = data["hinge/angle"][:, 0], data["hinge/angle"][:, 1]
    late = t > 0.3
    # The tones pull at unequal moment arms: a small steady error (measured 0.53 deg).
    assert np.degrees(np.abs(q - _swing(t)))[late].max() < 1.0
    f = np.array([[v[m.name] for m in muscles] for _, v in forces])
    assert f.min() == pytest.approx(100.0) and f.max() <= F_MAX
    # Both pull at once wherever one is at its tone (the plain PID would leave it at 0).
    at_tone = np.isclose(f, 100.0)
    assert at_tone[:, 0].any() and at_tone[:, 1].any()
    # By hand: at zero error the force is the tone, far stretched it is the maximum.
    from scipy.interpolate import CubicSpline

    from kneeexu.mbs.muscle_pid import MusclePID

    ref = CubicSpline([0.0, 1.0], [100.0, 100.0])
    m = MusclePID("m", [], 0.0, 400.0, 0.0, 0.0, F_MAX, ref, tone=100.0)
    assert m.force(0.5, 100.0, 0.0) == pytest.approx(100.0)
    assert m.force(0.5, 100.1, 0.0) == pytest.approx(100.0)     # PID 40 N < tone
    assert m.force(0.5, 101.0, 0.0) == pytest.approx(400.0)
    assert m.force(0.5, 110.0, 0.0) == pytest.approx(F_MAX)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_feedforward_force_adds_inside_the_clip(compiled):
    """At rest on its reference (no error), a muscle pulls its feed-forward; one asked to push
    pulls nothing, one asked beyond its maximum pulls its maximum."""
    ground = RigidBodySpec("ground", 0.0, fixed=True)
    link = RigidBodySpec("link", MASS, com=(0.0, -ARM, 0.0), inertia=np.eye(3) * 1.0)
    hinge = RevoluteSpec.about_global_axis("hinge", ground, link, (0, 0, 0), (0, 0, 1))
    mbs = exu.SystemContainer().AddSystem()
    handles = build(mbs, Parts(bodies=(ground, link), revolutes=(hinge,)), assemble=False)
    t = np.linspace(0.0, 1.0, 11)
    lengths = {p.name: _length(p, np.zeros_like(t)) for p in PATHS}
    ff = {"front": np.where(t < 0.5, 120.0, -50.0), "back": np.full_like(t, 2.0 * F_MAX)}
    muscles = add_muscles(mbs, PATHS, handles, t, lengths, gains=lambda m: GAINS,
                          feedforward=ff)
    mbs.Assemble()
    if compiled:
        attach_muscle_laws(mbs, muscles)
    update_muscles(mbs, muscles, 0.2)
    f = muscle_forces(muscles, 0.2)
    assert f["front"] == pytest.approx(120.0, abs=1e-6) and f["back"] == F_MAX
    for m in muscles:   # the law Newton sees, before its clip, carries the feed-forward
        length, rate = m.total()
        law = m.p * m.lengths[-1] + m.d * m.rates[-1] + m.offsets[-1]
        pid = (m.p * (length - m.reference(0.2)) + m.d * (rate - m.reference(0.2, 1))
               + m.i * m.integral)
        assert law == pytest.approx(pid + ff[m.name][2], abs=1e-6)
    assert muscle_forces(muscles, 0.9)["front"] == 0.0
