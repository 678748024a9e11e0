"""The passive flexion scenario script, run end to end in a short form."""

import json

import numpy as np
import pytest

from kneeexu.paths import PROJECT_ROOT
from kneeexu.results import read_table

from .scripts import load_script

# A tenth of a second of settling and a 3 deg flexion cycle of 0.1 s. Newton tolerance 1e-4
# as in tests/experiments/test_passive_flexion.py.
SHORT = {"experiment": {"settle_time": "0.1 s", "cycle_time": "0.1 s", "max_flexion": "3 deg",
                        "pressure_map_angles": ["0 deg", "3 deg"],
                        "rest_speed": 0},
         "solver": {"newton_rel_tol": 1e-4}}


def _script():
    return load_script("knee_passive_flexion")


@pytest.mark.parametrize("name", ["knee_passive_flexion.yaml",
                                  "knee_passive_flexion_lenhart.yaml",
                                  "knee_passive_flexion_literature.yaml",
                                  "knee_passive_flexion_lenhart_literature.yaml"])
def test_script_writes_outputs(name, tmp_path, request):
    if "lenhart" in name:
        request.getfixturevalue("jam_knee")
    run = _script().main(PROJECT_ROOT / "scenarios" / name, run="short", overrides=SHORT,
                         root=tmp_path, progress=lambda *_: None)
    assert (run / "scenario.resolved.yaml").is_file()
    table = read_table(run / "passive_flexion.csv")
    assert table["time"][0] == "s" and table["time"][1][-1] == pytest.approx(0.2)
    assert table["flexion_prescribed"][0] == "deg"
    assert table["flexion_prescribed"][1].max() == pytest.approx(3.0, rel=1e-3)
    assert table["tibia_flexion"][0] == "deg" and table["tibia_anterior"][0] == "mm"
    assert table["ACL_AM_length"][0] == "mm" and table["PT_2_force"][0] == "N"
    assert table["patellofemoral_force"][1][-1] > 1.0
    # The quadriceps lines as applied: ramped in over the settle, then the source's 7.5 N.
    unit, quad = table["quadriceps_vastus_medialis_force"]
    assert unit == "N" and quad[0] < 1.0 and quad[-1] == pytest.approx(7.5, rel=1e-9)
    arrays = np.load(run / "passive_flexion_arrays.npz")
    units = json.loads(str(arrays["__units__"]))
    assert units["patellar_pressure"] == "MPa" and units["wedge_positions_medial"] == "mm"
    assert arrays["patellar_pressure"].shape[1] == len(arrays["patellar_element_areas"])
    for png in ("bundle_length_vs_flexion.png", "contact_forces_vs_flexion.png",
                "patellar_pressure_0deg.png", "patellar_pressure_3deg.png"):
        assert (run / png).stat().st_size > 5000, png


def test_cli_reports_bad_scenario_without_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("extends: " + str(PROJECT_ROOT / "scenarios" / "knee_passive_flexion.yaml")
                   + "\nname: bad\nexperiment: {kind: passive_flexion, cycle_time: -1 s}\n")
    assert _script().cli([str(bad)]) == 2
    err = capsys.readouterr().err
    assert "experiment.cycle_time" in err and "must be positive" in err
