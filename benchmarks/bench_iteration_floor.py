"""Benchmark: what one Newton iteration costs beside the linear solve it cannot avoid.

Problem: the continuum sphere of `bench_sphere_compression.py` (quadratic neo-Hookean
tetrahedra, frictionless rigid plates), default mesh density.  `endopipe.fem.newton.solve` runs
the first load increment only (stopped from `on_increment`), with the element evaluation
(`_Evaluator.evaluate`) and the linear solver wrapped by timers.  An iteration is the span
from the end of one linear solve to the end of the next: line search and state update,
admissibility check, residual, Dirichlet modification, contact bookkeeping, assembly and the
linear solve.  Its parts: assembly (every `evaluate` call in the span), linear solve (the
`linsolve` call: symmetrisation, index sort, MKL PARDISO numerical factorisation + solve)
and the rest.  The first iteration of a run (it includes the one-off PARDISO analysis) is
not counted.  The machine may be shared, so the increment is run `--runs` times and the
median iteration is reported (the fastest too).

Floor: one factorisation + solve of the same matrix (the tangent and right-hand side of the
last iteration), by pypardiso directly: real symmetric indefinite (mtype -2, as
`endopipe.fem.linsolve`) on the upper triangle, analysis (phase 11) done once beforehand, then
phase 23 (factorise + solve) repeated `--repeats` times; the median is the floor (the minimum
is printed too).  Goal: median iteration <= 1.5 x median floor.  Single-threaded BLAS/MKL.

    python benchmarks/bench_iteration_floor.py [--size-factor 1.0] [--runs 2] [--repeats 7] [--increments 1]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_sphere_compression import sphere_compression_problem  # noqa: E402

import endopipe.fem.newton as newton  # noqa: E402
from endopipe.config import load_config  # noqa: E402
from endopipe.fem.steps import SolverOptions  # noqa: E402

GOAL_ITERATION_OVER_SOLVE = 1.5


class _Stop(Exception):
    """Raised from on_increment to end the run after the measured increments."""


class _Clock:
    """Start/end times of every evaluate and linear-solve call."""

    def __init__(self):
        self.evaluate_spans_s: list[tuple[float, float]] = []
        self.solve_spans_s: list[tuple[float, float]] = []
        self.last_system = None  # (pattern, data, rhs) of the latest linear solve


class _TimedSolver:
    def __init__(self, inner, clock: _Clock):
        self.inner, self.clock, self.name = inner, clock, inner.name

    def solve(self, pattern, data, rhs, rtol=None):
        t0 = time.perf_counter()
        x = self.inner.solve(pattern, data, rhs, rtol=rtol)
        self.clock.solve_spans_s.append((t0, time.perf_counter()))
        self.clock.last_system = (pattern, data.copy(), np.array(rhs, copy=True))
        return x


def _instrument(clock: _Clock):
    """Wrap newton's linear solver factory and the evaluator; returns an undo function."""
    make_original = newton.make_linear_solver
    evaluate_original = newton._Evaluator.evaluate

    def make_timed(name="pardiso"):
        return _TimedSolver(make_original(name), clock)

    def evaluate_timed(self, *args, **kwargs):
        t0 = time.perf_counter()
        out = evaluate_original(self, *args, **kwargs)
        clock.evaluate_spans_s.append((t0, time.perf_counter()))
        return out

    newton.make_linear_solver = make_timed
    newton._Evaluator.evaluate = evaluate_timed

    def undo():
        newton.make_linear_solver = make_original
        newton._Evaluator.evaluate = evaluate_original

    return undo


def _overlap_s(spans, t0, t1):
    return sum(max(0.0, min(b, t1) - max(a, t0)) for a, b in spans)


def iteration_breakdown(clock: _Clock):
    """Per iteration (solve end -> next solve end): (total, assembly, linear solve, rest) s."""
    ends = [b for _, b in clock.solve_spans_s]
    rows = []
    for k in range(1, len(ends)):
        t0, t1 = ends[k - 1], ends[k]
        total = t1 - t0
        asm = _overlap_s(clock.evaluate_spans_s, t0, t1)
        lin = _overlap_s(clock.solve_spans_s, t0, t1)
        rows.append((total, asm, lin, total - asm - lin))
    return np.array(rows)


def pardiso_floor(pattern, data, rhs, repeats: int):
    """Times (s) of pypardiso alone on the upper triangle: analysis once, then factorise+solve."""
    import pypardiso

    a = pattern.symmetric_upper(data)
    a.sort_indices()
    b = np.asfortranarray(np.asarray(rhs, dtype=np.float64).reshape(-1, 1))
    solver = pypardiso.PyPardisoSolver(mtype=-2)
    solver._check_A(a)
    t0 = time.perf_counter()
    solver.set_phase(11)
    solver._call_pardiso(a, b)
    t_analysis = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        solver.set_phase(23)
        t0 = time.perf_counter()
        x = solver._call_pardiso(a, b).ravel()
        times.append(time.perf_counter() - t0)
    # one numerical factorisation (22) and one solve (33) apart, for the split
    solver.set_phase(22)
    t0 = time.perf_counter()
    solver._call_pardiso(a, b)
    t_factor = time.perf_counter() - t0
    solver.set_phase(33)
    t0 = time.perf_counter()
    solver._call_pardiso(a, b)
    t_backsolve = time.perf_counter() - t0
    factor_nnz = int(solver.get_iparm(18))
    solver.free_memory(everything=True)
    full = pattern.matrix(data)
    residual = np.linalg.norm(full @ x - rhs) / np.linalg.norm(rhs)
    return {"analysis_s": t_analysis, "factor_solve_s": np.array(times), "factor_s": t_factor,
            "backsolve_s": t_backsolve, "factor_nnz": factor_nnz, "upper_nnz": a.nnz, "relative_residual": residual}


def rest_pieces(pattern, data, sets, state, repeats: int):
    """Minimum times (s) of the main non-assembly, non-solve pieces of an iteration."""
    constrained = np.zeros(pattern.n_dofs, dtype=bool)
    constrained[::97] = True
    pieces = {
        "dirichlet_data (zero rows/cols)": lambda: pattern.dirichlet_data(data, constrained, 1.0),
        "csr matrix @ prescribed vector": lambda: pattern.matrix(data) @ np.ones(pattern.n_dofs),
        "symmetric_upper (for PARDISO)": lambda: pattern.symmetric_upper(data),
        "admissible (det F of all elements)": lambda: all(es.admissible(state) for es in sets),
    }
    out = {}
    for name, fn in pieces.items():
        best = np.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        out[name] = best
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--size-factor", type=float, default=1.0)
    ap.add_argument("--increments", type=int, default=1, help="load increments to run (measured)")
    ap.add_argument("--runs", type=int, default=2, help="times the measured increments are run (shared machine)")
    ap.add_argument("--repeats", type=int, default=7, help="repeats of the PARDISO-alone solve")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    mesh, dm, st, sets, steps, planes, _, t_mesh = sphere_compression_problem(cfg, args.size_factor, 2)
    print(f"continuum sphere: {len(mesh.tets)} tet10, {dm.n_dofs} DOFs (size_factor {args.size_factor}), "
          f"meshing {t_mesh:.1f} s")

    rows, n_solves, n_evals, first_solves, t_runs = [], 0, 0, [], []
    for _run in range(args.runs):
        clock = _Clock()
        undo = _instrument(clock)
        done = []

        def stop_after(rec, state, result):
            done.append((rec, state))
            if len(done) >= args.increments:
                raise _Stop

        t0 = time.perf_counter()
        try:
            newton.solve(sets, dm, st, steps, SolverOptions(), on_increment=stop_after)
        except _Stop:
            pass
        finally:
            undo()
        t_runs.append(time.perf_counter() - t0)
        n_solves += len(clock.solve_spans_s)
        n_evals += len(clock.evaluate_spans_s)
        first_solves.append(clock.solve_spans_s[0][1] - clock.solve_spans_s[0][0])
        rows.append(iteration_breakdown(clock))
    rows = np.concatenate(rows)
    med = np.median(rows, axis=0)
    print(f"ran the first {args.increments} increment(s) {args.runs} times: {n_solves} linear solves (Newton "
          f"iterations), {n_evals} evaluations; {min(t_runs):.1f} s per run in solve() (incl. sparsity pattern and "
          f"the first PARDISO analysis)")
    print(f"first linear solve of a run (analysis + factorisation + solve), min: {min(first_solves):.3f} s")
    print("iterations (s; the first of each run left out):   total  assembly  linear-solve  rest")
    for k, (tot, asm, lin, rest) in enumerate(rows, start=1):
        print(f"  {k:2d}                                           {tot:6.3f}  {asm:8.3f}  {lin:12.3f}  {rest:5.3f}")
    print(f"median iteration:                                 {med[0]:6.3f}  {med[1]:8.3f}  {med[2]:12.3f}  {med[3]:5.3f}"
          f"   (shares {med[1] / med[0]:.2f} / {med[2] / med[0]:.2f} / {med[3] / med[0]:.2f})")
    print(f"fastest iteration:                                {rows[:, 0].min():6.3f}")

    pattern, data, rhs = clock.last_system
    floor = pardiso_floor(pattern, data, rhs, args.repeats)
    fs = floor["factor_solve_s"]
    print(f"PARDISO alone (pypardiso, mtype -2, upper triangle nnz {floor['upper_nnz']}, factor nnz "
          f"{floor['factor_nnz']}): analysis {floor['analysis_s']:.3f} s; factorise+solve min {fs.min():.3f} s, "
          f"median {np.median(fs):.3f} s over {len(fs)} repeats (factorise {floor['factor_s']:.3f} s + "
          f"solve {floor['backsolve_s']:.3f} s); |Ax-b|/|b| {floor['relative_residual']:.1e}")
    pieces = rest_pieces(pattern, data, sets, st, args.repeats)
    print("pieces of an iteration (min of repeats, s): "
          + "; ".join(f"{name} {t:.3f}" for name, t in pieces.items()))
    print(f"linsolve call over PARDISO alone (median - median): {med[2] - np.median(fs):.3f} s per iteration")
    ratio = med[0] / np.median(fs)
    verdict = "met" if ratio <= GOAL_ITERATION_OVER_SOLVE else "NOT met"
    print(f"RESULT iteration / linear solve (medians) = {med[0]:.3f} s / {np.median(fs):.3f} s = {ratio:.2f} "
          f"(goal <= {GOAL_ITERATION_OVER_SOLVE}: {verdict}); fastest / fastest = {rows[:, 0].min() / fs.min():.2f}; "
          f"assembly alone = {med[1] / np.median(fs):.2f} x the solve")
    return 0


if __name__ == "__main__":
    sys.exit(main())
