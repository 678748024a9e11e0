"""Wall time of marker-driven gait IK on the embedded default, side by side in one process.

Rows (the same normative walk filmed once, --cycles gait cycles, h = 1 ms; medians of
--repeats runs, kernels compiled by a warm-up run first, excluded):
  hinge knee           gait_ik_hinge.yaml: the body with a hinge right knee, floor contact;
  hinge, no floor      the same without floor contact (the body and markers alone);
  anatomical knee      gait_ik.yaml: the default knee part inside the body (its settle at the
                       start flexion timed separately);
  floor in numpy       the hinge row with the floor contact evaluated by the tissue-law numpy
                       reference instead of the compiled kernel (the baseline of that kernel).
Figures: wall time per simulated second, ms per step, Newton iterations per step, and the
ratio to the hinge row. The issue's targets: <= 2 s per simulated second with the hinge knee,
<= 10 s with the full anatomical knee (on the Lenhart trial, not yet built).

OpenSim peer (--peer, needs ../shared/data and the opensim package): subject01 walk1 on the
same model geometry. OpenSim 4.6 scales gait2354 with the shared Scale setup (marker placement
included) in a scratch folder; its IK runs with the shared IK setup (its weights, 0.4-1.6 s);
ours reads the scaled .osim with its placed markers (gait_ik_subject01.yaml without its own
scale step) and runs the bushing IK over the same span. Printed: wall times, marker RMS and
max (unweighted, over the markers both use), per-coordinate RMS difference of the angles.
The Lenhart trial's peer (lenhart2015.osim stripped of its Smith2018 components) is not built.

Run: ``python benchmarks/gait_ik.py [--cycles 0.5] [--repeats 3] [--quick] [--peer]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

from kneeexu import scenario  # noqa: E402
from kneeexu.body import describe_body  # noqa: E402
from kneeexu.body.markers import marker_set  # noqa: E402
from kneeexu.contact.floor import FloorContact  # noqa: E402
from kneeexu.experiments import gait_ik, gait_markers  # noqa: E402
from kneeexu.knee import describe_knee  # noqa: E402
from kneeexu.paths import PROJECT_ROOT, shared_data_dir  # noqa: E402


class _NumpyFloor(FloorContact):
    """The floor through the numpy reference (no Jacobian: the coupling differentiates)."""

    def evaluate(self, pose_a, pose_b, vel_a, vel_b, want_jacobian=False):
        return self.evaluate_reference(pose_a, pose_b, vel_a, vel_b)


def _setup(yaml: str, cycles: float, tmp: Path):
    sc = scenario.load(PROJECT_ROOT / "scenarios" / yaml,
                       overrides={"experiment": {"walk": {"cycles": cycles}}})
    model = describe_body(sc.body)
    locs = marker_set(model)
    filmed = gait_markers.film_normative_walk(model, locs, sc.experiment, tmp)
    data = filmed.recording.data
    pairing = gait_markers.pair_markers(gait_markers.model_markers(locs), data,
                                        sc.experiment.marker_map, file="virtual")
    targets = gait_markers.prepare_targets(data, pairing.columns, sc.experiment)
    return sc, model, pairing, targets


def _one(sc, model, pairing, targets, *, floor=True, knee=None, numpy_floor=False):
    cfg = sc.experiment
    if not floor:
        cfg = type(cfg)(**{**cfg.__dict__, "floor": False})
    original = gait_ik.body_parts
    if numpy_floor:
        def patched(m, **kw):
            bp = original(m, **kw)
            for name, c in bp.contacts.items():
                c.__class__ = _NumpyFloor
            return bp
        gait_ik.body_parts = patched
    try:
        t0 = time.perf_counter()
        res = gait_ik.run(model, pairing, targets, cfg, knee=knee, solver=sc.solver,
                          scenario=sc if knee is not None else None, progress=lambda s: None)
        total = time.perf_counter() - t0
    finally:
        gait_ik.body_parts = original
    span = float(res.time[-1] - res.time[0]) + cfg.lead_in
    return {"wall": res.wall, "total": total, "span": span, "steps": res.steps,
            "newton": res.newton_iterations, "ok": res.completed}


def _opensim_scale_and_ik(tmp: Path):
    """OpenSim's scaled model and IK in ``tmp``: (scaled .osim, IK .mot, marker error .sto,
    scale wall s, IK wall s)."""
    import shutil

    import opensim

    src = shared_data_dir() / "opensim_subject01"
    for name in ("gait2354_simbody.osim", "gait2354_Scale_MarkerSet.xml", "subject01_static.trc",
                 "subject01_walk1.trc", "subject01_Setup_Scale.xml", "subject01_Setup_IK.xml"):
        shutil.copy(src / name, tmp / name)
    cwd = os.getcwd()
    os.chdir(tmp)   # the setups name their files relative to their own folder
    try:
        t0 = time.perf_counter()
        opensim.ScaleTool("subject01_Setup_Scale.xml").run()
        t_scale = time.perf_counter() - t0
        model = opensim.Model("subject01_simbody.osim")
        model.initSystem()
        ik = opensim.InverseKinematicsTool("subject01_Setup_IK.xml")
        ik.setModel(model)
        ik.setMarkerDataFileName("subject01_walk1.trc")
        ik.setOutputMotionFileName(str(tmp / "opensim_ik.mot"))
        ik.set_report_errors(True)
        ik.setResultsDir(str(tmp))
        t0 = time.perf_counter()
        ik.run()
        t_ik = time.perf_counter() - t0
    finally:
        os.chdir(cwd)
    return tmp / "subject01_simbody.osim", tmp / "opensim_ik.mot", t_scale, t_ik


def peer(repeats: int) -> None:
    """OpenSim's scale + IK against ours on subject01 walk1 (see the module docstring)."""
    import numpy as np

    from kneeexu.body.kinematics import point_positions, segment_poses
    from kneeexu.body.from_osim import root_pose
    from kneeexu.io.mot import read_mot
    from kneeexu.io.osim import read_osim

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scaled, mot_path, t_scale, t_ik = _opensim_scale_and_ik(tmp)
        sc = scenario.load(PROJECT_ROOT / "scenarios" / "gait_ik_subject01.yaml",
                           overrides={"body": {"osim": str(scaled), "marker_set": None},
                                      "experiment": {"static": None}})
        cfg = sc.experiment
        model = describe_body(sc.body)
        from kneeexu.body import model_markers
        locs = model_markers(model)
        data = gait_markers.read_markers(cfg.trial)
        pairing = gait_markers.pair_markers(gait_markers.model_markers(locs), data,
                                            cfg.marker_map, file=cfg.trial)
        targets = gait_markers.prepare_targets(data, pairing.columns, cfg)
        walls, res = [], None
        for _ in range(repeats):
            res = gait_ik.run(model, pairing, targets, cfg, progress=lambda s: None)
            walls.append(res.wall)
        theirs = read_mot(mot_path)
        osim = read_osim(scaled)
        # OpenSim's marker errors at its own solution, for the markers both drive (unweighted).
        errs = []
        for k, t in enumerate(theirs.time):
            q = {n: (1000.0 * v[k] if n in ("pelvis_tx", "pelvis_ty", "pelvis_tz")
                     else np.radians(v[k])) for n, v in theirs.columns.items()}
            r, p = root_pose(osim, q)
            poses = segment_poses(model, {n: np.array([q[n]]) for n in q if n in res.coordinates},
                                  r[None], p[None])
            i = int(np.argmin(np.abs(targets.time - t)))
            errs.append([np.linalg.norm(point_positions(poses, m.segment, m.point)[0]
                                        - targets.positions[i, j])
                         for j, m in enumerate(pairing.model)])
        errs = np.array(errs)
    print(f"\nOpenSim peer: subject01 walk1 {cfg.start_time:g}-{cfg.end_time:g} s, gait2354 scaled "
          f"by OpenSim's Scale tool (both use that geometry)")
    print(f"{'':22s} {'ours (bushings)':>16s} {'OpenSim 4.6':>12s}")
    print(f"{'wall time [s]':22s} {statistics.median(walls):16.2f} {t_ik:12.2f}"
          f"   (OpenSim's scaling: {t_scale:.2f} s)")
    print(f"{'marker RMS [mm]':22s} {np.sqrt(np.nanmean(res.residuals ** 2)):16.1f} "
          f"{np.sqrt(np.mean(errs ** 2)):12.1f}")
    print(f"{'marker max [mm]':22s} {np.nanmax(res.residuals):16.1f} {errs.max():12.1f}")
    print("per-coordinate RMS difference, ours - OpenSim's [deg]:")
    for name in ("pelvis_tilt", "hip_flexion_r", "hip_adduction_r", "hip_rotation_r",
                 "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l",
                 "lumbar_extension"):
        mine = res.coordinates.get(name)
        if mine is None:   # the pelvis: from the recorded pelvis orientation (z-x-y)
            from kneeexu.experiments.gait_outputs import pelvis_columns
            mine = np.radians(pelvis_columns(res.pelvis_rotation, res.pelvis_position)[name])
        ours = np.interp(theirs.time, res.time, np.degrees(mine))
        d = ours - theirs.column(name)
        print(f"  {name:18s} {np.sqrt(np.mean(d ** 2)):6.2f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=float, default=0.5)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="0.15 cycles, 1 repeat")
    ap.add_argument("--peer", action="store_true", help="also OpenSim's IK on subject01")
    args = ap.parse_args(argv)
    cycles, repeats = (0.15, 1) if args.quick else (args.cycles, args.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        hinge = _setup("gait_ik_hinge.yaml", cycles, Path(tmp) / "h")
        full = _setup("gait_ik.yaml", cycles, Path(tmp) / "a")
        knee = describe_knee(full[0])
        rows = {"hinge knee": lambda: _one(*hinge),
                "hinge, no floor": lambda: _one(*hinge, floor=False),
                "anatomical knee": lambda: _one(*full, knee=knee),
                "floor in numpy": lambda: _one(*hinge, numpy_floor=True)}
        _one(*hinge)  # warm-up: numba kernels compiled and cached
        results = {}
        for label, fn in rows.items():
            runs = [fn() for _ in range(repeats)]
            results[label] = {k: statistics.median(r[k] for r in runs)
                              for k in ("wall", "total", "span", "steps", "newton")}
            results[label]["ok"] = all(r["ok"] for r in runs)
    base = results["hinge knee"]["wall"] / results["hinge knee"]["span"]
    print(f"gait IK, normative walk, {cycles:g} cycles + lead-in, h = 1 ms, median of {repeats}")
    print(f"{'row':18s} {'s/sim-s':>8s} {'ms/step':>8s} {'Newton/step':>11s} {'steps':>6s} "
          f"{'vs hinge':>8s} {'wall+setup s':>12s}")
    for label, r in results.items():
        per = r["wall"] / r["span"]
        print(f"{label:18s} {per:8.2f} {1e3 * r['wall'] / max(r['steps'], 1):8.2f} "
              f"{r['newton'] / max(r['steps'], 1):11.2f} {r['steps']:6.0f} {per / base:8.2f} "
              f"{r['total']:12.1f}" + ("" if r["ok"] else "  (FAILED)"))
    if args.peer:
        peer(repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
