"""Benchmark: what the periodic cell costs against the isolated cell, and how its constraints
are best solved.

1. Jobs (`endopipe.job.run.run_job`, as the workflow runs them, no state series), each in a
   subprocess on one core: the isolated flat cell (`flat/wall_shear`, `flat/biaxial`) and the
   periodic cell (`monolayer/shear`, `monolayer/biaxial`, geometry.monolayer.boundary periodic)
   at the same size factor.  Prints DOFs, wall time, Newton iterations, factorisations, peak
   memory, and the periodic cell's wall time over the isolated cell's.
2. `--linear`: one tangent of the periodic cell (hybrid, after the first prestress iterate's
   assembly), solved with the constraints eliminated (the reduced matrix on the aliased
   pattern, `endopipe.fem.periodic`) and with Lagrange multipliers (the saddle-point system
   [K C^T; C 0]), by the same direct solver (PARDISO, through pypardiso).  Prints both
   systems' sizes, the factorise-and-solve time of each (best of 3) and the largest difference
   of the two solutions.

    python benchmarks/bench_periodic.py [--size-factor 1] [--variant hybrid] [--linear]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
JOBS = (("flat", "wall_shear"), ("monolayer", "shear"), ("flat", "biaxial"), ("monolayer", "biaxial"))


def _config(size_factor: float):
    from endopipe.config import load_config

    return load_config(ROOT / "config" / "config.yaml", {
        "models": ["flat", "monolayer"], "mesh.size_factor": size_factor, "mesh.monolayer_size_factor": size_factor,
        "geometry.monolayer.boundary": "periodic", "cases.flat.wall_shear.enabled": True,
        "output.state_series": False})


def _frame(cfg, model: str, tmp: Path):
    if model == "monolayer":
        from endopipe.frame.monolayer_frame import write_monolayer_mesh, write_monolayer_topology

        write_monolayer_topology(cfg, tmp / "t.json")
        write_monolayer_mesh(cfg, tmp / "t.json", tmp / "m.vtu", tmp / "m.npz", tmp / "q.json")
    else:
        from endopipe.frame.mesh import write_mesh
        from endopipe.frame.topology import write_topology

        write_topology(model, cfg, tmp / "t.json")
        write_mesh(model, cfg, tmp / "t.json", tmp / "m.vtu", tmp / "m.npz", tmp / "q.json")


def job_worker(model: str, case: str, variant: str, size_factor: float) -> dict:
    from endopipe.job.run import run_job

    cfg = _config(size_factor)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        _frame(cfg, model, tmp)
        t0 = time.perf_counter()
        summary = run_job(model, case, variant, cfg, tmp / "m.npz", tmp / "t.json", tmp / "run")
        wall = time.perf_counter() - t0
        status = json.loads((tmp / "run" / "status.json").read_text())
    cost = status["cost"]
    return {"run": f"{model}/{case}/{variant}", "dofs": summary["n_dofs"], "wall_s": wall,
            "newton_iterations": cost["newton_iterations"], "increments": cost["increments"],
            "factorisations": cost["factorisations"], "status": status["status"]}


def linear_worker(variant: str, size_factor: float) -> dict:
    import numpy as np
    import pypardiso
    import scipy.sparse as sp

    from endopipe.fem.newton import _Evaluator
    from endopipe.job.model import build_cell_model, load_mesh, load_topology

    cfg = _config(size_factor)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        _frame(cfg, "monolayer", tmp)
        mesh, topo = load_mesh(tmp / "m.npz"), load_topology(tmp / "t.json")
    model = build_cell_model("monolayer", cfg, mesh, topo, variant)
    pc, dm = model.constraints, model.dofmap
    load = {"prestrain_scale": 1.0}
    n = dm.n_dofs
    held = dm.translation_dofs(model.without_periodic_slaves(model.face_nodes("bottom"))).ravel()
    rng = np.random.default_rng(0)
    f = rng.standard_normal(n)

    def best_of_3(build_and_solve):
        times, x = [], None
        for _ in range(3):
            t0 = time.perf_counter()
            x = build_and_solve()
            times.append(time.perf_counter() - t0)
        return min(times), x

    # eliminated: the aliased pattern, slave rows and the supports as identity rows
    reduced = _Evaluator(model.element_sets, dm, pc)
    _, _, data = reduced.evaluate(model.state0, load)
    mask = pc.slave_mask(n)
    mask[held] = True
    diag = float(np.abs(data[reduced.pattern.diagonal_position]).mean())
    a_red = reduced.pattern.matrix(reduced.pattern.dirichlet_data(data, mask, diag)).tocsr()
    alias = pc.alias(n)
    f_red = np.bincount(alias, weights=f, minlength=n)
    f_red[mask] = 0.0

    def eliminated():
        pypardiso.ps.remove_stored_factorization()
        x = pypardiso.spsolve(a_red, f_red)
        return pc.expand(x)

    t_red, x_red = best_of_3(eliminated)
    # multipliers: the full tangent and one row u_s - u_m = 0 per slave translation
    full = _Evaluator(model.element_sets, dm)
    _, _, data_full = full.evaluate(model.state0, load)
    held_mask = np.zeros(n, bool)
    held_mask[held] = True
    k_full = full.pattern.matrix(full.pattern.dirichlet_data(data_full, held_mask, diag))
    m = pc.slave_dofs.size
    c = sp.csr_matrix((np.r_[np.ones(m), -np.ones(m)], (np.r_[np.arange(m), np.arange(m)],
                                                          np.r_[pc.slave_dofs, pc.master_dofs])), shape=(m, n))
    kkt = sp.bmat([[k_full, c.T], [c, None]], format="csr")
    f_full = np.where(held_mask, 0.0, f)
    f_kkt = np.r_[f_full, np.zeros(m)]

    def multipliers():
        pypardiso.ps.remove_stored_factorization()
        return pypardiso.spsolve(kkt, f_kkt)[:n]

    t_kkt, x_kkt = best_of_3(multipliers)
    return {"variant": variant, "size_factor": size_factor, "dofs": n, "slave_dofs": m,
            "eliminated_unknowns": n - m, "eliminated_nnz": int(a_red.nnz), "eliminated_s": t_red,
            "multiplier_unknowns": n + m, "multiplier_nnz": int(kkt.nnz), "multiplier_s": t_kkt,
            "max_difference_um": float(np.abs(x_red - x_kkt).max()), "max_u_um": float(np.abs(x_red).max())}


def _child(args_list: list, threads: int = 1) -> dict:
    env = dict(os.environ)
    for key in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env[key] = str(threads)
    proc = subprocess.Popen([sys.executable, __file__, *args_list], stdout=subprocess.PIPE, env=env, text=True)
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    if status != 0:
        return {"failed": out[-500:]}
    row = json.loads(out.strip().splitlines()[-1])
    row["peak_rss_mb"] = usage.ru_maxrss / 1024
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--job", nargs=4, help=argparse.SUPPRESS)
    p.add_argument("--linear-worker", nargs=2, help=argparse.SUPPRESS)
    p.add_argument("--size-factor", type=float, default=1.0)
    p.add_argument("--variant", default="hybrid")
    p.add_argument("--linear", action="store_true", help="the constraint solve: elimination against multipliers")
    p.add_argument("--json", help="also write the rows to this JSON file")
    args = p.parse_args(argv)
    if args.job:
        model, case, variant, sf = args.job
        print(json.dumps(job_worker(model, case, variant, float(sf))), flush=True)
        return 0
    if args.linear_worker:
        print(json.dumps(linear_worker(args.linear_worker[0], float(args.linear_worker[1]))), flush=True)
        return 0
    rows = []
    if args.linear:
        r = _child(["--linear-worker", args.variant, str(args.size_factor)])
        rows.append(r)
        print(json.dumps(r, indent=1))
    else:
        print(f"size factor {args.size_factor:g}, variant {args.variant}, one thread")
        print(f"{'run':<30} {'DOFs':>7} {'wall s':>8} {'iter':>5} {'fact':>5} {'peak MB':>8}")
        for model, case in JOBS:
            r = _child(["--job", model, case, args.variant, str(args.size_factor)])
            rows.append(r)
            if "failed" in r:
                print(f"{model}/{case}: failed: {r['failed']}")
                continue
            print(f"{r['run']:<30} {r['dofs']:>7} {r['wall_s']:>8.1f} {r['newton_iterations']:>5} "
                  f"{r['factorisations']:>5} {r['peak_rss_mb']:>8.0f}", flush=True)
        ok = {r["run"].rsplit("/", 1)[0]: r for r in rows if "wall_s" in r}
        for case, single in (("shear", "flat/wall_shear"), ("biaxial", "flat/biaxial")):
            if f"monolayer/{case}" in ok and single in ok:
                print(f"periodic cell / isolated cell, {case}: "
                      f"{ok[f'monolayer/{case}']['wall_s'] / ok[single]['wall_s']:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
