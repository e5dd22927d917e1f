"""Solver settings on the cell models: iterations, wall time and results, side by side.

Runs the chosen (model, case, variant) jobs of a config (default: the CI config's meshes) once
per value of one `solver` key (default: `contact_releases_per_increment`, 0 and 1), one after the other
in this process, and prints per job the increments, Newton iterations (and per increment),
active-set passes, contact-set changes inside Newton, cut-backs, wall time and, against the
first value, the largest relative difference of the main step's force curve, of the summary
quantities and of those the paper gives a number for (and which quantity), and the plates'
final pulling force.  The frames (topology and
mesh) are built once per model.

    python benchmarks/bench_solver_readings.py                      # CI config, 6 jobs
    python benchmarks/bench_solver_readings.py --key contact_pass_rtol --values 1e-6 1e-3
    python benchmarks/bench_solver_readings.py --key contact_update --values passes in_newton
    python benchmarks/bench_solver_readings.py --set contact_pass_rtol=1e-3   # releases 0, 1 with loose passes
    python benchmarks/bench_solver_readings.py --config config/config.yaml --jobs suspended/compression/hybrid
    python benchmarks/bench_solver_readings.py --key linear_solver --values pardiso pardiso-single --concurrent
    python benchmarks/bench_solver_readings.py --key settings --values - easy_iterations=6,correction_estimate=true

With `--concurrent` the values of a job run at the same time, one process each (one per core
for two values), so that their wall times see the same load of a shared machine.

RESULT lines: iterations per increment of each value (goal: at most 3 on average).
"""
from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import sys
import tempfile
import time
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from endopipe.config import load_config  # noqa: E402
from endopipe.frame.mesh import write_mesh  # noqa: E402
from endopipe.frame.topology import write_topology  # noqa: E402
from endopipe.fem.newton import SolverError  # noqa: E402
from endopipe.job.run import run_job  # noqa: E402
from endopipe.job.cases import main_load_steps  # noqa: E402

JOBS = ("suspended/compression/hybrid", "suspended/compression/no_CSK", "suspended/tension/hybrid",
        "adherent/compression/hybrid", "flat/compression/hybrid", "flat/shear/hybrid")


def frame(model: str, cfg: dict, work: Path) -> tuple[Path, Path]:
    topo = work / "topology" / f"{model}.json"
    mesh = work / "meshes" / f"{model}.npz"
    if not topo.exists():
        topo.parent.mkdir(parents=True, exist_ok=True)
        write_topology(model, cfg, topo)
        write_mesh(model, cfg, topo, work / "meshes" / f"{model}.vtu", mesh, work / "meshes" / f"{model}_quality.json")
    return topo, mesh


def run(job: str, cfg: dict, work: Path, key: str, value) -> dict:
    model, case, variant = job.split("/")
    topo, mesh = frame(model, cfg, work)
    cfg = json.loads(json.dumps(cfg))
    cfg["solver"].update(dict(_settings(value)) if key == SETTINGS else {key: value})
    cfg["output"]["state_series"] = False
    out = work / "runs" / f"{key}={value}" / job
    t0 = time.perf_counter()
    try:
        summary = run_job(model, case, variant, cfg, mesh, topo, out)
    except SolverError as exc:
        return {"failed": str(exc).split(". Partial curve")[0], "wall_s": time.perf_counter() - t0}
    wall = time.perf_counter() - t0
    status = json.loads((out / "status.json").read_text())
    curve = pd.read_csv(out / "curve.csv")
    return {"wall_s": wall, "cost": status["cost"], "iterations": status["newton_iterations"],
            "quantities": {k: v["value"] for k, v in summary["quantities"].items()
                           if isinstance(v["value"], float)},
            "curve": curve}


SETTINGS = "settings"  # --key settings: each value is a set of solver keys, KEY=VALUE,KEY=VALUE ("-": none)


def _settings(text: str) -> list[tuple[str, object]]:
    """[(key, value)] of a --key settings value, "easy_iterations=6,correction_estimate=true"."""
    return [] if text == "-" else [(k, _value(v)) for k, _, v in (part.partition("=") for part in text.split(","))]


def _value(text: str):
    """A command-line value read as YAML, with YAML 1.2 numbers ("1e-6" is a float)."""
    value = yaml.safe_load(text)
    try:
        return float(value) if isinstance(value, str) else value
    except ValueError:
        return value


def curve_difference(a: pd.DataFrame, b: pd.DataFrame) -> float:
    """Largest |f_b - f_a| / max |f_a| of the main step's force at a's load fractions (b interpolated)."""
    a = a[np.isfinite(a["force_pN"])]
    b = b[np.isfinite(b["force_pN"])]
    steps = [s for s in main_load_steps() if s in set(a["step"]) and s in set(b["step"])]
    worst = 0.0
    for s in steps:
        sa, sb = a[a["step"] == s], b[b["step"] == s]
        fb = np.interp(sa["load_fraction"], sb["load_fraction"], sb["force_pN"])
        scale = max(np.abs(sa["force_pN"]).max(), 1e-9)
        worst = max(worst, float(np.abs(fb - sa["force_pN"]).max() / scale))
    return worst


# cost, ~ the increment size, or (the plates' pulling force, printed in pN) an error of the contact
SKIP = ("newton_iterations", "increments", "stabilization_force_max_pN", "plate_pulling_force_pN")
# the paper's numbers of each (model, case): the quantities the reproduction check compares
PAPER_QUANTITIES = pd.read_csv(ROOT / "src" / "endopipe" / "data" / "paper_targets.csv").groupby(
    ["model", "case"])["quantity"].apply(set).to_dict()


def largest_difference(ref: dict, quantities: dict, names) -> tuple[float, str]:
    """Largest |q - q_ref| / |q_ref| over the quantities `names` both runs have, and its name."""
    return max(((abs(v - ref[k]) / max(abs(ref[k]), 1e-9), k) for k, v in quantities.items()
                if k in ref and k in names and np.isfinite(v) and np.isfinite(ref[k])), default=(0.0, "-"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default=str(ROOT / "config" / "ci.yaml"))
    ap.add_argument("--jobs", nargs="+", default=list(JOBS), help="model/case/variant")
    ap.add_argument("--key", default="contact_releases_per_increment", help="a key of the solver section")
    ap.add_argument("--values", nargs="+", default=["0", "1"], help="read as YAML")
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                    help="solver keys fixed for every run, e.g. contact_pass_rtol=1e-3")
    ap.add_argument("--concurrent", action="store_true",
                    help="run the values of a job at the same time, one process each")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    keys = [text.partition("=")[0] for text in args.set]
    if args.key == SETTINGS:
        keys += [k for text in args.values for k, _ in _settings(text)]
    else:
        keys.append(args.key)
    for key in keys:
        if key not in cfg["solver"]:
            ap.error(f"{key!r} is not a key of the config's solver section; choose one of "
                     f"{', '.join(sorted(cfg['solver']))}")
    for text in args.set:
        key, _, value = text.partition("=")
        cfg["solver"][key] = _value(value)
    values = list(args.values) if args.key == SETTINGS else [_value(v) for v in args.values]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        totals = {v: [0, 0, 0] for v in values}  # iterations, increments, failed jobs
        for job in args.jobs:
            frame(job.split("/")[0], cfg, work)  # built once, before any process reads it
            if args.concurrent:
                with concurrent.futures.ProcessPoolExecutor(max_workers=len(values)) as pool:
                    futures = {v: pool.submit(run, job, cfg, work, args.key, v) for v in values}
                    results = {v: f.result() for v, f in futures.items()}
            else:
                results = {v: run(job, cfg, work, args.key, v) for v in values}
            for p, r in results.items():
                if "failed" in r:
                    totals[p][2] += 1
                    print(f"{job:32s} {args.key}={p!s:12s} FAILED after {r['wall_s']:.1f} s: {r['failed']}", flush=True)
            ref = results[values[0]]
            for p, r in results.items():
                if "failed" in r or "failed" in ref:
                    continue
                c = r["cost"]
                totals[p][0] += r["iterations"]
                totals[p][1] += c["increments"]
                q_diff, q_name = largest_difference(ref["quantities"], r["quantities"],
                                                    set(r["quantities"]) - set(SKIP))
                model, case, _ = job.split("/")
                p_diff, p_name = largest_difference(ref["quantities"], r["quantities"],
                                                    PAPER_QUANTITIES.get((model, case), set()) | {"reaction_force_at_max"})
                pull = r["quantities"].get("plate_pulling_force_pN")
                print(f"{job:32s} {args.key}={p!s:12s} increments {c['increments']:3d}  iterations {r['iterations']:4d} "
                      f"({r['iterations'] / c['increments']:5.2f} per increment)  passes {c['active_set_passes']:3d}  "
                      f"in-Newton changes {c.get('contact_updates_in_newton', 0):3d}  "
                      f"cut-backs {c['cutbacks']}  factorisations {c['factorisations']}  "
                      f"wall {r['wall_s']:6.1f} s (assembly {c['assembly_s']:.1f} s, "
                      f"linear solves {c['linear_solve_s']:.1f} s)  force curve vs {values[0]} "
                      f"{curve_difference(ref['curve'], r['curve']):.1e}  largest quantity difference {q_diff:.1e} "
                      f"({q_name}), of the paper's quantities {p_diff:.1e} ({p_name})"
                      + ("" if pull is None else f"  plate pulling force {pull:.1f} pN"), flush=True)
        for p, (it, inc, failed) in totals.items():
            print(f"RESULT {args.key}={p}: {it} Newton iterations in {inc} increments, {it / max(inc, 1):.2f} per "
                  "increment (goal <= 3)" + (f"; {failed} job(s) FAILED, not counted" if failed else ""))


if __name__ == "__main__":
    main()
