"""Wall time of the passive-flexion knee: 2 s simulated at h = 1 ms on both knees.

Rows per knee (same process; kernels compiled by a warm-up run first, excluded):
  full            the scenario's knee: compiled (symbolic) ligaments, batched contacts;
  python ligs     the same with the Python ligament callbacks;
  loads coupling  contacts as user-function loads (timed per evaluate call), --loads-time s;
  no contacts     contacts left out, gravity and tone off (flexion still driven), --split-time;
  no ligaments    additionally without ligaments (bodies, meniscus bushings, driver).
The settle is the scenario's, the flexion cycle is shortened so that settle + cycle = --end
(2 s), to the scenario's max flexion (or --max-flexion). No retries by default (--halvings 0):
a run that stops is reported with the time it reached, its figures are for the steps it took.

Split of the full run's wall time, per step, from Exudyn's solver timers (show.computationTime)
and the contact counters:
  contact       the batched contacts' force and Jacobian callbacks: number of evaluations the
                solver asked for x their cost, timed afterwards at the final state;
  ligaments     RHS time per Newton iteration and Jacobian time per Jacobian of the "no
                contacts" run minus those of the "no ligaments" run, x the full run's Newton
                iterations and Jacobians;
  other model   the rest of Exudyn's RHS and Jacobian time (bodies, meniscus bushings, driver);
  linear solver sparse factorisation and Newton increments;
  python hooks  Exudyn's "python" timer (the pre-step functions: loads, settling dampers,
                pressure recording, progress);
  rest          wall time not in those (sensors, solver overhead, Python around the solve).

OpenSim peer: not run. The opensim 4.6 pip package loads neither smith2019.osim nor
lenhart2015.osim's contact (Smith2018ArticularContactForce is a JAM plugin class it does not
register: "object type 'Smith2018ArticularContactForce' is not a registered Object").

Run: ``python benchmarks/knee_passive_flexion.py [--end 2] [--tol 1e-4] [--knees default lenhart]
[--max-flexion DEG] [--halvings N] [--quick]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

import numpy as np  # noqa: E402

from kneeexu import scenario  # noqa: E402
from kneeexu.mbs import SimulationFailed  # noqa: E402
from kneeexu.mbs.contact_batch import BatchedPair  # noqa: E402
from kneeexu.experiments import passive_flexion as pfx  # noqa: E402
from kneeexu.knee import describe_knee  # noqa: E402
from kneeexu.parts import Parts  # noqa: E402
from kneeexu.paths import PROJECT_ROOT, jam_knee_dir  # noqa: E402

YAML = {"default": "knee_passive_flexion.yaml", "lenhart": "knee_passive_flexion_lenhart.yaml"}


@dataclasses.dataclass
class Row:
    label: str
    simulated: float  # s reached
    steps: int
    newton: int
    wall: float
    note: str = ""
    system: object = None
    jacobians: int = 0

    @property
    def ms_per_step(self):
        return 1e3 * self.wall / max(self.steps, 1)


def _solve(label, knee, sc, end, **kw) -> Row:
    t0 = time.perf_counter()
    try:
        run = pfx.run(knee, sc, progress=lambda *_: None, end_time=end, timers=True, **kw)
        system, note = run.system, ""
        reached = end
    except SimulationFailed as exc:
        system = exc.system
        reached = exc.time_reached
        note = f"stopped at t = {reached:.3f} s"
    wall = time.perf_counter() - t0
    it = system.mbs.sys["dynamicSolver"].it
    return Row(label, reached, int(it.currentStepIndex), int(it.newtonStepsCount),
               wall, note, system, int(it.newtonJacobiCount))


def _timer(row: Row) -> dict:
    t = row.system.mbs.sys["dynamicSolver"].timer
    return {"rhs": t.ODE2RHS, "jac": t.jacobianODE2 + t.jacobianODE2_t,
            "linear": t.factorization + t.newtonIncrement, "python": t.python,
            "total": t.total}


def _contact_seconds(system) -> tuple[float, int, int]:
    """(seconds, force evaluations, Jacobian evaluations) of the batched contacts."""
    batch = next((h.coupling.batch for h in system.handles.contacts.values()
                  if isinstance(h.coupling, BatchedPair)), None)
    if batch is None:
        return 0.0, 0, 0
    mbs = system.mbs
    ltg = mbs.systemData.GetObjectLTGODE2(batch.object)
    q = np.asarray(mbs.systemData.GetODE2Coordinates())[ltg]
    q_t = np.asarray(mbs.systemData.GetODE2Coordinates_t())[ltg]
    n_f, n_j = batch.evaluations, batch.jacobian_evaluations

    def per_call(fn, repeat):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        return (time.perf_counter() - t0) / repeat

    t_f = per_call(lambda: batch.generalized_force(q, q_t), 50)
    t_j = per_call(lambda: batch.jacobian_triplets(q, q_t, 1.0, 0.0), 10)
    return n_f * t_f + n_j * t_j, n_f, n_j


def _table(rows) -> None:
    print(f"{'run':16s} {'sim [s]':>8s} {'steps':>6s} {'wall [s]':>9s} {'ms/step':>8s} "
          f"{'steps/s':>8s} {'Newton/step':>11s} {'Jac/step':>8s}  note")
    for r in rows:
        print(f"{r.label:16s} {r.simulated:8.3f} {r.steps:6d} {r.wall:9.2f} "
              f"{r.ms_per_step:8.2f} {1e3 / r.ms_per_step:8.0f} "
              f"{r.newton / max(r.steps, 1):11.2f} {r.jacobians / max(r.steps, 1):8.2f}  "
              f"{r.note}")


def _split(full: Row, nc: Row, nl: Row, contact_s: float) -> dict:
    """Seconds of the full run by part (see the module docstring)."""
    tf, tc, tl = _timer(full), _timer(nc), _timer(nl)
    lig_rhs = max(tc["rhs"] / max(nc.newton, 1) - tl["rhs"] / max(nl.newton, 1), 0.0)
    lig_jac = max(tc["jac"] / max(nc.jacobians, 1) - tl["jac"] / max(nl.jacobians, 1), 0.0)
    split = {"contact": contact_s,
             "ligaments": lig_rhs * full.newton + lig_jac * full.jacobians}
    split["other model"] = max(tf["rhs"] + tf["jac"] - split["contact"] - split["ligaments"],
                               0.0)
    split["linear solver"] = tf["linear"]
    split["python hooks"] = tf["python"]
    split["rest"] = full.wall - sum(split.values())
    return split


def bench_knee(name: str, args) -> None:
    path = PROJECT_ROOT / "scenarios" / YAML[name]
    settle = scenario.load(path).experiment.settle_time
    over = {"experiment": {"cycle_time": f"{args.end - settle} s"},
            "solver": {"newton_rel_tol": args.tol, "max_step_halvings": args.halvings}}
    if args.max_flexion is not None:
        over["experiment"]["max_flexion"] = f"{args.max_flexion} deg"
    sc = scenario.load(path, overrides=over)
    t0 = time.perf_counter()
    knee = describe_knee(sc)
    described = time.perf_counter() - t0
    parts = knee.parts
    print(f"\n{name} knee: {len(parts.bodies)} bodies, {len(parts.ligaments)} ligaments, "
          f"{len(parts.bushings)} meniscus bushings, {len(parts.contact_pairs)} contact pairs; "
          f"describe_knee {described:.1f} s; settle {settle:g} s + flexion 0 -> "
          f"{np.degrees(sc.experiment.max_flexion):.0f} -> 0 deg in {args.end - settle:g} s; "
          f"Newton rel. tol. {args.tol:g}, {args.halvings} step halvings")
    pfx.run(knee, sc, progress=lambda *_: None, end_time=0.01)  # compile, fill caches

    rows = [_solve("full", knee, sc, args.end)]
    contact_s, n_f, n_j = _contact_seconds(rows[0].system)
    rows.append(_solve("python ligs", knee, sc, args.end, ligament_backend="python"))
    ratio = rows[1].ms_per_step / rows[0].ms_per_step
    if args.quick:
        _table(rows)
        print(f"python / symbolic ligaments: {ratio:.2f}x per step")
        return
    loads = _solve("loads coupling", knee, sc, args.loads_time, contact_coupling="loads")
    timed_s, timed_n = loads.system.contact_seconds()
    loads.note = (loads.note + "; " if loads.note else "") + \
        f"evaluate(): {timed_n / max(loads.steps, 1):.0f}/step, " \
        f"{1e3 * timed_s / max(loads.steps, 1):.2f} ms/step"
    rows.append(loads)
    free = dict(contacts_enabled=False, gravity=False, quadriceps=False)
    nc = _solve("no contacts", knee, sc, args.split_time, **free)
    bare = dataclasses.replace(knee, parts=Parts(bodies=parts.bodies,
                                                     bushings=parts.bushings))
    nl = _solve("no ligaments", bare, sc, args.split_time, **free)
    rows += [nc, nl]
    _table(rows)
    full = rows[0]
    per = 1e3 / max(full.steps, 1)
    print("split of 'full' per step: " + ", ".join(
        f"{k} {v * per:.2f} ms" for k, v in _split(full, nc, nl, contact_s).items())
        + f" (of {full.ms_per_step:.2f} ms; contacts {n_f / max(full.steps, 1):.1f} force + "
        f"{n_j / max(full.steps, 1):.2f} Jacobian evaluations/step)")
    print(f"python / symbolic ligaments: {ratio:.2f}x per step; target <= 5 ms/step: "
          f"{'met' if full.ms_per_step <= 5 else 'not met'}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--end", type=float, default=2.0, help="simulated time [s]")
    ap.add_argument("--tol", type=float, default=1e-4, help="Newton relative tolerance")
    ap.add_argument("--loads-time", type=float, default=0.2, help="loads-coupling run [s]")
    ap.add_argument("--split-time", type=float, default=0.5, help="split runs [s]")
    ap.add_argument("--knees", nargs="+", default=["default", "lenhart"], choices=list(YAML))
    ap.add_argument("--max-flexion", type=float, default=None,
                    help="override the scenario's max flexion [deg]")
    ap.add_argument("--halvings", type=int, default=0, help="step halvings on failure")
    ap.add_argument("--quick", action="store_true", help="only the full and python rows")
    args = ap.parse_args(argv)
    for name in args.knees:
        if name == "lenhart" and not jam_knee_dir().is_dir():
            print(f"\nlenhart knee: skipped, {jam_knee_dir()} is absent")
            continue
        bench_knee(name, args)
    print("\nOpenSim peer: not run (opensim 4.6 cannot load the JAM plugin class "
          "Smith2018ArticularContactForce used by smith2019.osim / lenhart2015.osim)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
