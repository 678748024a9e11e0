import numpy as np
import pytest

from kneeexu.body.ellipsoid import Ellipsoid, from_gyration, slab
from kneeexu.errors import InputError


def test_volume_and_inertia_closed_forms():
    e = Ellipsoid((30.0, 20.0, 10.0))
    assert e.volume == pytest.approx(4 / 3 * np.pi * 6000.0)
    m = 2e-3
    np.testing.assert_allclose(np.diag(e.inertia(m)), m / 5 * np.array([500.0, 1000.0, 1300.0]))
    # A sphere: 2/5 m r².
    np.testing.assert_allclose(Ellipsoid((7.0,) * 3).inertia(m), 0.4 * m * 49 * np.eye(3))


def test_from_gyration_inverts_the_inertia():
    e = Ellipsoid((80.0, 260.0, 95.0))
    k = np.sqrt(np.diag(e.inertia(1.0)))
    np.testing.assert_allclose(from_gyration(k).semi_axes, e.semi_axes)


def test_radii_no_solid_can_have_are_refused():
    with pytest.raises(InputError, match="no solid"):
        from_gyration((100.0, 10.0, 10.0))


def test_hemisphere_slab_matches_its_closed_forms():
    r, rho = 10.0, 1e-9
    sphere = Ellipsoid((r, r, r))
    m_full = rho * sphere.volume
    half = slab(sphere, 0.0, r, rho)
    assert half.mass == pytest.approx(m_full / 2)
    assert half.com == pytest.approx(3 * r / 8)
    # About its own CoM: 2/5 m r² about the symmetry axis, (83/320) m r² across it.
    np.testing.assert_allclose(np.diag(half.inertia),
                               half.mass * r * r * np.array([0.4, 83 / 320, 83 / 320]))


def test_two_slabs_make_the_whole():
    e = Ellipsoid((120.0, 30.0, 55.0))
    rho = 1e-9
    a, b = slab(e, -120.0, 41.0, rho), slab(e, 41.0, 120.0, rho)
    assert a.mass + b.mass == pytest.approx(rho * e.volume)
    assert a.mass * a.com + b.mass * b.com == pytest.approx(0.0, abs=1e-15)
    # Parallel-axis recombination gives the whole ellipsoid's inertia.
    total = a.inertia + b.inertia
    for s in (a, b):
        total = total + s.mass * s.com ** 2 * np.diag([0.0, 1.0, 1.0])
    np.testing.assert_allclose(total, e.inertia(rho * e.volume), rtol=1e-12)
