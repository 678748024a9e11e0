import numpy as np
import pytest

from kneeexu.body import normative_stance as st


def test_the_quintic_meets_its_ends_in_value_slope_and_curvature():
    start, end = (1.0, -2.0, 3.0), (4.0, 0.5, -1.0)
    p0, p1 = 0.2, 0.5
    h = 1e-5
    for p, want in ((p0, start), (p1, end)):
        q = lambda x: st.quintic(x, p0, start, p1, end)   # noqa: E731
        assert q(p) == pytest.approx(want[0], abs=1e-9)
        assert (q(p + h) - q(p - h)) / (2 * h) == pytest.approx(want[1], abs=1e-5)
        assert (q(p + h) - 2 * q(p) + q(p - h)) / h**2 == pytest.approx(want[2], abs=1e-3)


def test_each_rocker_keeps_its_pivot_on_the_floor():
    # Hand geometry: heel point at (0, -3), toe joint 150 mm ahead and 30 mm up, tip 50 mm
    # ahead of the toe joint and 30 mm down (on the floor with the foot flat).
    heel0, d, tip = np.array([0.0, -3.0]), np.array([150.0, 30.0]), np.array([50.0, -30.0])
    pitch = np.radians(15.0)
    p = np.linspace(0.0, 0.62, 621)
    heel, mtp, toe = st.stance_targets(p, heel0, pitch, d, tip, 0.62)
    # The rear foot is rigid: heel to toe joint keeps its length.
    assert np.allclose(np.linalg.norm(mtp - heel, axis=1), np.linalg.norm(d))
    rocker = p < st.HEEL_ROCKER_END
    assert np.allclose(heel[rocker], heel0)                    # heel rocker: about the heel
    flat = (p >= st.HEEL_ROCKER_END) & (p <= st.HEEL_RISE)
    assert np.allclose(heel[flat], heel0) and np.allclose(mtp[flat], heel0 + d)
    fore = (p >= st.HEEL_RISE) & (p <= st.TOE_ROCKER)
    assert np.allclose(mtp[fore], heel0 + d)                   # forefoot rocker: toes flat
    assert np.all(np.diff(heel[fore, 1]) >= -1e-12)            # the heel rises
    toes = p >= st.TOE_ROCKER                                   # toe rocker: about the tip
    assert np.allclose(np.linalg.norm(mtp[toes] - (heel0 + d + tip), axis=1),
                       np.linalg.norm(tip))
    assert np.degrees(toe[-1]) == pytest.approx(np.degrees(st.FOREFOOT_PITCH))
    # At toe-off the rear foot is pitched by both rockers, heel up.
    v = mtp[-1] - heel[-1]
    rise = np.arctan2(v[1], v[0]) - np.arctan2(d[1], d[0])
    assert np.degrees(rise) == pytest.approx(-np.degrees(st.FOREFOOT_PITCH + st.TOE_PITCH))


def test_the_pelvis_height_stays_under_the_reach_and_touches_it():
    phase = np.arange(400) / 400
    rng = np.random.default_rng(3)
    ceiling = 780.0 + 10 * np.cos(4 * np.pi * phase) + rng.uniform(-3, 3, 400)
    ceiling[::7] = np.inf   # frames no leg bounds
    h = st.smooth_below(phase, ceiling, 5.0)
    ok = np.isfinite(ceiling)
    assert np.all(h[ok] <= ceiling[ok] - 5.0 + 1e-6)
    assert np.min(ceiling[ok] - 5.0 - h[ok]) < 1e-6           # as high as it can be
    # Period half a cycle: both steps alike.
    assert np.allclose(h[:200], h[200:])
