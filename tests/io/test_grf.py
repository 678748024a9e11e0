import numpy as np
import pytest

from kneeexu.errors import InputError
from kneeexu.io.grf import foot_loads, read_external_loads, resampled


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
