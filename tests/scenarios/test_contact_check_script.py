"""The contact check scenario script, run end to end in a short form."""

import pytest

from kneeexu.paths import PROJECT_ROOT
from kneeexu.results import read_table

from .scripts import load_script

SHORT = {"experiment": {"approach": [0.0, 0.3], "flexion_angles": [0.0]}}


def _script():
    return load_script("contact_check")


@pytest.mark.parametrize("name", ["contact_check.yaml", "contact_check_lenhart.yaml"])
def test_script_writes_outputs(name, tmp_path, request):
    if "lenhart" in name:
        request.getfixturevalue("jam_knee")
    mod = _script()
    run = mod.main(PROJECT_ROOT / "scenarios" / name, run="short", overrides=SHORT,
                   root=tmp_path, progress=lambda *_: None)
    assert (run / "scenario.resolved.yaml").is_file()
    assert (run / "force_vs_approach.png").stat().st_size > 5000
    table = read_table(run / "contact_check.csv")
    assert table["force"][0] == "N" and len(table["force"][1]) >= 2
    assert list(run.glob("pressure_*.png"))


def test_cli_reports_bad_scenario_without_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("extends: " + str(PROJECT_ROOT / "scenarios" / "contact_check.yaml")
                   + "\nname: bad\ngeometry: {sdf_spacing: -1 mm}\n")
    assert _script().cli([str(bad)]) == 2
    err = capsys.readouterr().err
    assert "geometry.sdf_spacing" in err and "must be positive" in err
