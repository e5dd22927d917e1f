"""Benchmark: what a monolayer solve costs against its cells and its mesh density.

For each (rings, size factor) a subprocess meshes the monolayer (the free patch) (`mesh.monolayer_size_factor`),
then runs one whole job, `monolayer/<case>/<variant>` (default shear, hybrid), as the workflow
does (`endopipe.job.run.run_job`, no state series).  It prints the DOFs, the mesh time, the
job's wall time, Newton iterations, increments, factorisations, the linear-solve time per
factorisation and the peak memory (max RSS of that child, from `os.wait4`).  One core by default
(MKL/OpenBLAS/OpenMP threads 1: the issue's "one solve under 30 minutes on one core"); `--threads
2` for the pipeline's two.  A size whose job runs past `--timeout-min` is stopped and reported
as such.  The growth exponent p of wall ~ DOFs^p is fitted over the sizes that finished, and
used to extrapolate to the paper's density (size factor 1) for the cells given.

    python benchmarks/bench_monolayer.py [--rings 1 2] [--size-factors 3 2 1.5] [--case shear]
        [--variant hybrid] [--threads 1] [--timeout-min 60] [--json OUT]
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


def worker(rings: int, size_factor: float, case: str, variant: str) -> dict:
    from endopipe.config import load_config
    from endopipe.frame.monolayer_frame import write_monolayer_mesh, write_monolayer_topology
    from endopipe.job.run import run_job

    cfg = load_config(ROOT / "config" / "config.yaml", {
        "models": ["monolayer"], "geometry.monolayer.boundary": "free_patch", "geometry.monolayer.rings": rings,
        "mesh.monolayer_size_factor": size_factor,
        "output.state_series": False})
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        write_monolayer_topology(cfg, tmp / "t.json")
        quality = write_monolayer_mesh(cfg, tmp / "t.json", tmp / "m.vtu", tmp / "m.npz", tmp / "q.json")
        mesh_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        summary = run_job("monolayer", case, variant, cfg, tmp / "m.npz", tmp / "t.json", tmp / "run")
        wall = time.perf_counter() - t0
        status = json.loads((tmp / "run" / "status.json").read_text())
    cost = status["cost"]
    return {"rings": rings, "cells": quality["monolayer"]["cells"], "size_factor": size_factor,
            "nodes": quality["monolayer"]["nodes"], "dofs": summary["n_dofs"], "mesh_s": mesh_s, "wall_s": wall,
            "newton_iterations": cost["newton_iterations"], "increments": cost["increments"],
            "factorisations": cost["factorisations"],
            "linear_solve_s_per_factorisation": cost["linear_solve_s"] / max(1, cost["factorisations"]),
            "assembly_s": cost["assembly_s"], "linear_solve_s": cost["linear_solve_s"]}


def run_size(rings, size_factor, args) -> dict:
    env = dict(os.environ)
    for key in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env[key] = str(args.threads)
    cmd = [sys.executable, __file__, "--worker", str(rings), str(size_factor), args.case, args.variant]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, env=env, text=True)
    t0 = time.time()
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.time() - t0 > 60 * args.timeout_min:
            proc.kill()
            _, status, usage = os.wait4(proc.pid, 0)
            return {"rings": rings, "size_factor": size_factor, "stopped_after_min": args.timeout_min,
                    "peak_rss_mb": usage.ru_maxrss / 1024}
        time.sleep(1.0)
    out = proc.stdout.read()
    if status != 0:
        return {"rings": rings, "size_factor": size_factor, "failed": out[-500:], "peak_rss_mb": usage.ru_maxrss / 1024}
    row = json.loads(out.strip().splitlines()[-1])
    row["peak_rss_mb"] = usage.ru_maxrss / 1024
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--worker", nargs=4, help=argparse.SUPPRESS)
    p.add_argument("--rings", type=int, nargs="+", default=[1, 2])
    p.add_argument("--size-factors", type=float, nargs="+", default=[3.0, 2.0, 1.5])
    p.add_argument("--case", default="shear")
    p.add_argument("--variant", default="hybrid")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--timeout-min", type=float, default=60.0)
    p.add_argument("--json", help="also write the rows to this JSON file")
    args = p.parse_args(argv)
    if args.worker:
        rings, sf, case, variant = args.worker
        print(json.dumps(worker(int(rings), float(sf), case, variant)), flush=True)
        return 0
    import numpy as np

    rows = []
    print(f"monolayer/{args.case}/{args.variant}, {args.threads} thread(s)")
    print(f"{'cells':>5} {'sf':>4} {'DOFs':>8} {'mesh s':>7} {'wall s':>8} {'iter':>5} {'incr':>5} "
          f"{'fact':>5} {'s/fact':>7} {'peak MB':>8}")
    for rings in args.rings:
        for sf in args.size_factors:
            r = run_size(rings, sf, args)
            rows.append(r)
            if "wall_s" in r:
                print(f"{r['cells']:>5} {sf:>4g} {r['dofs']:>8} {r['mesh_s']:>7.1f} {r['wall_s']:>8.1f} "
                      f"{r['newton_iterations']:>5} {r['increments']:>5} {r['factorisations']:>5} "
                      f"{r['linear_solve_s_per_factorisation']:>7.2f} {r['peak_rss_mb']:>8.0f}", flush=True)
            else:
                print(f"rings {rings} sf {sf:g}: " + (f"stopped after {r['stopped_after_min']:g} min"
                      if "stopped_after_min" in r else f"failed: {r['failed']}"), flush=True)
    for rings in args.rings:
        done = [r for r in rows if r["rings"] == rings and "wall_s" in r]
        if len(done) >= 2:
            dofs = np.array([r["dofs"] for r in done], float)
            wall = np.array([r["wall_s"] for r in done], float)
            sfs = np.array([r["size_factor"] for r in done], float)
            p_wall = np.polyfit(np.log(dofs), np.log(wall), 1)[0]
            p_dofs = np.polyfit(np.log(sfs), np.log(dofs), 1)[0]
            dofs_paper = float(np.exp(np.polyval(np.polyfit(np.log(sfs), np.log(dofs), 1), 0.0)))
            wall_paper = float(np.exp(np.polyval(np.polyfit(np.log(dofs), np.log(wall), 1), np.log(dofs_paper))))
            print(f"{done[0]['cells']} cells: DOFs ~ size_factor^{p_dofs:.2f}, wall ~ DOFs^{p_wall:.2f}; "
                  f"at the paper's density (size factor 1): ~{dofs_paper:,.0f} DOFs, ~{wall_paper / 60:.0f} min "
                  "(extrapolated)")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
