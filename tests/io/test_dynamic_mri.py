"""Dynamic-MRI reader: units, time base, Grood–Suntay as the model outputs, real JAM files, errors."""

from __future__ import annotations

from types import MappingProxyType, SimpleNamespace

import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.io.dynamic_mri import (CONDITIONS, model_frames, read_condition, read_experiment,
                                    read_kinematics, tibia_r_in_tibia)
from kneeexu.io.mot import Table, read_mot, write_mot
from kneeexu.knee.geometry import Pose, rotation_about

DEG = np.pi / 180.0
N = 60
K_PEAK = 14  # frame index (0-based) of maximum flexion in the hand file

# A stand-in knee geometry: femur at the identity, tibia and patella at Lenhart-like imaging
# poses, flexion about -z through the femur origin (as the Lenhart knee).
TIBIA_POSE = Pose(rotation_about((1.0, 0.0, 0.0), -1.0 * DEG), np.array([2.0, -3.0, 0.0]))
PATELLA_POSE = Pose(np.eye(3), np.array([53.0, 5.0, 4.0]))
GEOMETRY = SimpleNamespace(
    reference_poses=MappingProxyType({"femur": Pose.identity(), "tibia": TIBIA_POSE,
                                      "patella": PATELLA_POSE}),
    flexion_axis=((0.0, 0.0, 0.0), (0.0, 0.0, -1.0)))
# The femur somewhere in the image frame [mm]: the coordinates must not depend on it.
FEMUR_IMAGE = Pose(rotation_about((0.3, -1.0, 0.5), 2.0), np.array([127.0, 114.0, 119.0]))


def _flexion(k):
    return (25.0 + 20.0 * np.cos(2 * np.pi * (k - K_PEAK) / N)) * DEG  # 5..45 deg, peak at K_PEAK


def _columns(prefix, rotation, position_mm):
    t = np.zeros((len(rotation), 4, 4))
    t[:, :3, :3], t[:, :3, 3], t[:, 3, 3] = rotation, position_mm / 1000.0, 1.0  # m in the file
    return {f"{prefix}_T{i + 1}{j + 1}": t[:, i, j] for i in range(4) for j in range(4)}


def _hand_sto(path, drop=None, patella_drop_mm=3.0):
    """60 frames: tibia flexed about the flexion axis by _flexion, patella moved distally."""
    k = np.arange(N)
    rf, pf = FEMUR_IMAGE.rotation, FEMUR_IMAGE.translation
    rt = np.array([rotation_about((0, 0, -1), a) @ TIBIA_POSE.rotation for a in _flexion(k)])
    pt = np.array([rotation_about((0, 0, -1), a) @ TIBIA_POSE.translation for a in _flexion(k)])
    pp = np.broadcast_to(PATELLA_POSE.translation - [0.0, patella_drop_mm, 0.0], (N, 3))
    cols = {}
    for name, r, p in (("femur_distal_r", np.broadcast_to(np.eye(3), (N, 3, 3)), np.zeros((N, 3))),
                       ("tibia_proximal_r", rt, pt),
                       ("patella_r", np.broadcast_to(np.eye(3), (N, 3, 3)), pp)):
        cols.update(_columns(name, rf @ r, p @ rf.T + pf))  # femur frame -> image frame
    if drop:
        del cols[drop]
    return write_mot(path, Table(k + 1.0, cols, None, {"name": "hand", "DataType": "double"}))


def test_hand_transforms_units_time_and_closed_form_coordinates(tmp_path):
    m = read_kinematics(_hand_sto(tmp_path / "hand.sto"), model_frames(GEOMETRY))
    # m -> mm
    np.testing.assert_allclose(m.poses["femur"][0], np.broadcast_to(FEMUR_IMAGE.translation, (N, 3)),
                               atol=1e-9)
    np.testing.assert_allclose(m.poses["femur"][1][0], FEMUR_IMAGE.rotation, atol=1e-12)
    # time base: 60 frames = one 2 s cycle, flexion peak on the experiment's t = 2 s
    np.testing.assert_allclose(np.diff(m.time), 2.0 / N, rtol=1e-12)
    assert m.peak_frame == pytest.approx(K_PEAK, abs=1e-9)
    assert m.time[K_PEAK] == pytest.approx(2.0, abs=1e-9)
    assert 1.0 <= m.time[0] < 3.0 and m.time[-1] < 5.0
    assert m.phase[K_PEAK] == pytest.approx(0.5) and m.phase[K_PEAK + 30] == pytest.approx(0.0)
    # Grood–Suntay: a pure flexion about the model's axis, patella 3 mm distal
    c = m.coordinates
    np.testing.assert_allclose(c["tibia_flexion"], _flexion(np.arange(N)), atol=1e-12)
    for name in ("tibia_adduction", "tibia_internal_rotation", "tibia_lateral", "tibia_anterior",
                 "tibia_proximal", "patella_flexion", "patella_spin_medial",
                 "patella_tilt_medial", "patella_lateral", "patella_anterior"):
        np.testing.assert_allclose(c[name], 0.0, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(c["patella_proximal"], -3.0, atol=1e-9)
    assert all(ok.all() for ok in m.plausible.values()) and m.notes == ()
    # output channels in deg / mm like the passive-flexion outputs
    ch = {x.name: x for x in m.channels()}
    assert ch["tibia_flexion"].unit == "deg" and ch["patella_proximal"].unit == "mm"
    np.testing.assert_allclose(ch["tibia_flexion"].output_values().max(), 45.0)
    s = m.series()["tibia_flexion"]
    assert s.unit == "deg" and np.allclose(s.time, m.time)


def test_peak_time_wraps_into_the_cycle(tmp_path):
    m = read_kinematics(_hand_sto(tmp_path / "hand.sto"), model_frames(GEOMETRY), peak_time=4.0)
    assert m.time[K_PEAK] == pytest.approx(4.0) and 3.0 <= m.time[0] < 5.0


def test_implausible_patella_is_flagged_and_masked(tmp_path):
    m = read_kinematics(_hand_sto(tmp_path / "hand.sto", patella_drop_mm=0.0),
                        model_frames(GEOMETRY))
    assert m.plausible["patella"].all()
    # a patella tracked 40 mm lateral in some frames (as in the elastic trial) is flagged
    t = read_mot(tmp_path / "hand.sto")
    lateral = FEMUR_IMAGE.rotation[:, 2] * 0.040  # 40 mm along the femoral lateral axis
    for i, c in enumerate("123"):
        t.columns[f"patella_r_T{c}4"] = t.columns[f"patella_r_T{c}4"].copy()
        t.columns[f"patella_r_T{c}4"][10:20] += lateral[i]
    bad = read_kinematics(write_mot(tmp_path / "bad.sto", t), model_frames(GEOMETRY))
    assert np.flatnonzero(~bad.plausible["patella"]).tolist() == list(range(10, 20))
    assert "patella pose implausible in 10 of 60 frames (11..20)" in bad.notes[0]
    assert np.isnan(bad.series()["patella_lateral"].values[10:20]).all()
    assert np.isfinite(bad.series(mask_implausible=False)["patella_lateral"].values).all()


def test_same_coordinates_as_the_passive_flexion_outputs(tmp_path):
    """flexion_outputs.kinematics on the same poses (as if simulated) gives the same numbers."""
    from kneeexu.experiments import flexion_outputs

    m = read_kinematics(_hand_sto(tmp_path / "hand.sto"), model_frames(GEOMETRY))
    data, handles, bodies = {}, {}, {}
    for body in ("femur", "tibia", "patella"):
        p, r = m.poses[body]
        col = m.time[:, None]
        data[f"{body}/position"] = np.hstack([col, p])
        data[f"{body}/rotation"] = np.hstack([col, r.reshape(N, 9)])
        handles[body] = SimpleNamespace(fixed=False, name=body)
        pose = GEOMETRY.reference_poses[body]
        bodies[body] = SimpleNamespace(position=pose.translation, rotation=pose.rotation)

    class Handles(dict):
        pass

    h = Handles(handles)
    h.bodies = handles
    system = SimpleNamespace(handles=h, knee=SimpleNamespace(
        flexion_axis=GEOMETRY.flexion_axis, parts=SimpleNamespace(body=bodies.__getitem__)))
    model = flexion_outputs.kinematics(system, data, N)
    for body, coords in model.items():
        for k, v in coords.items():
            label = flexion_outputs.PATELLA_ANGLE_NAMES.get(k, k) if body == "patella" else k
            np.testing.assert_allclose(m.coordinates[f"{body}_{label}"], v, atol=1e-12)


EXPERIMENT = ("cyclic knee flexion\ndatacolumns 12\ndatarows 3\nendheader\n"
              "time knee_flex_r ankle_flex_r tibia_r_force_px tibia_r_force_py tibia_r_force_pz "
              "tibia_r_force_vx tibia_r_force_vy tibia_r_force_vz tibia_r_torque_x "
              "tibia_r_torque_y tibia_r_torque_z\n"
              "0.0 5 -20 0 -0.35 0 10 0 0 0 0 0\n"
              "0.5 25 -20 0 -0.35 0 -20 0 0 0 0 1.5\n"
              "1.0 45 -20 0 -0.35 0 0 0 5 0 0 0\n")


def test_experiment_units_and_frames(tmp_path):
    p = tmp_path / "hand.mot"
    p.write_text(EXPERIMENT)
    e = read_experiment(p)
    np.testing.assert_allclose(e.knee_flexion, np.radians([5, 25, 45]))
    np.testing.assert_allclose(e.ankle_flexion, np.radians([-20] * 3))
    np.testing.assert_allclose(e.point, [[0, -350, 0]] * 3)                # m -> mm
    np.testing.assert_allclose(e.force[:, 0], [10, -20, 0])                # N
    np.testing.assert_allclose(e.torque[:, 2], [0, 1500, 0])               # N·m -> N·mm
    # moment about the tibia_r origin: r × F, F along x at 350 mm distal -> +z = 350·Fx
    np.testing.assert_allclose(e.moment_about()[:, 2], [3500, -7000 + 1500, 0])
    np.testing.assert_allclose(e.moment_about()[2], [-350 * 5, 0, 0])
    moved = e.in_frame(np.eye(3), [6.0, 0.0, 0.0], "tibia")
    assert moved.frame == "tibia"
    np.testing.assert_allclose(moved.point, [[6, -350, 0]] * 3)
    np.testing.assert_allclose(moved.force, e.force)


def test_experiment_in_radians_and_without_point(tmp_path):
    p = tmp_path / "rad.mot"
    text = EXPERIMENT.replace("datarows 3\n", "datarows 3\ninDegrees no\n")
    p.write_text(text)
    assert read_experiment(p).knee_flexion[2] == pytest.approx(45.0)
    table = read_mot(p)
    for c in ("px", "py", "pz"):
        del table.columns[f"tibia_r_force_{c}"]
    table.in_degrees = True
    e = read_experiment(write_mot(tmp_path / "nopoint.mot", table))
    assert e.point is None and e.knee_flexion[2] == pytest.approx(np.pi / 4)
    np.testing.assert_allclose(e.moment_about(), e.torque)


@pytest.mark.parametrize("column", ["knee_flex_r", "ankle_flex_r", "tibia_r_force_vy"])
def test_missing_experiment_column_names_file_and_column(tmp_path, column):
    table = read_mot(_write(tmp_path / "full.mot", EXPERIMENT))
    del table.columns[column]
    p = write_mot(tmp_path / "short.mot", table)
    with pytest.raises(InputError, match=rf"short\.mot: key '{column}': missing column") as e:
        read_experiment(p)
    assert e.value.file == str(p) and e.value.key == column and e.value.expected


def test_partial_point_columns_are_an_error(tmp_path):
    table = read_mot(_write(tmp_path / "full.mot", EXPERIMENT))
    del table.columns["tibia_r_force_pz"]
    with pytest.raises(InputError, match="'tibia_r_force_pz'.*tibia_r_force_px, tibia_r_force_py"):
        read_experiment(write_mot(tmp_path / "partial.mot", table))


def test_missing_transform_column_names_file_and_column(tmp_path):
    p = _hand_sto(tmp_path / "hole.sto", drop="tibia_proximal_r_T23")
    with pytest.raises(InputError, match=r"hole\.sto: key 'tibia_proximal_r_T23': missing column"):
        read_kinematics(p, model_frames(GEOMETRY))


def test_non_rigid_transform_and_bad_frame_numbers(tmp_path):
    t = read_mot(_hand_sto(tmp_path / "hand.sto"))
    t.columns["patella_r_T11"] = t.columns["patella_r_T11"] * 1.1
    with pytest.raises(InputError, match="row 1: patella_r transform is not a rigid motion"):
        read_kinematics(write_mot(tmp_path / "scaled.sto", t), model_frames(GEOMETRY))
    t = read_mot(_hand_sto(tmp_path / "hand.sto"))
    t.time = t.time * 0.01
    with pytest.raises(InputError, match="key 'time'.*frame numbers"):
        read_kinematics(write_mot(tmp_path / "seconds.sto", t), model_frames(GEOMETRY))


def _write(path, text):
    path.write_text(text)
    return path


# -- the real files -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def real(jam_knee):
    frames = model_frames()
    return {c: read_condition(c, jam_knee, frames) for c in CONDITIONS}


def test_real_experiments(real):
    for c, (e, _) in real.items():
        assert len(e.time) == 501 and e.time[-1] == pytest.approx(5.0)
        assert np.degrees(e.knee_flexion).min() == pytest.approx(5.0)
        assert np.degrees(e.knee_flexion).max() == pytest.approx(45.0)
        np.testing.assert_allclose(np.degrees(e.ankle_flexion), -20.0)
        np.testing.assert_allclose(e.point, np.broadcast_to([0.0, -350.0, 0.0], (501, 3)))
        np.testing.assert_allclose(e.force[:, 1:], 0.0)
        np.testing.assert_allclose(e.torque, 0.0)
    # knee moment of the load about the tibia_r origin (+z extends a right knee) [N·m]:
    # ±amplitude·cos - 3 N·m over the cycles (jam-resources: force = (±A·cos - 3)/0.35 N)
    mz = {c: real[c][0].moment_about()[:, 2] / 1000.0 for c in CONDITIONS}
    assert np.abs(mz["passive"]).max() == 0.0
    assert (mz["inertia"].min(), mz["inertia"].max()) == pytest.approx((-18.0, 12.0))
    assert (mz["elastic"].min(), mz["elastic"].max()) == pytest.approx((-20.0, 14.0))


def test_tibia_r_is_6mm_anterior_of_the_tibia_body(jam_knee):
    r, t = tibia_r_in_tibia(jam_knee / "lenhart2015.osim")
    np.testing.assert_allclose(r, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(t, [6.0, 0.0, 0.0], atol=1e-9)


def test_real_kinematics_time_base_and_ranges(real):
    for c, (e, m) in real.items():
        assert len(m.frame) == 60 and m.frame[0] == 1 and m.frame[-1] == 60  # header says 48
        np.testing.assert_allclose(np.diff(m.time), 2.0 / 60)
        assert 1.0 <= m.time[0] < 3.0 and m.time[-1] < 5.0
        flex = np.degrees(m.coordinates["tibia_flexion"])
        assert 0.0 < flex.min() < 12.0 and 44.0 < flex.max() < 55.0, c
        # at the measured times the measured flexion follows the prescribed one
        prescribed = np.degrees(np.interp(m.time, e.time, e.knee_flexion))
        assert np.corrcoef(flex, prescribed)[0, 1] > 0.99, c
        assert np.sqrt(np.mean((flex - prescribed) ** 2)) < 5.0, c
        # tibiofemoral secondary motion stays small
        for k, lim in (("adduction", 5 * DEG), ("internal_rotation", 7 * DEG), ("lateral", 6.0),
                       ("anterior", 6.0), ("proximal", 6.0)):
            assert np.abs(m.coordinates[f"tibia_{k}"]).max() < lim, (c, k)


def test_real_cycle_is_60_frames_not_48(real):
    """One 2 s cycle in 60 frames: a cosine of 60 frames fits the flexion far better than 48."""
    for c, (_, m) in real.items():
        f = np.degrees(m.coordinates["tibia_flexion"])
        k = np.arange(len(f))

        def rms(n):
            x = np.column_stack([np.ones_like(f), np.cos(2 * np.pi * k / n),
                                 np.sin(2 * np.pi * k / n)])
            return np.sqrt(np.mean((x @ np.linalg.lstsq(x, f, rcond=None)[0] - f) ** 2))

        assert rms(60) < 2.0 and rms(48) > 3 * rms(60), c


def test_real_smallest_flexion_is_near_the_imaging_pose(real):
    """At its least flexed frame the passive knee is a few mm / degrees from the model's imaging
    pose (the GS zero): the measured bodies are the model's bodies."""
    _, m = real["passive"]
    i = int(np.argmin(m.coordinates["tibia_flexion"]))
    c = {k: v[i] for k, v in m.coordinates.items()}
    assert np.degrees(c["tibia_flexion"]) < 12.0
    assert np.degrees(abs(c["tibia_adduction"])) < 2 and np.degrees(abs(c["tibia_internal_rotation"])) < 5
    for k in ("tibia_lateral", "tibia_anterior", "tibia_proximal", "patella_lateral",
              "patella_anterior", "patella_proximal"):
        assert abs(c[k]) < 4.0, k
    assert abs(np.degrees(c["patella_flexion"] - c["tibia_flexion"])) < 3.0


def test_real_plausibility(real):
    for c in ("passive", "inertia"):
        assert all(ok.all() for ok in real[c][1].plausible.values()) and real[c][1].notes == ()
    m = real["elastic"][1]
    assert m.plausible["tibia"].all()
    assert m.plausible["patella"][:5].all() and not m.plausible["patella"][5:].any()
    assert "patella pose implausible in 55 of 60 frames" in m.notes[0]


def test_unknown_condition():
    with pytest.raises(InputError, match="unknown dynamic-MRI condition 'active'"):
        read_condition("active")
