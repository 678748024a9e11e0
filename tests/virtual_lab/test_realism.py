import json

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.io.markers import MarkerData
from kneeexu.virtual_lab import Realism, apply_realism

RATE = 100.0


def _still(n=1000, m=4):
    t = np.arange(n) / RATE
    # offset by 1 mm so no true coordinate is 0: any 0 after dropouts would be a fake fill
    pos = np.tile(np.arange(3 * m, dtype=float).reshape(1, m, 3), (n, 1, 1)) * 10.0 + 1.0
    return MarkerData(t, pos, [f"m{i}" for i in range(m)], RATE)


def test_defaults_change_nothing():
    data = _still()
    out, truth = apply_realism(data, Realism())
    assert np.array_equal(out.positions, data.positions)
    assert truth["gaps"] == [] and truth["artifact_directions"] == {}


def test_noise_sd():
    data = _still()
    out, truth = apply_realism(data, Realism(noise_sd=0.5, seed=11))
    sd = np.std(out.positions - data.positions)
    assert abs(sd - 0.5) < 0.05 and truth["noise_sd"] == 0.5 and truth["seed"] == 11


def test_dropouts_are_nan_and_recorded():
    data = _still()
    out, truth = apply_realism(data, Realism(dropout_rate=0.5, dropout_duration=0.2, seed=2))
    assert truth["gaps"], "expected some gaps over 10 s x 4 markers at 0.5 gaps/s"
    assert not np.any(out.positions == 0.0)
    expected = np.zeros(out.gaps().shape, dtype=bool)
    for g in truth["gaps"]:
        j = data.names.index(g["marker"])
        expected[(data.time >= g["start"] - 1e-12) & (data.time <= g["end"] + 1e-12), j] = True
    assert np.array_equal(out.gaps(), expected)
    assert np.all(np.isnan(out.positions[expected]))
    assert np.array_equal(out.positions[~expected], data.positions[~expected])
    json.dumps(truth)  # plain JSON types only


def test_skin_artifact_follows_driver_exactly():
    data = _still(n=50)
    s = np.sin(np.linspace(0, 3, 50))
    out, truth = apply_realism(data, Realism(skin_artifact=3.0, seed=5), driver=s)
    u = np.array([truth["artifact_directions"][n] for n in data.names])
    assert np.allclose(np.linalg.norm(u, axis=1), 1.0)
    assert np.allclose(out.positions - data.positions, 3.0 * s[:, None, None] * u[None], atol=1e-12)
    json.dumps(truth)


def test_same_seed_same_result_and_missing_driver_raises():
    data = _still(n=20)
    a, _ = apply_realism(data, Realism(noise_sd=1.0, seed=4))
    b, _ = apply_realism(data, Realism(noise_sd=1.0, seed=4))
    assert np.array_equal(a.positions, b.positions)
    with pytest.raises(InputError, match="driver"):
        apply_realism(data, Realism(skin_artifact=1.0))
    with pytest.raises(InputError, match="noise_sd"):
        Realism(noise_sd=-1.0)
