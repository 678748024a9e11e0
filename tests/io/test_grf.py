import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.experiments.gait_markers import lab_rotation
from kneeexu.io.c3d import ForcePlate
from kneeexu.io.grf import foot_loads, plate_foot_loads, read_external_loads, resampled


@pytest.mark.shared_data
def test_lenhart_plates_become_feet_and_carry_her_weight(shared_data):
    d = shared_data / "jam_healthy_knee"
    loads = foot_loads(d / "overground_17_grf.mot", d / "overground_17_ext_loads.xml")
    assert loads.plates == {"r": ["FP2"], "l": ["FP1", "FP3"]}
    # A walk: each foot's vertical force peaks above body weight in its stance (the .osim's
    # 62 kg: 608 N; 847 N and 843 N measured, 1.39 BW).
    for side in "rl":
        assert 1.0 < loads.force[side][:, 1].max() / (62.0 * 9.81) < 1.6
    loaded = loads.force["r"][:, 1] > 100.0
    assert np.all(np.isfinite(loads.cop["r"][loaded]))
    # 2000 Hz plates on a 100 Hz clock: resampled, not refused.
    t = np.arange(0.0, 2.5, 0.01)
    r = resampled(loads, t)
    assert r.force["r"].shape == (len(t), 3)
    i = np.argmax(loads.force["r"][:, 1])
    j = np.argmin(np.abs(t - loads.time[i]))
    assert r.force["r"][j, 1] == pytest.approx(loads.force["r"][i, 1], rel=0.05)


def test_a_plate_on_another_body_is_named(tmp_path):
    p = tmp_path / "loads.xml"
    p.write_text("<OpenSimDocument><ExternalLoads><objects><ExternalForce name='FP1'>"
                 "<applied_to_body>hand_r</applied_to_body><force_identifier>f_v"
                 "</force_identifier><point_identifier>f_p</point_identifier></ExternalForce>"
                 "</objects></ExternalLoads></OpenSimDocument>")
    plates, _ = read_external_loads(p)
    assert plates[0].body == "hand_r"
    mot = tmp_path / "grf.mot"
    mot.write_text("grf\nversion=1\nnRows=2\nnColumns=7\ninDegrees=no\nendheader\n"
                   "time\tf_vx\tf_vy\tf_vz\tf_px\tf_py\tf_pz\n0\t0\t1\t0\t0\t0\t0\n"
                   "1\t0\t1\t0\t0\t0\t0\n")
    with pytest.raises(InputError, match="hand_r"):
        foot_loads(mot, p)


def _plate(name, time, span, point, fz=700.0):
    on = (time >= span[0]) & (time < span[1])
    force = np.zeros((len(time), 3))
    force[on] = (10.0, 20.0, fz)          # lab: z up
    cop = np.full((len(time), 3), np.nan)
    cop[on] = point
    return ForcePlate(name, np.zeros((4, 3)), np.zeros(3), time, force, np.zeros_like(force),
                      cop, np.zeros(len(time)))


def test_c3d_plates_go_to_the_foot_over_them_in_the_models_axes():
    t = np.arange(0.0, 1.0, 0.001)
    # Lab z up, walking along -x (JW's lab).
    r = lab_rotation("z", "-x")
    plates = [_plate("FP1", t, (0.1, 0.5), (1000.0, 200.0, 0.0)),
              _plate("FP2", t, (0.4, 0.9), (300.0, -50.0, 0.0))]
    # Right foot markers stay over FP1, left over FP2 (model axes), seen every frame.
    right = np.tile((np.array([1000.0, 200.0, 30.0]) @ r.T), (len(t), 2, 1))
    left = np.tile((np.array([300.0, -50.0, 30.0]) @ r.T), (len(t), 2, 1))
    loads = plate_foot_loads(plates, r, {"r": (t, right), "l": (t, left)})
    assert loads.plates == {"r": ["FP1"], "l": ["FP2"]}
    on_r = (t >= 0.1) & (t < 0.5)
    np.testing.assert_allclose(loads.force["r"][on_r], np.tile(r @ (10.0, 20.0, 700.0),
                                                               (on_r.sum(), 1)))
    assert loads.force["r"][on_r, 1] == pytest.approx(700.0)   # lab up is model y
    assert np.all(loads.force["r"][~on_r] == 0.0)
    np.testing.assert_allclose(loads.cop["l"][(t >= 0.4) & (t < 0.9)][0],
                               r @ (300.0, -50.0, 0.0))
    # A plate loaded while no foot marker is seen cannot be assigned: said, with when.
    blind = np.full_like(right, np.nan)
    with pytest.raises(InputError, match="FP1 is loaded at 0.100"):
        plate_foot_loads(plates[:1], r, {"r": (t, blind), "l": (t, blind)})
