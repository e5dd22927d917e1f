"""Benchmark: time and memory of the continuum sphere against the number of DOFs.

The problem of `bench_sphere_compression.py` (quadratic neo-Hookean tetrahedra, rigid plates)
meshed at several `mesh.size_factor`s (element size h x factor; DOFs grow as factor^-3).
Each size runs in its own subprocess, so the peak memory (max RSS, from `os.wait4` of that
child) is per size.  A worker meshes (gmsh, timed), builds the element sets and runs
`endopipe.fem.newton.solve` on the first load increment until `--solves` linear solves are done
(the run is stopped there).  The first solve includes PARDISO's one-off analysis; the later
iterations give assembly (element evaluation + scatter into the CSR data) and linear solve
(numerical factorisation + solve, MKL PARDISO mtype -2) per iteration, the median over them.
Also the one-off sparsity pattern (`SparsePattern`) time.

Prints a table, which part dominates at each size, and the growth exponents p of
t ~ DOFs^p fitted over the sizes (least squares in log-log).  Single-threaded BLAS/MKL.

h/4 (factor 0.25) would be ~2.6M DOFs: its element tangents alone would take ~4 GB and the
direct factor (extrapolated from the fit) far more than this 24 GB machine has, so the
default sizes stop at h/2 (~320k DOFs); `--size-factors` takes any list.

    python benchmarks/bench_scaling.py [--size-factors 2 1 0.7 0.5] [--solves 3]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
DEFAULT_SIZE_FACTORS = (2.0, 1.0, 0.7, 0.5)


def worker(size_factor: float, n_solves: int, config: str) -> dict:
    """Measure one size in this process; returns the figures as a dict."""
    import endopipe.fem.newton as newton
    from bench_iteration_floor import _Clock, _instrument, _Stop, iteration_breakdown
    from bench_sphere_compression import sphere_compression_problem
    from endopipe.config import load_config
    from endopipe.fem.steps import SolverOptions

    cfg = load_config(config)
    t0 = time.perf_counter()
    mesh, dm, st, sets, steps, planes, _, t_mesh = sphere_compression_problem(cfg, size_factor, 2)
    t_problem = time.perf_counter() - t0
    pattern_s, pattern_nnz = [], []
    pattern_original = newton.SparsePattern

    class TimedPattern(pattern_original):
        def __init__(self, *args, **kwargs):
            t = time.perf_counter()
            super().__init__(*args, **kwargs)
            pattern_s.append(time.perf_counter() - t)
            pattern_nnz.append(int(self.nnz))

    clock = _Clock()
    undo = _instrument(clock)
    newton.SparsePattern = TimedPattern
    solver_factory = newton.make_linear_solver

    def make_stopping(name="pardiso"):
        inner = solver_factory(name)
        solve_inner = inner.solve

        def solve(pattern, data, rhs):
            x = solve_inner(pattern, data, rhs)
            clock.last_system = None  # keep no copies at large sizes
            if len(clock.solve_spans_s) >= n_solves:
                raise _Stop
            return x

        inner.solve = solve
        return inner

    newton.make_linear_solver = make_stopping
    try:
        newton.solve(sets, dm, st, steps, SolverOptions())
    except _Stop:
        pass
    finally:
        newton.make_linear_solver = solver_factory
        newton.SparsePattern = pattern_original
        undo()
    rows = iteration_breakdown(clock)
    med = np.median(rows, axis=0)
    first = clock.solve_spans_s[0]
    return {
        "size_factor": size_factor,
        "tets": int(len(mesh.tets)),
        "dofs": int(dm.n_dofs),
        "matrix_nnz": pattern_nnz[0] if pattern_nnz else 0,
        "mesh_s": t_mesh,
        "element_sets_s": t_problem - t_mesh,
        "pattern_s": pattern_s[0] if pattern_s else float("nan"),
        "first_solve_s": first[1] - first[0],
        "iterations_measured": int(len(rows)),
        "iteration_s": float(med[0]),
        "assembly_s": float(med[1]),
        "linear_solve_s": float(med[2]),
        "rest_s": float(med[3]),
        "self_peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def run_size(size_factor: float, n_solves: int, config: str) -> dict:
    """One size in a subprocess; adds its peak RSS (MB) from the child's own rusage."""
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", "--size-factors", str(size_factor),
           "--solves", str(n_solves), "--config", config]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"size factor {size_factor}: worker failed with exit code {proc.returncode}")
    row = json.loads(out.strip().splitlines()[-1])
    row["peak_rss_mb"] = usage.ru_maxrss / 1024.0
    row["wall_s"] = time.perf_counter() - t0
    return row


def fit_exponent(dofs, times) -> float:
    return float(np.polyfit(np.log(dofs), np.log(times), 1)[0])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--size-factors", type=float, nargs="+", default=list(DEFAULT_SIZE_FACTORS))
    ap.add_argument("--solves", type=int, default=3, help="linear solves per size (the first is not counted)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.solves < 2:
        ap.error("--solves must be >= 2 (the first solve includes the analysis)")
    if args.worker:
        print(json.dumps(worker(args.size_factors[0], args.solves, args.config)), flush=True)
        return 0

    rows = []
    for f in sorted(args.size_factors, reverse=True):
        row = run_size(f, args.solves, args.config)
        rows.append(row)
        print(f"size factor {f:g}: {row['dofs']} DOFs done in {row['wall_s']:.0f} s", flush=True)
    print(f"\n{'factor':>6s} {'tets':>7s} {'DOFs':>8s} {'nnz (M)':>7s} {'mesh s':>7s} {'sets s':>7s} {'pattern s':>9s} "
          f"{'1st solve s':>11s} {'assembly s/it':>13s} {'solve s/it':>10s} {'rest s/it':>9s} {'peak MB':>8s}  dominant")
    for r in rows:
        parts = {"linear solve": r["linear_solve_s"], "assembly": r["assembly_s"], "rest": r["rest_s"]}
        dominant = max(parts, key=parts.get)
        share = parts[dominant] / r["iteration_s"]
        print(f"{r['size_factor']:6g} {r['tets']:7d} {r['dofs']:8d} {r['matrix_nnz'] / 1e6:7.1f} {r['mesh_s']:7.1f} {r['element_sets_s']:7.2f} "
              f"{r['pattern_s']:9.2f} {r['first_solve_s']:11.2f} {r['assembly_s']:13.3f} {r['linear_solve_s']:10.3f} "
              f"{r['rest_s']:9.3f} {r['peak_rss_mb']:8.0f}  {dominant} ({share:.0%} of an iteration)")
    if len(rows) >= 2:
        dofs = np.array([r["dofs"] for r in rows], float)
        for key, label in (("linear_solve_s", "linear solve"), ("assembly_s", "assembly"), ("mesh_s", "meshing"),
                           ("pattern_s", "sparsity pattern"), ("peak_rss_mb", "peak memory")):
            vals = np.array([r[key] for r in rows], float)
            local = ", ".join(f"{fit_exponent(dofs[i:i + 2], vals[i:i + 2]):.2f}" for i in range(len(rows) - 1))
            print(f"growth exponent p ({label} ~ DOFs^p): {fit_exponent(dofs, vals):.2f} fitted over all sizes; "
                  f"between neighbouring sizes {local}")
        p = fit_exponent(dofs, [r["linear_solve_s"] for r in rows])
        print(f"RESULT linear solve time grows as DOFs^{p:.2f} ({int(dofs[0])} to {int(dofs[-1])} DOFs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
