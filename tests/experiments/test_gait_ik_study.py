import pytest

from kneeexu import scenario
from kneeexu.errors import InputError
from kneeexu.experiments.gait_ik_study import run_ik_study
from kneeexu.paths import PROJECT_ROOT


def test_an_osim_body_without_a_trial_is_told_why(tmp_path, shared_data):
    # Switching experiment.kind replaces the whole experiment block (documented): the trial of
    # the scenario it extends is gone, and the normative walk cannot stand in for it on an
    # .osim body. The error names the file, the key and the way out.
    path = tmp_path / "fd.yaml"
    base = PROJECT_ROOT / "scenarios" / "gait_ik_subject01.yaml"
    path.write_text(f"extends: {base}\nname: fd\nexperiment:\n  kind: gait_fd\n",
                    encoding="utf-8")
    sc = scenario.load(path)
    with pytest.raises(InputError) as err:
        run_ik_study(sc, path, tmp_path / "out", progress=lambda s: None)
    text = str(err.value)
    assert "fd.yaml" in text and "experiment.trial" in text and "repeat the trial" in text
