import numpy as np

from kneeexu.io.mot import read_mot
from kneeexu.results import read_table
from tests.scenarios.scripts import load_script


def test_script_runs_ik_then_forward_dynamics_with_the_anatomical_knee(tmp_path):
    script = load_script("gait_normal")
    run = script.main(script.HERE / "gait_normal_anatomical.yaml", run="short", root=tmp_path,
                      progress=lambda s: None,
                      overrides={"experiment": {"walk": {"cycles": 0.2}}})
    for name in ("scenario.resolved.yaml", "ik/joint_angles.mot", "ik/summary.md",
                 "fd_joint_angles.mot", "joint_angles_ik_fd.png", "ground_reaction.csv",
                 "ground_reaction.png", "stabiliser_loads.csv", "summary.md",
                 "knee_kinematics.csv", "muscle_forces.sto", "muscle_forces.png",
                 "knee_loads.csv", "knee_loads.png"):
        assert (run / name).is_file(), name
    angles = read_mot(run / "fd_joint_angles.mot")
    assert angles.in_degrees and "knee_r" in angles.columns and "pelvis_tx" in angles.columns
    grf = read_table(run / "ground_reaction.csv")
    unit, vertical = grf["foot_r_y"]
    assert unit == "N" and vertical.max() > 0.0
    assert "completed" in (run / "summary.md").read_text()
    # The anatomical knee walks inside the body, driven by the right leg's muscles: its
    # Grood–Suntay flexion is the body's knee coordinate, and it flexes with the walk.
    knee = read_table(run / "knee_kinematics.csv")
    flexion = knee["tibia_flexion"][1]
    assert np.ptp(flexion) > 2.0 and np.all(np.abs(flexion) < 40.0)
    # Its loads are written and summarised, marked provisional until its envelope is right;
    # the short run holds no whole cycle, so no reading at 30 or 90 % of gait.
    loads = read_table(run / "knee_loads.csv")
    assert loads["tibiofemoral_total"][0] == "N" and loads["tibiofemoral_total"][1].max() > 0.0
    summary = (run / "summary.md").read_text()
    assert "Knee loads: provisional" in summary and "outside the record" in summary
    muscles = read_mot(run / "muscle_forces.sto")
    assert len(muscles.columns) == 44 and min(v.min() for v in muscles.columns.values()) >= 0.0


def test_jw_script_scores_his_implant_knee_against_its_measurement(tmp_path, gc4_jw):
    """JW's walk from 1.65 s (his right heel strikes at 1.68 s) for 0.15 s: IK, then forward
    dynamics with his implant knee, its tray-frame force written beside the implant's."""
    script = load_script("gait_normal")
    run = script.main(script.HERE / "gait_normal_jw.yaml", run="short", root=tmp_path,
                      progress=lambda s: None,
                      overrides={"experiment": {"start_time": 1.65, "end_time": 1.80}})
    for name in ("knee_loads.csv", "invivo_contact.csv", "invivo_contact.png", "summary.md",
                 "emg_timing.csv", "emg_timing.png"):
        assert (run / name).is_file(), name
    table = read_table(run / "invivo_contact.csv")
    unit, total = table["predicted_total"]
    assert unit == "N" and np.all(np.isfinite(total))
    # Loading response: the insert carries load through both dishes.
    assert total.max() > 100.0
    summary = (run / "summary.md").read_text()
    assert "against the implant's measurement" in summary and "Thelen et al. 2014" in summary
    # No menisci on the implant knee: no meniscal lines in its summary.
    assert "meniscus carries" not in summary
    # His EMG timed beside the model's muscle forces, one row per channel.
    assert "| vaslat | vaslat_r |" in summary and "| gmax | glmax1_r+glmax2_r+glmax3_r |" in summary


def test_jw_feedforward_script_writes_the_inverse_dynamics_and_feeds_it_forward(tmp_path,
                                                                                 gc4_jw):
    """The same short window with the inverse-dynamics feed-forward: the moments and the
    muscles' share are written (OpenSim storage files) and reach the muscles."""
    script = load_script("gait_normal")
    run = script.main(script.HERE / "gait_normal_jw_feedforward.yaml", run="short",
                      root=tmp_path, progress=lambda s: None,
                      overrides={"experiment": {"start_time": 1.65, "end_time": 1.80}})
    moments = read_mot(run / "inverse_dynamics.sto")
    assert {"knee_r_moment", "ankle_r_moment", "hip_l_flexion_moment"} <= set(moments.columns)
    share = read_mot(run / "feedforward_forces.sto")
    assert len(share.columns) == 44 and min(v.min() for v in share.columns.values()) >= 0.0
    # His right loading response (heel strike 1.68 s) needs a knee extensor moment, which the
    # share gives the vasti.
    assert share.column("vaslat_r").max() > 50.0
    assert (run / "inverse_dynamics.png").is_file()
    summary = (run / "summary.md").read_text()
    assert "feed-forward: inverse dynamics" in summary and "residual on the pelvis" in summary
