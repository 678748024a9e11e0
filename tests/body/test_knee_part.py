"""The knee part inside the body: both knees attached (the left one the right one's mirror),
placed symmetrically about the body's sagittal plane, the body's mass and its parts intact."""

import numpy as np
import pytest

from kneeexu import scenario
from kneeexu.body import describe_body
from kneeexu.body.knee_part import attach_knee, on_knee_patella
from kneeexu.body.parts import body_parts
from kneeexu.errors import InputError
from kneeexu.knee import describe_knee
from kneeexu.paths import PROJECT_ROOT

S = np.diag([1.0, 1.0, -1.0])


@pytest.fixture(scope="module")
def two_knees():
    sc = scenario.load(PROJECT_ROOT / "scenarios" / "gait_ik_two_knees.yaml")
    model = describe_body(sc.body, name=sc.name)
    knee = describe_knee(sc)
    bp = body_parts(model)
    right = attach_knee(bp, model, knee, "r")
    left = attach_knee(right.body, model, knee, "l")
    return model, knee, bp, right, left


def test_both_knees_keep_every_part(two_knees):
    model, knee, bp, right, left = two_knees
    parts = left.body.parts
    n = len(knee.parts.ligaments)
    assert len(parts.ligaments) == len(bp.parts.ligaments) + 2 * n
    assert len(parts.bodies) == len(bp.parts.bodies) + 2 * len(knee.parts.bodies)
    assert len(parts.contact_pairs) == len(bp.parts.contact_pairs) + 2 * len(
        knee.parts.contact_pairs)
    assert {"tibia", "tibia_l", "patella", "patella_l"} <= {b.name for b in parts.bodies}
    assert set(left.body.contacts) >= {c + "_l" for c in knee.contacts}
    # The knee bones' mass is taken out of the thighs and shanks: the body weighs what it did.
    moving = [b for b in parts.bodies if not b.fixed]
    assert sum(b.mass for b in moving) == pytest.approx(
        sum(b.mass for b in bp.parts.bodies if not b.fixed), rel=1e-12)


def test_the_left_knee_is_the_right_ones_mirror_about_the_midline(two_knees):
    _, knee, _, right, left = two_knees
    bodies = {b.name: b for b in left.body.parts.bodies}
    for b in knee.parts.bodies:
        r, l = bodies[b.name], bodies[b.name + "_l"]
        # The anthropometric body is symmetric about z = 0 in its build pose.
        np.testing.assert_allclose(S @ np.asarray(r.position), l.position, atol=1e-9)
        np.testing.assert_allclose(S @ np.asarray(r.rotation) @ S, l.rotation, atol=1e-12)
    # Same for a ligament's attachment in the global build pose.
    lig = knee.parts.ligaments[0]
    a, b = bodies[lig.body_a], bodies[lig.body_a + "_l"]
    la = next(x for x in left.body.parts.ligaments if x.name == lig.name + "_l")
    pr = np.asarray(a.position) + np.asarray(a.rotation) @ np.asarray(lig.point_a)
    pl = np.asarray(b.position) + np.asarray(b.rotation) @ np.asarray(la.point_a)
    np.testing.assert_allclose(S @ pr, pl, atol=1e-9)
    assert left.name("tibia") == "tibia_l" and right.name("tibia") == "tibia"


def test_a_side_the_body_has_no_knee_for_is_refused(two_knees):
    model, knee, bp, _, _ = two_knees
    with pytest.raises(InputError, match="side 'x'"):
        attach_knee(bp, model, knee, "x")


def test_a_knee_with_muscle_tone_is_refused_in_the_body(two_knees):
    """The body's own muscles cross its knee: tone lines held at a fixed hip would pull twice."""
    import dataclasses

    from kneeexu.knee.model import ToneLine

    model, knee, bp, _, _ = two_knees
    toned = dataclasses.replace(knee, tone=(ToneLine("semimem_r", "tibia", (0, 0, 0),
                                                     (0, 100, 0), 10.0),))
    with pytest.raises(InputError, match=r"knee\.muscle_tone\.muscles"):
        attach_knee(bp, model, toned, "r")


def test_the_quadriceps_pull_the_knee_parts_patella(two_knees):
    # The body's muscles come from lenhart2015 (shared data): its quadriceps' patella points
    # go onto the right knee part's patella, each where it sat in the build pose; the other
    # points and muscles stay; the left knee (no muscles on that leg) changes nothing.
    model, knee, _, right, left = two_knees
    moved = on_knee_patella(model.muscles, model, right)
    assert sorted(m.name for m in model.muscles if m.on_patella) == [
        "recfem_r", "vasint_r", "vaslat_r", "vasmed_r"]
    spec = next(b for b in knee.parts.bodies if b.name == "patella")
    rot, pos = right.build_pose(spec)
    for before, after in zip(model.muscles, moved):
        assert not after.on_patella
        for i, ((s0, p0), (s1, p1)) in enumerate(zip(before.points, after.points)):
            if i in before.on_patella:
                assert s1 == right.name("patella")
                was = np.asarray(model.segments[s0].origin) + np.asarray(p0)
                assert np.allclose(pos + rot @ np.asarray(p1), was, atol=1e-9)
                # On the patella's front, above the knee centre: the quadriceps tendon.
                assert 20.0 < p1[0] < 80.0 and 0.0 < p1[1] < 80.0
            else:
                assert (s1, p1) == (s0, p0)
    assert on_knee_patella(model.muscles, model, left) == tuple(model.muscles)
