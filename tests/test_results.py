import json

import numpy as np
import pytest

from kneeexu import results
from kneeexu.errors import InputError


def test_table_round_trip_converts_units_at_output(tmp_path):
    chans = [results.Channel("approach", "mm", [0.0, 0.5]),
             results.Channel("force", "kN", [1000.0, 2500.0]),
             results.Channel("angle", "deg", [0.0, np.pi / 2])]
    p = results.write_table(tmp_path / "t.csv", chans)
    assert p.read_text().splitlines()[0] == "approach [mm],force [kN],angle [deg]"
    back = results.read_table(p)
    assert back["force"][0] == "kN" and np.allclose(back["force"][1], [1.0, 2.5])
    assert np.allclose(back["angle"][1], [0.0, 90.0])


def test_bad_channels(tmp_path):
    with pytest.raises(InputError, match="unknown unit"):
        results.Channel("x", "furlong", [1.0])
    with pytest.raises(InputError, match="channel 'b' has shape"):
        results.write_table(tmp_path / "t.csv", [results.Channel("a", "mm", [1, 2]),
                                                 results.Channel("b", "mm", [1])])


def test_arrays_and_run_dir(tmp_path):
    d = results.new_run_dir("demo", "r1", root=tmp_path)
    assert d == tmp_path / "demo" / "r1" and d.is_dir()
    p = results.write_arrays(d / "a.npz", {"pressure": ("MPa", np.ones((2, 3))),
                                           "length": ("m", np.array([1000.0]))})
    z = np.load(p)
    assert json.loads(str(z["__units__"]))["length"] == "m"
    assert z["length"][0] == pytest.approx(1.0)
