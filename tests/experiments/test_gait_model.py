"""The gait forward dynamics as the loop's model: what it may change, what it refuses."""

import pytest

from kneeexu.errors import InputError
from kneeexu.experiments.gait_model import GaitModel, _check
from kneeexu.paths import PROJECT_ROOT

SCENARIOS = PROJECT_ROOT / "scenarios"


def test_overrides_that_would_change_the_ik_are_refused_by_their_key():
    _check({"experiment": {"fd": {"muscles": {"full_force_error": 4.0}}},
            "contacts": {"tibiofemoral": {"law": {"youngs_modulus": 200.0}}}})
    with pytest.raises(InputError, match="change the IK") as err:
        _check({"body": {"mass": 0.07}})
    assert "key 'body'" in str(err.value)
    with pytest.raises(InputError, match="change the IK") as err:
        _check({"experiment": {"fd": {}, "lowpass": 3.0}})
    assert "experiment.lowpass" in str(err.value)


def test_a_walk_without_the_implant_knee_is_refused():
    with pytest.raises(InputError, match="tray") as err:
        GaitModel(SCENARIOS / "gait_normal.yaml").scenario
    assert "geometry.knee" in str(err.value) and "gc4_jw" in str(err.value)
    with pytest.raises(InputError, match="no IK yet"):
        GaitModel(SCENARIOS / "gait_normal.yaml").ik()


def test_the_settle_which_sets_the_scored_span_is_not_an_override():
    with pytest.raises(InputError, match="change the IK") as err:
        _check({"experiment": {"fd": {"settle": 0.2}}})
    assert "experiment.fd.settle" in str(err.value)
