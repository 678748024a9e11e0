"""The pure part descriptions: validation and the handles the builder returns for them."""

from __future__ import annotations

import sys

import exudyn as exu
import numpy as np
import pytest
from exudyn.rigidBodyUtilities import RotationMatrixZ

from kneeexu.mbs import build
from kneeexu.errors import InputError
from kneeexu.parts import (BushingSpec, Parts, LigamentSpec, MeshContactPairSpec,
                                RigidBodySpec)


def _body(name="b", **kw):
    kw.setdefault("mass", 1e-3)
    kw.setdefault("inertia", np.eye(3))
    return RigidBodySpec(name, **kw)


def test_descriptions_do_not_import_exudyn():
    import subprocess
    code = ("import sys, kneeexu.parts; "
            "print('exudyn' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_specs_are_frozen_and_store_plain_tuples():
    b = _body(position=np.array([1.0, 2.0, 3.0]), rotation=RotationMatrixZ(0.2))
    assert b.position == (1.0, 2.0, 3.0) and isinstance(b.rotation[0], tuple)
    with pytest.raises(AttributeError):
        b.mass = 2.0  # type: ignore[misc]
    hash(b)


@pytest.mark.parametrize("kwargs, match", [
    (dict(mass=0.0), "positive mass"),
    (dict(inertia=np.diag([1.0, -1.0, 1.0])), "positive definite"),
    (dict(rotation=np.diag([1.0, 1.0, -1.0])), "rotation"),
    (dict(com=(1.0, 2.0)), "com"),
])
def test_bad_bodies_are_rejected(kwargs, match):
    with pytest.raises(InputError, match=match):
        _body(**kwargs)


def test_fixed_body_needs_no_mass():
    assert RigidBodySpec("femur", 0.0, fixed=True).fixed


@pytest.mark.parametrize("kwargs", [dict(l0=0.0), dict(stiffness=-1.0), dict(eps1=0.0),
                                    dict(damping_shortening=-0.1)])
def test_bad_ligaments_are_rejected(kwargs):
    base = dict(name="acl", body_a="a", point_a=(0, 0, 0), body_b="b", point_b=(0, 0, 0),
                stiffness=100.0, l0=30.0)
    with pytest.raises(InputError, match="acl"):
        LigamentSpec(**{**base, **kwargs})


def test_ligament_defaults_are_the_source_values():
    lig = LigamentSpec("x", "a", (0, 0, 0), "b", (0, 0, 0), stiffness=6200.0, l0=30.0)
    assert (lig.eps1, lig.damping_lengthening, lig.damping_shortening) == (0.03, 0.5, 0.01)


def test_parts_check_names_and_references():
    a, b = RigidBodySpec("femur", 0.0, fixed=True), _body("tibia")
    lig = LigamentSpec("acl", "femur", (0, 0, 0), "tibia", (0, 0, 0), stiffness=1.0, l0=1.0)
    with pytest.raises(InputError, match="twice"):
        Parts(bodies=(a, b, _body("acl")), ligaments=(lig,))
    with pytest.raises(InputError, match="unknown body 'tibia'"):
        Parts(bodies=(a,), ligaments=(lig,))
    with pytest.raises(InputError, match="two fixed"):
        Parts(bodies=(a, RigidBodySpec("pelvis", 0.0, fixed=True)),
                  ligaments=(LigamentSpec("x", "femur", (0, 0, 0), "pelvis", (0, 0, 0),
                                          stiffness=1.0, l0=1.0),))
    with pytest.raises(InputError, match="itself"):
        MeshContactPairSpec("c", "k", "tibia", "tibia")


def test_handles_name_every_item():
    femur, tibia = RigidBodySpec("femur", 0.0, fixed=True), _body("tibia", position=(0, -40, 0))
    parts = Parts(
        bodies=(femur, tibia),
        ligaments=(LigamentSpec("acl", "femur", (0, 0, 0), "tibia", (0, 0, 0),
                                stiffness=100.0, l0=45.0),),
        bushings=(BushingSpec.at_global_frame("b", femur, tibia, (0, -20, 0),
                                              stiffness=np.eye(6), damping=np.eye(6)),))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts)
    assert list(h) == ["femur", "tibia", "acl", "b"] and len(h) == 4
    assert set(h.bodies) == {"femur", "tibia"} and set(h.ligaments) == {"acl"}
    assert h["femur"].node is None and h["femur"].fixed
    assert mbs.GetObject(h["femur"].body)["objectType"] == "Ground"
    assert len(h["tibia"].coordinates) == 7  # Euler parameters: 3 + 4
    assert mbs.GetNode(h["tibia"].node)["nodeType"] == "RigidBodyEP"
    assert mbs.GetObject(h["acl"].object)["objectType"] == "ConnectorSpringDamper"
    assert mbs.GetObject(h["b"].object)["objectType"] == "ConnectorRigidBodySpringDamper"
    assert set(h.sensor_numbers()) >= {"tibia/position", "tibia/rotation", "acl/force",
                                       "acl/length", "b/force", "b/torque"}
    with pytest.raises(KeyError):
        h["pcl"]
