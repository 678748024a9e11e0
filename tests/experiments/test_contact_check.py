"""Contact check experiment on the real knee: first touch, force growth, patch-mode law."""

import numpy as np
import pytest

from kneeexu import scenario
from kneeexu.contact import kernel
from kneeexu.experiments import contact_check
from kneeexu.knee.geometry import Pose, lenhart2015
from kneeexu.paths import PROJECT_ROOT

SHORT = {"experiment": {"approach": [0.0, 0.2, 0.5], "flexion_angles": ["0 deg", "45 deg"]}}


@pytest.fixture(scope="module")
def setup(jam_knee):
    sc = scenario.load(PROJECT_ROOT / "scenarios" / "contact_check_lenhart.yaml", overrides=SHORT)
    knee = lenhart2015(data_dir=jam_knee)
    return sc, knee, contact_check.run(knee, sc, progress=lambda *_: None)


def test_forces_start_at_first_touch_and_grow(setup):
    sc, _, res = setup
    ch = {c.name: c.values for c in res.channels}
    pair = ch["pair_index"].astype(int)
    for j, _name in enumerate(sc.contacts):
        for angle in np.unique(ch["flexion"][pair == j]):
            sel = (pair == j) & (ch["flexion"] == angle)
            f = ch["force"][sel]
            assert f[0] < 0.5, "at first touch the force is (nearly) zero"
            assert np.all(np.diff(f) > 0), "pushing further raises the force"
    tf = pair == list(sc.contacts).index("tibiofemoral")
    both = ch["force_medial"][tf] + ch["force_lateral"][tf]
    assert np.allclose(both, ch["force"][tf], rtol=0.05, atol=1.0)


def test_patch_mode_applies_k_delta_n_per_region(setup):
    sc, knee, _ = setup
    pairs = contact_check.setup_pairs(knee, sc, progress=lambda *_: None)
    tf = next(p for p in pairs if p.name == "tibiofemoral")
    law = sc.contacts["tibiofemoral"].law
    pa = knee.reference_poses["femur"]
    pb = knee.reference_poses["tibia"]
    up = np.array([0.0, 1.0, 0.0])
    s0 = contact_check.first_touch(tf.contact, pa, pb, up)
    pose_b = Pose(pb.rotation, pb.translation + (s0 + 0.4) * up)
    zero = (np.zeros(3), np.zeros(3))
    res = tf.contact.evaluate((pa.translation, pa.rotation), (pose_b.translation, pose_b.rotation),
                              zero, zero)
    # Per region k·δ_rⁿ with δ_r the soft maximum of the region's depths (kernel.PATCH_SOFTNESS τ,
    # a few τ below the deepest point at most).
    tau = kernel.PATCH_SOFTNESS
    for r in range(tf.contact.n_regions):
        dmax = res.penetration[tf.contact.labels == r].max()
        force = np.linalg.norm(np.nan_to_num(res.region_force[r]))
        if dmax <= 0:
            assert force == 0.0
            continue
        lo = law.stiffness * max(dmax - 3 * tau, 0.0) ** law.exponent
        assert lo <= force <= law.stiffness * dmax ** law.exponent * (1 + 1e-12)
    # region 0 is medial (smaller z)
    z = [tf.contact.points[tf.contact.labels == r, 2].mean() for r in range(2)]
    assert z[0] < z[1]
