"""µs per step of 30 ligaments: built-in linear spring vs symbolic vs Python Blankevoort law.

A tibia-like body (3 kg) hangs from a fixed femur on 30 taut bundles spread over a 40 mm circle
and is released with a small velocity, under gravity; generalized-α, h = 1 ms, 1 s simulated,
the builder's solver settings. Each variant runs 3 times, interleaved, in this one process;
medians are printed side by side with ratios to the built-in spring. A fourth line repeats the
symbolic law with ``computeLoadsJacobian = 0`` to show what the default 2 costs without contact,
and a fifth a Python callback with a scalar (math-only) copy of the law, defined here only, to
separate Exudyn's callback overhead from the numpy reference law's own cost (~40 µs per call).

Run: ``python benchmarks/ligament_functions.py`` (``--runs N`` to change the repeat count).
"""

from __future__ import annotations

import argparse
import os
import statistics

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

import exudyn as exu  # noqa: E402
import numpy as np  # noqa: E402

from kneeexu.mbs import build, run_dynamic, solver_settings  # noqa: E402
from kneeexu.parts import Parts, LigamentSpec, RigidBodySpec  # noqa: E402

N_LIGAMENTS = 30
STEP = 1e-3  # s
END_TIME = 1.0  # s


def _parts() -> Parts:
    rng = np.random.default_rng(1991)
    femur = RigidBodySpec("femur", 0.0, fixed=True, position=(0.0, 0.0, 0.0))
    tibia = RigidBodySpec("tibia", 3e-3, com=(0.0, -150.0, 0.0),
                          inertia=np.diag([2.0e1, 2.0, 2.0e1]) * 3e-3 * 1e3,
                          position=(0.0, -45.0, 0.0), velocity=(20.0, -10.0, 5.0),
                          angular_velocity=(0.2, 0.1, -0.3))
    ligaments = []
    for i in range(N_LIGAMENTS):
        phi = 2.0 * np.pi * i / N_LIGAMENTS
        a = (20.0 * np.cos(phi), -5.0, 20.0 * np.sin(phi))
        b = (22.0 * np.cos(phi + 0.1), 5.0, 22.0 * np.sin(phi + 0.1))
        length = np.linalg.norm(np.array(tibia.position) + b - np.array(a))
        ligaments.append(LigamentSpec(f"lig{i:02d}", "femur", a, "tibia", b,
                                      stiffness=float(rng.uniform(1500.0, 6000.0)),
                                      l0=float(length / (1.0 + rng.uniform(0.01, 0.05)))))
    return Parts(bodies=(femur, tibia), ligaments=tuple(ligaments))


def _scalar_law(spec):
    """The Blankevoort law on Python floats (benchmark only; the builder calls the numpy
    reference law)."""
    l0, k, e1 = spec.l0, spec.stiffness, spec.eps1
    c_len, c_short = spec.damping_lengthening, spec.damping_shortening

    def blankevoort_scalar(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        eps = deltaL / l0
        if eps <= 0.0:
            return 0.0
        spring = 0.25 * k * eps * eps / e1 if eps <= 2.0 * e1 else k * (eps - e1)
        return max(spring + (c_len if deltaL_t >= 0.0 else c_short) * deltaL_t, 0.0)

    return blankevoort_scalar


def _model(variant: str):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    backend = "python" if variant.startswith("python") else "symbolic"
    handles = build(mbs, _parts(), ligament_backend=backend)
    if variant == "linear":
        # Exudyn's own spring-damper: k_lin = k/l0 [N/mm] (the law's linear-region slope).
        for h in handles.ligaments.values():
            mbs.SetObjectParameter(h.object, "springForceUserFunction", 0)
            mbs.SetObjectParameter(h.object, "stiffness", h.spec.stiffness / h.spec.l0)
            mbs.SetObjectParameter(h.object, "damping", h.spec.damping_lengthening)
            h.function = None
    if variant == "python, scalar law":
        for h in handles.ligaments.values():
            h.function = _scalar_law(h.spec)
            mbs.SetObjectParameter(h.object, "springForceUserFunction", h.function)
    return sc, mbs, handles


def _run(variant: str) -> tuple[float, float]:
    """(µs per step, Newton iterations per step) of one run of ``variant``."""
    sc, mbs, handles = _model(variant)
    settings = solver_settings(END_TIME, STEP,
                               loads_jacobian=0 if variant == "symbolic, loads Jacobian 0" else 2)
    report = run_dynamic(mbs, settings, handles, max_halvings=0)
    steps = report.steps_taken or round(END_TIME / STEP)
    return report.wall_time / steps * 1e6, report.newton_iterations / steps


def main(runs: int = 3) -> dict[str, float]:
    variants = ("linear", "symbolic", "python", "symbolic, loads Jacobian 0",
                "python, scalar law")
    times: dict[str, list[float]] = {v: [] for v in variants}
    iters: dict[str, list[float]] = {v: [] for v in variants}
    for _ in range(runs):
        for v in variants:
            us, it = _run(v)
            times[v].append(us)
            iters[v].append(it)
    med = {v: statistics.median(times[v]) for v in variants}
    print(f"{N_LIGAMENTS} Blankevoort ligaments, h = {STEP * 1e3:g} ms, {END_TIME:g} s simulated, "
          f"median of {runs} runs")
    print(f"{'variant':30s} {'µs/step':>9s} {'× linear':>9s} {'Newton it/step':>15s}  runs µs/step")
    for v in variants:
        runs_txt = " ".join(f"{x:.1f}" for x in times[v])
        print(f"{v:30s} {med[v]:9.1f} {med[v] / med['linear']:9.2f} "
              f"{statistics.median(iters[v]):15.2f}  {runs_txt}")
    print(f"symbolic / linear = {med['symbolic'] / med['linear']:.2f}; "
          f"python / symbolic = {med['python'] / med['symbolic']:.2f}; "
          f"python scalar / symbolic = {med['python, scalar law'] / med['symbolic']:.2f}")
    return med


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    main(parser.parse_args().runs)
