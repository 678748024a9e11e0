"""Benchmark of the mesh-contact kernel: compiled (numba) vs plain numpy, same input, same process.

Prints (medians of repeated timings): ms per evaluation and points/s, with the Jacobian off and
on, for every contact mode, on
  (a) a synthetic case: ~2,000 points of a shallow dish against the SDF of a ~10,000-triangle
      ellipsoidal condyle;
  (b) the real Lenhart 2015 knee: the tibial cartilage's vertices against the SDF of the femoral
      articulating surface (subchondral bone offset 2 mm along its vertex normals), both bodies
      in the imaging pose;
  (c) the batched coupling's hot path: 100 fifty-point wedge undersides (element mode, the
      meniscus Hertz law) on a slab, as in benchmarks/contact_coupling.py, all in one
      ``evaluate_pairs`` call: µs per pair with the Jacobian off and on, the slab fixed (its
      rows and columns skipped, as in the coupling) or moving;
plus the SDF build time (cold) and load time (cached), and the JIT compile times (an empty numba
cache, so they are the cold-start figures).

    python benchmarks/contact_kernel.py [--repeat 300]

Imaging pose: the meshes are in their OpenSim body frames femur_distal_r / tibia_proximal_r.
lenhart2015.osim's CustomJoint knee_r connects those two frames directly (no offset frames) and
all six knee coordinates default to 0, so the frames coincide and both poses are the identity.
"""

from __future__ import annotations

import argparse
import atexit
import os
import shutil
import sys
import tempfile
import time

# Empty caches so that the compile and build figures are cold; set before numba is imported.
for _var, _prefix in (("NUMBA_CACHE_DIR", "kneeexu-numba-"), ("KNEEEXU_CACHE", "kneeexu-cache-")):
    os.environ[_var] = tempfile.mkdtemp(prefix=_prefix)
    atexit.register(shutil.rmtree, os.environ[_var], True)

import numpy as np  # noqa: E402
import trimesh  # noqa: E402

from kneeexu.anatomy.cartilage import offset_surface  # noqa: E402
from kneeexu.contact import MeshContact, build_sdf, vertex_points  # noqa: E402
from kneeexu.contact import kernel as K  # noqa: E402
from kneeexu.contact.reference import evaluate_reference  # noqa: E402
from kneeexu.io.mesh import load_mesh  # noqa: E402
from kneeexu.paths import jam_knee_dir  # noqa: E402
from kneeexu.tissues import elastic_foundation, hertz_contact  # noqa: E402

I3, Z3 = np.eye(3), np.zeros(3)


def median_seconds(fn, repeat):
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def contacts(sdf, pts, nrm, area, labels):
    return {
        "patch": MeshContact(sdf, pts, nrm, area, hertz_contact.CARTILAGE, "patch", labels),
        "element": MeshContact(sdf, pts, nrm, area, hertz_contact.CARTILAGE, "element", labels),
        "elastic_foundation": MeshContact(sdf, pts, nrm, area, elastic_foundation.CARTILAGE,
                                          "elastic_foundation", labels, foundation_damping=0.1),
    }


def run_case(title, sdf, pts, nrm, area, labels, pose_a, pose_b, vel_a, vel_b, repeat):
    print(f"\n== {title}: {len(pts)} points, SDF grid {sdf.shape} at {sdf.spacing} mm")
    print(f"{'mode':<20}{'jac':<5}{'active':>7}{'|F| N':>10}{'numba ms':>11}{'numpy ms':>11}"
          f"{'ratio':>8}{'numba Mpts/s':>14}")
    for mode, mc in contacts(sdf, pts, nrm, area, labels).items():
        for jac in (False, True):
            args = mc.kernel_args(pose_a, pose_b, vel_a, vel_b, jac)
            out = K.evaluate_kernel(*args)
            ref = evaluate_reference(*args)
            worst = max(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)
                        for a, b in zip(out, ref) if np.size(b) and np.all(np.isfinite(b)))
            assert worst < 1e-9, (mode, jac, worst)
            t_fast = median_seconds(lambda: K.evaluate_kernel(*args), repeat)
            t_np = median_seconds(lambda: evaluate_reference(*args), max(repeat // 10, 5))
            active = int(np.count_nonzero(out[1]))
            print(f"{mode:<20}{'on' if jac else 'off':<5}{active:>7}"
                  f"{np.linalg.norm(out[0][6:9]):>10.1f}{t_fast * 1e3:>11.4f}{t_np * 1e3:>11.3f}"
                  f"{t_np / t_fast:>8.1f}{len(pts) / t_fast / 1e6:>14.2f}")
        t_eval = median_seconds(lambda: mc.evaluate(pose_a, pose_b, vel_a, vel_b), repeat)
        print(f"{'':<20}MeshContact.evaluate (argument checks + result object), jac off: "
              f"{t_eval * 1e3:.4f} ms")


def run_pairs_case(repeat):
    """(c): every wedge 0.05 mm into the slab, sliding at 2 mm/s and turning slowly."""
    from contact_coupling import model  # the coupling benchmark's wedges (same folder)

    parts, contacts = model(100)
    mc = contacts["wedge"]
    n = len(parts.bodies) - 1
    pos = np.array([b.position for b in parts.bodies], dtype=float)
    pos[1:, 1] -= 0.02 + 0.05  # from 0.02 mm above the slab to 0.05 mm into it
    rot = np.tile(I3, (n + 1, 1, 1))
    vel = np.zeros((n + 1, 3))
    vel[1:] = (2.0, -1.0, 0.5)
    omega = np.zeros((n + 1, 3))
    omega[1:] = (0.05, 0.1, -0.05)
    args = mc.kernel_args((Z3, I3), (Z3, I3), (Z3, Z3), (Z3, Z3))
    npts = n * len(mc.points)
    print(f"\n== (c) {n} wedge pairs of {len(mc.points)} points (element mode) in one "
          f"evaluate_pairs call, SDF grid {mc.sdf.shape} at {mc.sdf.spacing} mm")
    print(f"{'slab':<10}{'jac':<5}{'active':>7}{'µs per pair':>13}")
    for slab_moves in (False, True):
        tables = K.pair_tables([args] * n, [0] * n, list(range(1, n + 1)), [slab_moves] * n,
                               [True] * n)
        work = K.make_workspace(1, 1)
        out = (np.empty((n, 12)), np.empty(npts), np.empty(npts), np.empty((npts, 3)),
               np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 12, 12)), np.empty((n, 12, 12)))
        for jac in (False, True):
            def call():
                K.evaluate_pairs(*tables, pos, rot, vel, omega, jac, work, *out)
            call()
            one = mc.evaluate((pos[0], rot[0]), (pos[1], rot[1]), (vel[0], omega[0]),
                              (vel[1], omega[1]), jac)
            assert np.array_equal(out[0][0], np.concatenate(
                [one.force_a, one.torque_a, one.force_b, one.torque_b]))
            t = median_seconds(call, max(repeat // 10, 5))
            print(f"{'moving' if slab_moves else 'fixed':<10}{'on' if jac else 'off':<5}"
                  f"{np.count_nonzero(out[1]):>7}{t / n * 1e6:>13.2f}")


def timed_sdf(mesh, label):
    cold = build_sdf(mesh)
    warm = build_sdf(mesh)
    assert not cold.from_cache and warm.from_cache
    print(f"SDF of {label} ({len(mesh.faces)} triangles) -> grid {cold.shape}: "
          f"build (cold) {cold.build_seconds:.2f} s, "
          f"load (cached) {warm.build_seconds * 1e3:.1f} ms")
    return warm


def synthetic():
    """Ellipsoidal condyle (radii 20, 25, 20 mm; ~10k triangles) over a shallow dish."""
    condyle = trimesh.creation.uv_sphere(radius=1.0, count=[72, 72])
    condyle.apply_scale([20.0, 25.0, 20.0])
    g = np.linspace(-11.0, 11.0, 45)
    x, y = np.meshgrid(g, g, indexing="ij")
    z = (x ** 2 + y ** 2) / (2 * 60.0)  # concave dish, radius 60 mm
    pts = np.c_[x.ravel(), y.ravel(), z.ravel()]
    nrm = np.c_[-x.ravel() / 60.0, -y.ravel() / 60.0, np.ones(x.size)]
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    area = np.full(len(pts), (g[1] - g[0]) ** 2)
    labels = (pts[:, 0] > 0).astype(np.int64)
    return condyle, pts, nrm, area, labels


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=300, help="timed calls per figure (numba)")
    opt = ap.parse_args()
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} cores")

    t0 = time.perf_counter()
    build_sdf(trimesh.creation.icosphere(subdivisions=1), cache=False)
    print(f"JIT compile of the SDF builder (cold): {time.perf_counter() - t0:.2f} s")
    tiny = build_sdf(trimesh.creation.icosphere(subdivisions=1), cache=False)
    mc = MeshContact(tiny, np.zeros((1, 3)), [[0, 0, 1.0]], [1.0], hertz_contact.CARTILAGE)
    t0 = time.perf_counter()
    mc.evaluate((Z3, I3), (Z3, I3), (Z3, Z3), (Z3, Z3), want_jacobian=True)
    print(f"JIT compile of the contact kernel (cold, all modes in one function): "
          f"{time.perf_counter() - t0:.2f} s")

    condyle, pts, nrm, area, labels = synthetic()
    sdf = timed_sdf(condyle, "synthetic condyle")
    # Condyle lowest point 0.3 mm below the dish bottom; dish rising at 5 mm/s, rolling slightly.
    run_case("(a) synthetic condyle vs dish", sdf, pts, nrm, area, labels,
             (np.array([0.0, 0.0, 20.0 - 0.3]), I3), (Z3, I3),
             (Z3, np.array([0.0, 0.2, 0.0])), (np.array([0.0, 0.0, 5.0]), Z3), opt.repeat)

    knee = jam_knee_dir()
    femur_bone = load_mesh(knee / "lenhart2015-R-femur-subchondral-bone.stl", units="m")
    femur_surface = offset_surface(femur_bone, 2.0)
    tibia = load_mesh(knee / "lenhart2015-R-tibia-cartilage.stl", units="m")
    sdf = timed_sdf(femur_surface, "femoral articulating surface")
    pts, nrm, area, labels = vertex_points(tibia)
    print(f"tibial cartilage: {len(pts)} vertices in {labels.max() + 1} pieces "
          f"(regions), {area.sum():.0f} mm²")
    # Imaging pose (identity, see the module docstring); tibia approaching at 10 mm/s along +y.
    run_case("(b) Lenhart tibial cartilage vs femoral SDF, imaging pose", sdf, pts, nrm, area,
             labels, (Z3, I3), (Z3, I3), (Z3, Z3), (np.array([0.0, 10.0, 0.0]), Z3), opt.repeat)

    run_pairs_case(opt.repeat)


if __name__ == "__main__":
    main()
