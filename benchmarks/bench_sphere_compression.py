"""Benchmark: the continuum-only suspended sphere compressed to 50% between rigid plates.

Cytoplasm + nucleus (quadratic neo-Hookean tetrahedra, paper Table 2), no membrane and no
cytoskeleton, frictionless rigid plates moving symmetrically from the poles to +-D/4.
Rigid-body modes are removed as in the pipeline's load case (`endopipe.job.cases.suspended_compression`): the plates
hold z and, through the pole nodes, the tilts; in plane the node nearest the centre (x, y), the
node nearest (R, 0, 0) (y) and the top pole (x, y).  No support carries z, so the two plate
forces must balance; the largest support reaction is printed as a check.

Prints DOFs, increments, Newton iterations, time per iteration split into assembly and linear
solve, total time and peak memory.  Usage:

    python benchmarks/bench_sphere_compression.py [--size-factor 1.0] [--solver pardiso-single]
    MKL_NUM_THREADS=2 python benchmarks/bench_sphere_compression.py   # PARDISO on both cores
    python benchmarks/bench_sphere_compression.py --contact penalty --curve-csv penalty.csv
    MKL_NUM_THREADS=2 python benchmarks/bench_sphere_compression.py --contact penalty \
        --predictor secant --linear-forcing 1e-3 --fixed-increments 10     # the goal's figure

The solver settings are SolverOptions' defaults (the pipeline's), the linear solver `--solver`.
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from endopipe.config import load_config  # noqa: E402
from endopipe.fem.elements.solid import SolidElementSet  # noqa: E402
from endopipe.frame.mesh import build_mesh  # noqa: E402
from endopipe.fem.contact import RigidPlane, plane_force  # noqa: E402
from endopipe.fem.newton import solve  # noqa: E402
from endopipe.fem.steps import CONTACT_FORMULATIONS, PREDICTORS, Dirichlet, LoadStep, SolverOptions  # noqa: E402
from endopipe.fem.state import DofMap, State  # noqa: E402


def sphere_compression_problem(cfg, size_factor: float, order: int):
    cfg["mesh"]["size_factor"] = size_factor
    cfg["mesh"]["order"] = order
    t0 = time.perf_counter()
    mesh = build_mesh("suspended", cfg, None)
    t_mesh = time.perf_counter() - t0
    x0 = mesh.points_um
    dm = DofMap(len(x0), [])
    sets = []
    for rid, part in ((1, "cytoplasm"), (2, "nucleus")):
        conn = mesh.tets[mesh.tet_region == rid]
        m = cfg["materials"][part]
        sets.append(SolidElementSet(part, conn, x0, dm.solid_element_dofs(conn), m["shear_modulus_Pa"], m["bulk_modulus_Pa"]))
    radius = 0.5 * cfg["geometry"]["suspended"]["cell_diameter_um"]
    outer = np.unique(mesh.surface_tris)

    def nearest(p):
        return int(np.argmin(np.linalg.norm(x0 - np.asarray(p), axis=1)))

    c, a, b = nearest([0, 0, 0]), nearest([radius, 0, 0]), nearest([0, 0, radius])
    supports = [Dirichlet([3 * c, 3 * c + 1], 0.0), Dirichlet([3 * a + 1], 0.0), Dirichlet([3 * b, 3 * b + 1], 0.0)]
    z_top, z_bot = x0[outer, 2].max(), x0[outer, 2].min()
    top = RigidPlane("top", outer, axis=2, side=-1, start_um=z_top, end_um=0.5 * radius)
    bottom = RigidPlane("bottom", outer, axis=2, side=+1, start_um=z_bot, end_um=-0.5 * radius)
    steps = [LoadStep("compression", dirichlet=supports, contacts=[top, bottom], n_increments=20)]
    return mesh, dm, State.initial(x0, 0), sets, steps, (top, bottom), (c, a, b), t_mesh


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--size-factor", type=float, default=1.0)
    ap.add_argument("--order", type=int, default=2, choices=(1, 2))
    ap.add_argument("--solver", default=SolverOptions().linear_solver)
    ap.add_argument("--contact", default=SolverOptions().contact, choices=CONTACT_FORMULATIONS,
                    help="how the frictionless plates keep nodes out (SolverOptions.contact)")
    ap.add_argument("--penalty-factor", type=float, default=SolverOptions().contact_penalty_factor,
                    help="penalty and augmented_lagrangian: k = this x the candidates' mean normal stiffness")
    ap.add_argument("--penetration-tol", type=float, default=SolverOptions().contact_penetration_tol_um,
                    help="augmented_lagrangian: the multipliers' tolerance (um)")
    ap.add_argument("--curve-csv", help="write the force curve (load_fraction, force_top_pN) here")
    ap.add_argument("--easy-iterations", type=int, default=SolverOptions().easy_iterations,
                    help="an increment converged in at most this many Newton iterations (per contact set) is "
                         "followed by a larger one (SolverOptions.easy_iterations)")
    ap.add_argument("--penalty-smoothing", type=float, default=SolverOptions().contact_penalty_smoothing_um,
                    help="penalty: width (um) of the C1 rounding of its kink (SolverOptions.contact_penalty_smoothing_um)")
    ap.add_argument("--predictor", default=SolverOptions().predictor, choices=PREDICTORS,
                    help="the first Newton iterate of an increment (SolverOptions.predictor)")
    ap.add_argument("--linear-forcing", type=float, default=SolverOptions().linear_forcing,
                    help="inexact Newton: solve each direction only to this relative residual (SolverOptions.linear_forcing)")
    ap.add_argument("--correction-estimate", action="store_true",
                    help="converge on the next correction estimated with the last factor (SolverOptions.correction_estimate)")
    ap.add_argument("--fixed-increments", type=int, metavar="N",
                    help="N equal increments, none grown (so that two runs share their load fractions)")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    mesh, dm, st, sets, steps, planes, support_nodes, t_mesh = sphere_compression_problem(cfg, args.size_factor, args.order)
    if args.fixed_increments:
        steps[0].n_increments = args.fixed_increments
        steps[0].max_increment = 1.0 / args.fixed_increments
    curve = []
    def progress(rec, s, r):
        curve.append((rec["load_fraction"], plane_force(r, planes[0])[2]))
        print(f"  increment {len(curve)}: plate travel {rec['load_fraction']:.4f}, {rec['iterations']} iterations, "
              f"{rec['wall_time_s']:.1f} s", flush=True)

    options = SolverOptions(linear_solver=args.solver, contact=args.contact, contact_penalty_factor=args.penalty_factor,
                            contact_penetration_tol_um=args.penetration_tol,
                            contact_penalty_smoothing_um=args.penalty_smoothing,
                            growth=1.0 if args.fixed_increments else SolverOptions().growth,
                            easy_iterations=args.easy_iterations, predictor=args.predictor,
                            linear_forcing=args.linear_forcing, correction_estimate=args.correction_estimate)
    res = solve(sets, dm, st, steps, options, on_increment=progress)
    n_iter = sum(r["iterations"] for r in res.increments)
    t = res.timing
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    reac = np.abs(res.residual[np.concatenate([3 * n + np.arange(3) for n in support_nodes])]).max()
    f_top = plane_force(res, planes[0])[2]
    f_bot = plane_force(res, planes[1])[2]
    print(f"mesh: {len(mesh.tets)} tet{mesh.tets.shape[1]} ({args.size_factor=}), {len(mesh.points_um)} nodes, "
          f"meshing {t_mesh:.1f} s")
    print(f"DOFs: {dm.n_dofs}   linear solver: {args.solver}, {t['factorisations']} factorisations   "
          f"contact: {args.contact}" + ("" if args.contact == "active_set" else
                                        f" (penalty factor {args.penalty_factor:g}, deepest penetration at 50% "
                                        f"{res.increments[-1]['contact_penetration_max_um']:.2e} um)"))
    print(f"increments: {len(res.increments)}   Newton iterations: {n_iter}")
    print(f"time per iteration: assembly {t['assembly_s'] / n_iter:.3f} s, linear solve "
          f"{t['linear_solve_s'] / n_iter:.3f} s, other {(t['total_s'] - t['assembly_s'] - t['linear_solve_s']) / n_iter:.3f} s")
    print(f"assembly share of the iteration time: {t['assembly_s'] / t['total_s']:.2f}")
    print(f"total solve time: {t['total_s']:.1f} s   peak memory (RSS): {peak_mb:.0f} MB")
    print(f"plate forces at 50%: top {f_top:.2f} pN, bottom {f_bot:.2f} pN; max support reaction {reac:.2e} pN")
    print(f"RESULT continuum sphere, {dm.n_dofs} DOFs, {args.solver}, contact {args.contact}, predictor {args.predictor}, "
          f"linear forcing {args.linear_forcing:g}, correction estimate {args.correction_estimate}, "
          f"{len(res.increments)} increments"
          f"{' (fixed)' if args.fixed_increments else ''}, MKL threads {os.environ['MKL_NUM_THREADS']}: "
          f"{t['total_s']:.1f} s wall (goal at 40k DOFs: <= 60 s on 2 cores)")
    print("curve (fraction of plate travel, top plate force pN):")
    for lam, f in curve:
        print(f"  {lam:.4f} {f:10.3f}")
    if args.curve_csv:
        np.savetxt(args.curve_csv, np.array(curve), delimiter=",", header="load_fraction,force_top_pN", comments="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
