"""µs per step and Newton iterations per step of N small contact pairs: loads vs batched coupling.

N wedge-like bodies (0.5 kg each, so ~5 N on each contact, a meniscus wedge's order of load)
rest on a fixed slab: each body carries 50 contact points on its 4 × 8 mm underside (element
mode, the meniscus–cartilage Hertz law per point) against the slab's SDF (0.5 mm grid). They
start 0.02 mm above the slab with small random velocities and spins, so they land, rock and
settle. Generalized-α, h = 1 ms, the builder's solver settings, 0.2 s simulated, no sensors.

Couplings (same process, runs interleaved, medians of ``--runs``, default 3):
  loads              four user-function loads per pair, numerical load Jacobian
                     (computeLoadsJacobian = 2 with declared dependencies);
  batched            one ObjectGenericODE2 over all bodies, all pairs in one compiled call,
                     analytic Jacobian;
  batched_numerical  the same object with Exudyn's numerical object Jacobian.
Ratios are loads / this row. Compile time is excluded (one warm-up run per coupling first).
``max |Δy|``: the largest difference of a body's final height from the loads run [mm].

A second table (``--newton-n``, default 100; 0 skips it) repeats the batched coupling with other
Newton settings than the builder's (``maxModifiedNewtonIterations`` 3, see
kneeexu/mbs/solver.py): ``maxmod8`` is Exudyn's default 8 (the builder's before it was measured here),
``jac/step`` updates the Jacobian every step (``modifiedNewtonJacUpdatePerStep``), ``maxmod1``
allows 1 modified iteration before a Jacobian update.

Run: ``python benchmarks/contact_coupling.py [--n 1 10 100] [--runs 3] [--end 0.2]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

import exudyn as exu  # noqa: E402
import numpy as np  # noqa: E402
import trimesh  # noqa: E402

from kneeexu.mbs import build, run_dynamic, solver_settings  # noqa: E402
from kneeexu.contact import MeshContact, build_sdf  # noqa: E402
from kneeexu.parts import Parts, MeshContactPairSpec, RigidBodySpec  # noqa: E402
from kneeexu.tissues import hertz_contact  # noqa: E402

COUPLINGS = ("loads", "batched", "batched_numerical")
STEP = 1e-3  # s
MASS = 5e-4  # t (0.5 kg)
SIZE = (4.0, 5.0, 8.0)  # mm, wedge box x, y, z
PITCH = 12.0  # mm between wedges on the slab


def _layout(n: int):
    side = int(np.ceil(np.sqrt(n)))
    return [((i % side) * PITCH, (i // side) * PITCH) for i in range(n)], side


def _slab_sdf(side: int):
    extent = side * PITCH + 10.0
    slab = trimesh.creation.box(extents=(extent, 6.0, extent))
    slab.apply_translation((0.5 * (side - 1) * PITCH, -3.0, 0.5 * (side - 1) * PITCH))
    return build_sdf(slab, spacing=0.5, margin=2.0, band=1.5, cache=False)


def _underside_points():
    """50 points (5 × 10) on the wedge's underside (body frame: reference point at the box
    centre), normals down, each with its share of the face area."""
    sx, sy, sz = SIZE
    x = np.linspace(-0.4 * sx, 0.4 * sx, 5)
    z = np.linspace(-0.45 * sz, 0.45 * sz, 10)
    gx, gz = np.meshgrid(x, z, indexing="ij")
    pts = np.column_stack([gx.ravel(), np.full(gx.size, -0.5 * sy), gz.ravel()])
    nrm = np.tile([0.0, -1.0, 0.0], (len(pts), 1))
    area = np.full(len(pts), sx * sz / len(pts))
    return pts, nrm, area


def model(n: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    where, side = _layout(n)
    sdf = _slab_sdf(side)
    pts, nrm, area = _underside_points()
    contact = MeshContact(sdf, pts, nrm, area, hertz_contact.MENISCUS_CARTILAGE, mode="element")
    sx, sy, sz = SIZE
    inertia = MASS / 12.0 * np.diag([sy ** 2 + sz ** 2, sx ** 2 + sz ** 2, sx ** 2 + sy ** 2])
    bodies = [RigidBodySpec("slab", 0.0, fixed=True)]
    pairs = []
    for i, (x, z) in enumerate(where):
        bodies.append(RigidBodySpec(
            f"w{i:03d}", MASS, inertia=inertia, position=(x, 0.5 * sy + 0.02, z),
            velocity=tuple(rng.uniform(-2.0, 2.0, 3)),
            angular_velocity=tuple(rng.uniform(-0.5, 0.5, 3))))
        pairs.append(MeshContactPairSpec(f"c{i:03d}", "wedge", "slab", f"w{i:03d}"))
    return Parts(bodies=tuple(bodies), contact_pairs=tuple(pairs)), {"wedge": contact}


NEWTON_VARIANTS = {"maxmod8": {"maxModifiedNewtonIterations": 8},
                   "jac/step": {"modifiedNewtonJacUpdatePerStep": True},
                   "maxmod1": {"maxModifiedNewtonIterations": 1}}


def run_once(n: int, coupling: str, end_time: float, newton: dict | None = None):
    parts, contacts = model(n)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    h = build(mbs, parts, contacts=contacts, sensors=False, contact_coupling=coupling)
    settings = solver_settings(end_time, STEP)
    for key, value in (newton or {}).items():
        setattr(settings.timeIntegration.newton, key, value)
    t0 = time.perf_counter()
    report = run_dynamic(mbs, settings, h, max_halvings=0)
    wall = time.perf_counter() - t0
    steps = report.steps_taken
    y = np.array([mbs.GetNodeOutput(h[b.name].node, exu.OutputVariableType.Position)[1]
                  for b in parts.bodies if not b.fixed])
    return wall / steps * 1e6, report.newton_iterations / steps, report.jacobians, y


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1, 10, 100])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--end", type=float, default=0.2, help="simulated time [s]")
    ap.add_argument("--newton-n", type=int, default=100,
                    help="N for the Newton-settings table (0: skip it)")
    args = ap.parse_args()
    for c in COUPLINGS:  # compile the kernels (numba cache) outside the timings
        run_once(1, c, 0.01)
    print(f"{'N':>4} {'coupling':<18}{'µs/step':>10}{'Newton it/step':>16}{'Jacobians':>11}"
          f"{'loads/this':>12}{'max |Δy| mm':>13}")
    for n in args.n:
        res = {c: [] for c in COUPLINGS}
        for _ in range(args.runs):
            for c in COUPLINGS:
                res[c].append(run_once(n, c, args.end))
        med = {c: statistics.median(r[0] for r in res[c]) for c in COUPLINGS}
        y_loads = res["loads"][0][3]
        for c in COUPLINGS:
            it = statistics.median(r[1] for r in res[c])
            jac = statistics.median(r[2] for r in res[c])
            dy = float(np.abs(res[c][0][3] - y_loads).max())
            print(f"{n:>4} {c:<18}{med[c]:>10.0f}{it:>16.2f}{jac:>11.0f}"
                  f"{med['loads'] / med[c]:>12.2f}{dy:>13.2e}")
    if args.newton_n > 0:
        n = args.newton_n
        rows = {"default": None, **NEWTON_VARIANTS}
        res = {k: [] for k in rows}
        for _ in range(args.runs):
            for k, v in rows.items():
                res[k].append(run_once(n, "batched", args.end, v))
        base = statistics.median(r[0] for r in res["default"])
        title = f"batched, N = {n}, Newton settings"
        print(f"\n{title:<35}{'µs/step':>10}{'Newton it/step':>16}"
              f"{'Jacobians':>11}{'default/this':>14}{'max |Δy| mm':>13}")
        for k in rows:
            us = statistics.median(r[0] for r in res[k])
            it = statistics.median(r[1] for r in res[k])
            jac = statistics.median(r[2] for r in res[k])
            dy = float(np.abs(res[k][0][3] - res["default"][0][3]).max())
            print(f"{'':>4} {k:<30}{us:>10.0f}{it:>16.2f}{jac:>11.0f}{base / us:>14.2f}"
                  f"{dy:>13.2e}")


if __name__ == "__main__":
    main()
