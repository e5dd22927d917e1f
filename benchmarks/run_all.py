"""Run every benchmark of endopipe, one after the other, and print all their figures.

Each benchmark runs as its own process from the repository root (single-threaded
BLAS/MKL; the continuum sphere's goal run on both MKL threads), its output streamed as it
comes; the `RESULT` lines (the figures with a goal) are repeated in a summary at the end,
with each benchmark's wall time.

    python benchmarks/run_all.py            # full: default mesh densities (about 30 min here)
    python benchmarks/run_all.py --quick    # smoke run on coarse meshes (under a minute here)
    python benchmarks/run_all.py --only felupe scaling
    python benchmarks/run_all.py --default-pipeline  # and snakemake -j2 on the default config (hours)

`pipeline` times `snakemake -j2` on config/ci.yaml from a clean copy of the tree (`--quick`:
the topology and mesh jobs only).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

GOAL_SETTINGS = ["--contact", "penalty", "--predictor", "secant", "--linear-forcing", "1e-3", "--fixed-increments", "10"]
# name -> (script, full arguments, quick arguments)
BENCHMARKS = {
    "sphere_compression": ("bench_sphere_compression.py", [], ["--size-factor", "2.5"]),
    # the goal's figure (40k DOFs in 60 s on 2 cores): the opt-in settings that meet it
    "sphere_compression_goal": ("bench_sphere_compression.py", GOAL_SETTINGS, ["--size-factor", "2.5", *GOAL_SETTINGS]),
    "linear_solvers": ("bench_linear_solvers.py", [], ["--size-factor", "2.5"]),
    "iteration_floor": ("bench_iteration_floor.py", [], ["--size-factor", "2.5"]),
    "felupe": ("bench_felupe.py", [], ["--size-factor", "2.5"]),
    "scaling": ("bench_scaling.py", [], ["--size-factors", "3", "2", "1.5"]),
    "solver_readings": ("bench_solver_readings.py", [], ["--jobs", "flat/compression/hybrid"]),
    "pipeline": ("bench_pipeline.py", ["--config", "ci"], ["--config", "ci", "--target", "collect_frame"]),
}
# benchmarks whose goal is stated on both cores (MKL threads); the others run single-threaded
TWO_THREADS = {"sphere_compression_goal"}
# the whole default workflow takes hours on two cores: only with --default-pipeline
DEFAULT_PIPELINE = ("bench_pipeline.py", ["--config", "default"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="coarse meshes only (smoke run)")
    ap.add_argument("--only", nargs="+", choices=list(BENCHMARKS), help="run these benchmarks only")
    ap.add_argument("--default-pipeline", action="store_true",
                    help="also time snakemake -j2 on the default config (hours on two cores)")
    args = ap.parse_args(argv)
    env = dict(os.environ)
    for key in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env[key] = "1"
    # the package from this tree, also when it is not installed
    env["PYTHONPATH"] = os.pathsep.join(p for p in (os.path.join(ROOT, "src"), env.get("PYTHONPATH")) if p)
    summary, failed = [], []
    plan = [(name, BENCHMARKS[name][0], BENCHMARKS[name][2] if args.quick else BENCHMARKS[name][1])
            for name in args.only or list(BENCHMARKS)]
    if args.default_pipeline:
        plan.append(("default_pipeline", *DEFAULT_PIPELINE))
    for name, script, script_args in plan:
        cmd = [sys.executable, os.path.join(HERE, script), *script_args]
        print(f"\n===== {name}: {' '.join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c for c in cmd[1:])}",
              flush=True)
        t0 = time.perf_counter()
        threads = "2" if name in TWO_THREADS else "1"
        run_env = {**env, "OMP_NUM_THREADS": threads, "MKL_NUM_THREADS": threads}
        proc = subprocess.Popen(cmd, cwd=ROOT, env=run_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        results = []
        for line in proc.stdout:
            print(line, end="", flush=True)
            if line.startswith("RESULT"):
                results.append(line.rstrip())
        proc.wait()
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            failed.append(name)
        summary.append((name, wall, proc.returncode, results))
    print("\n===== summary" + (" (quick: coarse meshes, not the reference figures)" if args.quick else ""))
    for name, wall, code, results in summary:
        print(f"{name}: {wall:.0f} s{'' if code == 0 else f', FAILED (exit code {code})'}")
        for line in results:
            print(f"  {line}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
