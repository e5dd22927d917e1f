"""Benchmark: the linear solvers on our own tangent (suspended sphere, quadratic tets, clamped base).

Assembles the neo-Hookean tangent of the continuum sphere at a compressed state (uniform
F = diag(1.1, 1.1, 0.8) imposed on every node, a typical Newton state), clamps the nodes of
the lower cap, and times each solver of `endopipe.fem.linsolve` on the same matrix and
right-hand side: first solve (analysis + factorisation + solve) and a repeated solve with new
values on the same pattern (what a Newton iteration costs), plus the solution's agreement.

    python benchmarks/bench_linear_solvers.py [--size-factor 1.0] [--skip superlu]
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

from endopipe.config import load_config  # noqa: E402
from endopipe.fem.elements.solid import SolidElementSet  # noqa: E402
from endopipe.fem.linsolve import AVAILABLE, make_linear_solver  # noqa: E402
from endopipe.frame.mesh import build_mesh  # noqa: E402
from endopipe.fem.newton import _Evaluator  # noqa: E402
from endopipe.fem.state import DofMap, State  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--size-factor", type=float, default=1.0)
    ap.add_argument("--skip", nargs="*", default=[])
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    cfg["mesh"]["size_factor"] = args.size_factor
    mesh = build_mesh("suspended", cfg, None)
    x0 = mesh.points_um
    dm = DofMap(len(x0), [])
    sets = [SolidElementSet(p, mesh.tets[mesh.tet_region == r], x0, dm.solid_element_dofs(mesh.tets[mesh.tet_region == r]),
                            cfg["materials"][p]["shear_modulus_Pa"], cfg["materials"][p]["bulk_modulus_Pa"])
            for r, p in ((1, "cytoplasm"), (2, "nucleus"))]
    st = State.initial(x0, 0)
    st.u_um[:] = x0 @ np.diag([0.1, 0.1, -0.2])
    ev = _Evaluator(sets, dm)
    t0 = time.perf_counter()
    f_int, _, data = ev.evaluate(st, {})
    t_asm = time.perf_counter() - t0
    clamped = np.zeros(dm.n_dofs, dtype=bool)
    low = x0[:, 2] < x0[:, 2].min() + 0.3
    clamped[(3 * np.flatnonzero(low)[:, None] + np.arange(3)).ravel()] = True
    diag = np.abs(data[ev.pattern.diagonal_position]).mean()
    mod = ev.pattern.dirichlet_data(data, clamped, diag)
    rhs = np.where(clamped, 0.0, -f_int)
    print(f"sphere, {len(mesh.tets)} tet10, {dm.n_dofs} DOFs ({int(clamped.sum())} clamped), nnz {ev.pattern.nnz}; "
          f"assembly {t_asm:.2f} s")
    print(f"{'solver':22s} {'first solve (s)':>16s} {'re-solve (s)':>13s} {'|Ax-b|/|b|':>11s} {'diff to ref':>11s}")
    ref = None
    for name in AVAILABLE:
        if name in args.skip:
            continue
        solver = make_linear_solver(name)
        t0 = time.perf_counter()
        x = solver.solve(ev.pattern, mod, rhs)
        t_first = time.perf_counter() - t0
        t0 = time.perf_counter()
        x = solver.solve(ev.pattern, mod * 1.0001, rhs)
        t_again = time.perf_counter() - t0
        a = ev.pattern.matrix(mod * 1.0001)
        rel = np.linalg.norm(a @ x - rhs) / np.linalg.norm(rhs)
        ref = x if ref is None else ref
        print(f"{name:22s} {t_first:16.2f} {t_again:13.2f} {rel:11.1e} {np.linalg.norm(x - ref) / np.linalg.norm(ref):11.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
