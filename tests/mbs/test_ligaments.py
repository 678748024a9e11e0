"""Blankevoort ligaments built as Exudyn spring-dampers: sign, statics, backends, slack."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from exudyn import itemInterface as eii

from kneeexu.mbs import build, run_dynamic, solver_settings
from kneeexu.mbs.ligaments import python_law
from kneeexu.parts import Parts, LigamentSpec, RigidBodySpec
from kneeexu.tissues import blankevoort1991
from kneeexu.units import GRAVITY

G = -GRAVITY  # mm/s², magnitude


def _system():
    sc = exu.SystemContainer()
    return sc, sc.AddSystem()


def _hanging(mass, stiffness, l0, start_strain, backend, *, com_below=20.0):
    """A body hanging from a fixed anchor by one bundle attached at the body's reference
    point, its COM ``com_below`` [mm] straight below; released at ``start_strain``."""
    inertia = np.diag([2.0, 1.0, 2.0]) * mass * 100.0
    anchor_y = 200.0
    parts = Parts(
        bodies=(RigidBodySpec("femur", 0.0, fixed=True, position=(0.0, anchor_y, 0.0)),
                RigidBodySpec("tibia", mass, com=(0.0, -com_below, 0.0), inertia=inertia,
                              position=(0.0, anchor_y - l0 * (1 + start_strain), 0.0))),
        ligaments=(LigamentSpec("acl", "femur", (0, 0, 0), "tibia", (0, 0, 0),
                                stiffness=stiffness, l0=l0),))
    sc, mbs = _system()
    handles = build(mbs, parts, ligament_backend=backend)
    return sc, mbs, handles, anchor_y


def test_positive_user_force_is_tension_pulling_markers_together():
    """Exudyn's convention itself: a positive springForceUserFunction value pulls the markers
    together (like k·ΔL for ΔL > 0), and ForceLocal reports it with the same sign."""
    sc, mbs = _system()
    ground = mbs.AddObject(eii.ObjectGround())
    node = mbs.AddNode(eii.NodePoint(referenceCoordinates=[0.0, -10.0, 0.0]))
    mass = mbs.AddObject(eii.MassPoint(nodeNumber=node, mass=1e-3))
    m0 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground))
    m1 = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=mass))

    def constant_pull(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        return 5.0

    sd = mbs.AddObject(eii.ObjectConnectorSpringDamper(
        markerNumbers=[m0, m1], referenceLength=8.0, springForceUserFunction=constant_pull))
    mbs.Assemble()
    ss = solver_settings(1e-3, 1e-4)
    mbs.SolveDynamic(ss)
    y = mbs.GetNodeOutput(node, exu.OutputVariableType.Position)[1]
    # a = F/m = 5000 mm/s² toward the ground at y = 0, i.e. +y: y(t) = -10 + a t²/2.
    assert y == pytest.approx(-10.0 + 0.5 * 5000.0 * 1e-3 ** 2, rel=1e-6)
    assert mbs.GetObjectOutput(sd, exu.OutputVariableType.ForceLocal) == pytest.approx(5.0)


@pytest.mark.parametrize("backend", ["symbolic", "python"])
def test_stretched_ligament_pulls_body_toward_anchor(backend):
    sc, mbs, h, anchor_y = _hanging(1e-3, 2000.0, 50.0, 0.04, backend)
    ss = solver_settings(2e-3, 1e-4)
    g_free = run_dynamic(mbs, ss, h).sensor_data
    f0 = g_free["acl/force"][0, 1]
    assert f0 == pytest.approx(float(blankevoort1991.force(52.0, 0.0, 50.0, 2000.0)), rel=1e-12)
    y = g_free["tibia/position"][:, 2]
    # Tension 26.7 N on 1 kg beats gravity (9.81 N): the body accelerates up, toward the anchor.
    expected = (f0 - 1e-3 * G) / 1e-3
    assert y[-1] - y[0] == pytest.approx(0.5 * expected * 2e-3 ** 2, rel=2e-2)


def _static_length(mass, stiffness, l0, eps1=0.03):
    """Solve m·g = F(l) in closed form, branch by branch."""
    f = mass * G
    eps = 2.0 * np.sqrt(eps1 * f / stiffness) if f <= stiffness * eps1 else f / stiffness + eps1
    return l0 * (1.0 + eps)


@pytest.mark.parametrize("backend", ["symbolic", "python"])
@pytest.mark.parametrize("mass, start_strain", [(1e-3, 0.02), (10e-3, 0.05)],
                         ids=["toe", "linear"])
def test_hanging_body_settles_at_static_balance(backend, mass, start_strain):
    stiffness, l0 = 2000.0, 50.0
    sc, mbs, h, anchor_y = _hanging(mass, stiffness, l0, start_strain, backend)
    data = run_dynamic(mbs, solver_settings(3.0, 1e-3), h).sensor_data
    length = data["acl/length"][-1, 1]
    expected = _static_length(mass, stiffness, l0)
    # 0.1 % is the requirement; after 3 s it has settled to round-off, hence 1e-6 here.
    assert length == pytest.approx(expected, rel=1e-6)
    assert anchor_y - data["tibia/position"][-1, 2] == pytest.approx(expected, rel=1e-6)
    assert data["acl/force"][-1, 1] == pytest.approx(mass * G, rel=1e-6)
    # The two branches really were exercised: toe below k·ε₁ = 60 N, linear above.
    assert (data["acl/force"][-1, 1] < stiffness * 0.03) == (mass < 5e-3)


def _two_bundle_drop(backend):
    """A body dropped from slack onto two bundles at different anchors: it goes slack → toe →
    linear, lengthens and shortens, and rotates; every branch of the law is used."""
    mass = 10e-3
    parts = Parts(
        bodies=(RigidBodySpec("femur", 0.0, fixed=True, position=(0.0, 100.0, 0.0)),
                RigidBodySpec("tibia", mass, com=(5.0, -30.0, 2.0),
                              inertia=np.diag([3.0, 1.0, 2.5]) * mass * 200.0,
                              position=(2.0, 62.0, 1.0), angular_velocity=(0.5, 0.0, 1.0))),
        ligaments=(LigamentSpec("mcl", "femur", (0, 0, -20), "tibia", (0, 0, -15),
                                stiffness=2500.0, l0=47.0),
                   LigamentSpec("lcl", "femur", (0, 0, 20), "tibia", (0, 0, 15),
                                stiffness=2000.0, l0=46.0)))
    sc, mbs = _system()
    h = build(mbs, parts, ligament_backend=backend)
    compiled = [isinstance(x.function, exu.symbolic.UserFunction) for x in h.ligaments.values()]
    assert compiled == [backend == "symbolic"] * 2
    data = run_dynamic(mbs, solver_settings(0.5, 1e-3), h).sensor_data
    return data


def test_symbolic_and_python_backends_give_the_same_trajectory():
    sym, py = _two_bundle_drop("symbolic"), _two_bundle_drop("python")
    for key in ("tibia/position", "tibia/rotation", "mcl/force", "lcl/force"):
        a, b = sym[key][:, 1:], py[key][:, 1:]
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(b))
    f = sym["mcl/force"][:, 1]
    assert f.min() == 0.0 and f.max() > 2500.0 * 0.06  # slack and linear region both reached


@pytest.mark.parametrize("backend", ["symbolic", "python"])
def test_ligament_longer_than_any_reachable_length_carries_no_force(backend):
    # The body falls 0.2 s from 30 mm below the anchor: at most 30 + g·t²/2 ≈ 226 mm away.
    mass = 1e-3
    parts = Parts(
        bodies=(RigidBodySpec("femur", 0.0, fixed=True, position=(0.0, 0.0, 0.0)),
                RigidBodySpec("tibia", mass, inertia=np.eye(3) * 0.05,
                              position=(0.0, -30.0, 0.0), velocity=(10.0, 0.0, 0.0))),
        ligaments=(LigamentSpec("slack", "femur", (0, 0, 0), "tibia", (3, 0, 0),
                                stiffness=5000.0, l0=300.0),))
    sc, mbs = _system()
    h = build(mbs, parts, ligament_backend=backend)
    data = run_dynamic(mbs, solver_settings(0.2, 1e-3), h).sensor_data
    assert np.all(data["slack/force"][:, 1] == 0.0)
    assert data["slack/length"][:, 1].max() < 300.0
    t, x, y = data["tibia/position"][:, :3].T
    np.testing.assert_allclose(y, -30.0 - 0.5 * G * t ** 2, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(x, 10.0 * t, rtol=1e-9, atol=1e-9)


def test_python_law_matches_reference_law_on_every_branch():
    spec = LigamentSpec("x", "a", (0, 0, 0), "b", (0, 0, 0), stiffness=3000.0, l0=40.0)
    fn = python_law(spec)
    for dl in (-1.0, 0.0, 0.5, 2.4, 5.0):
        for v in (-300.0, -1.0, 0.0, 2.0):
            ref = blankevoort1991.force(40.0 + dl, v, 40.0, 3000.0, 0.03, 0.5, 0.01)
            assert fn(None, 0.0, 0, dl, v, 0.0, 0.0, 0.0) == pytest.approx(float(ref), abs=0)


def test_symbolic_law_evaluates_like_the_reference_law():
    sc, mbs, h, _ = _hanging(1e-3, 3000.0, 40.0, 0.01, "symbolic")
    fn = h["acl"].function
    for dl in (-1.0, 0.0, 0.5, 2.4, 5.0):
        for v in (-300.0, -1.0, 0.0, 2.0):
            ref = float(blankevoort1991.force(40.0 + dl, v, 40.0, 3000.0, 0.03, 0.5, 0.01))
            got = fn.Evaluate(mbs, 0.0, int(h["acl"].object), dl, v, 0.0, 0.0, 0.0)
            assert got == pytest.approx(ref, rel=1e-15, abs=0)


def test_unknown_backend_is_an_input_error():
    from kneeexu.errors import InputError
    parts = Parts(bodies=(RigidBodySpec("a", 0.0, fixed=True),
                              RigidBodySpec("b", 1e-3, inertia=np.eye(3))),)
    sc, mbs = _system()
    with pytest.raises(InputError, match="backend"):
        build(mbs, parts, ligament_backend="numba")
