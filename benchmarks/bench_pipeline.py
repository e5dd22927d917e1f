"""Benchmark: wall time of the whole workflow, `snakemake -j2`, from a clean copy of this tree.

Copies the files git tracks in this tree (with uncommitted edits, so the workflow matches the
package that runs it) into an empty scratch folder, runs `snakemake -j{jobs} [target]` there on
the chosen config and prints:

- the wall time of the whole run (the figure with a goal: the default config in <= 15 min);
- how it splits: the frame (topology and mesh jobs), the solves, the rest (tables, studies'
  collection, validation, report), from Snakemake's time-stamped log;
- every solve's wall time and Newton iterations (the `run_status.csv` of the main tree and of
  every study point), their sum, and the parallel efficiency sum / (jobs x solve span);
- the peak resident memory of the largest job.

The machine may be shared: the 1-minute load average is sampled every 30 s and its range printed.

    python benchmarks/bench_pipeline.py                    # config/ci.yaml (minutes)
    python benchmarks/bench_pipeline.py --config default   # config/config.yaml (hours on 2 cores)
    python benchmarks/bench_pipeline.py --target collect_frame   # topology and meshes only (seconds)
"""
from __future__ import annotations

import argparse
import csv
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from datetime import datetime
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CONFIGS = {"ci": ["--configfile", "config/ci.yaml"], "default": []}
GOAL_DEFAULT_MIN = 15.0
# Snakemake's time stamp line, then "rule NAME:" or "localrule NAME:" / "Finished jobid: N"
_STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]")
_RULE = re.compile(r"^(?:local)?rule (\w+):")
_JOBID = re.compile(r"^\s+jobid: (\d+)")
_FINISHED = re.compile(r"^Finished job(?:id)?:? (\d+)")


def copy_tracked_tree(dest: Path) -> None:
    """Copy the files git tracks (as they are in the working tree) to `dest`."""
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, check=True, capture_output=True).stdout
    for name in filter(None, listed.decode().split("\0")):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def job_spans(log_text: str) -> dict:
    """rule -> list of (start, end) datetimes of its jobs, from Snakemake's log."""
    stamp, started, spans = None, {}, {}
    pending_rule = None
    for line in log_text.splitlines():
        m = _STAMP.match(line)
        if m:
            stamp = datetime.strptime(m.group(1).replace("  ", " "), "%a %b %d %H:%M:%S %Y")
            continue
        m = _RULE.match(line)
        if m:
            pending_rule = (m.group(1), stamp)
            continue
        m = _JOBID.match(line)
        if m and pending_rule is not None:
            started[m.group(1)] = pending_rule
            pending_rule = None
            continue
        m = _FINISHED.match(line)
        if m and m.group(1) in started:
            rule, t0 = started.pop(m.group(1))
            spans.setdefault(rule, []).append((t0, stamp))
    return spans


def union_seconds(spans) -> float:
    """Length of the union of time intervals (s)."""
    total, end = 0.0, None
    for a, b in sorted(spans):
        if end is None or a > end:
            total += (b - a).total_seconds()
            end = b
        elif b > end:
            total += (b - end).total_seconds()
            end = b
    return total


def run_rows(workdir: Path) -> list[dict]:
    rows = []
    for status_csv in sorted(workdir.glob("results/**/run_status.csv")):
        tree = status_csv.parent.relative_to(workdir)
        with open(status_csv) as fh:
            for row in csv.DictReader(fh):
                row["tree"] = str(tree)
                rows.append(row)
    return rows


def sample_load(samples: list, stop: threading.Event) -> None:
    while not stop.wait(30.0):
        samples.append(os.getloadavg()[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", choices=sorted(CONFIGS), default="ci", help="ci: config/ci.yaml; default: config/config.yaml")
    ap.add_argument("--jobs", type=int, default=2, help="snakemake -j (default 2)")
    ap.add_argument("--target", default=None, help="snakemake target (default: the workflow's default, everything)")
    ap.add_argument("--workdir", type=Path, default=None, help="scratch folder (default: a new temporary one)")
    ap.add_argument("--keep", action="store_true", help="keep the scratch folder and its results")
    args = ap.parse_args(argv)

    if shutil.which("endopipe") is None:
        print("error: the `endopipe` command is not on PATH; install this tree first: pip install -e .", file=sys.stderr)
        return 2
    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="endopipe-pipeline-"))
    if args.workdir is not None:
        if workdir.exists() and any(workdir.iterdir()):
            print(f"error: --workdir {workdir} is not empty; give an empty or new folder", file=sys.stderr)
            return 2
        workdir.mkdir(parents=True, exist_ok=True)
    copy_tracked_tree(workdir)
    # the target before --configfile, which takes every argument after it
    cmd = [sys.executable, "-m", "snakemake", f"-j{args.jobs}", *([args.target] if args.target else []),
           *CONFIGS[args.config]]
    print(f"workdir: {workdir}")
    print(f"command: {' '.join(cmd[1:])}   (config: {args.config})", flush=True)
    env = dict(os.environ)
    load, stop = [os.getloadavg()[0]], threading.Event()
    sampler = threading.Thread(target=sample_load, args=(load, stop), daemon=True)
    sampler.start()
    t0 = time.perf_counter()
    with open(workdir / "snakemake.log", "w") as log:
        proc = subprocess.run(cmd, cwd=workdir, env=env, stdout=log, stderr=subprocess.STDOUT)
    wall_s = time.perf_counter() - t0
    stop.set()
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    log_text = (workdir / "snakemake.log").read_text()
    if proc.returncode != 0:
        print(log_text[-3000:])
        print(f"snakemake exited with {proc.returncode} after {wall_s:.0f} s (log: {workdir / 'snakemake.log'})")

    spans = job_spans(log_text)
    frame = [s for r in ("topology", "mesh", "collect_frame") for s in spans.get(r, [])]
    solves = spans.get("solve", [])
    rest = [s for r, ss in spans.items() if r not in ("topology", "mesh", "collect_frame", "solve") for s in ss]
    print(f"\njobs: {sum(len(v) for v in spans.values())} "
          + ", ".join(f"{r} {len(v)}" for r, v in sorted(spans.items())))
    print(f"time with a job of the kind running (s): frame {union_seconds(frame):.0f}, "
          f"solves {union_seconds(solves):.0f}, tables/studies/report {union_seconds(rest):.0f}")

    rows = run_rows(workdir)
    if rows:
        times = [float(r["wall_time_s"] or 0.0) for r in rows]
        span = union_seconds(solves) or wall_s
        print(f"\nsolves: {len(rows)} ({sum(r['status'] == 'converged' for r in rows)} converged), "
              f"sum of solve wall times {sum(times):.0f} s; parallel efficiency "
              f"{sum(times) / (args.jobs * span):.2f} (sum / ({args.jobs} jobs x {span:.0f} s of solving))")
        print(f"{'tree':40s} {'run':34s} {'status':9s} {'s':>7s} {'iters':>6s} {'DOFs':>7s}")
        for r, t in sorted(zip(rows, times), key=lambda p: -p[1]):
            print(f"{r['tree']:40s} {r['model'] + '/' + r['case'] + '/' + r['variant']:34s} {r['status']:9s} "
                  f"{t:7.0f} {r['newton_iterations']:>6s} {r['n_dofs']:>7s}")
    print(f"\nload average (1 min) during the run: {min(load):.1f} to {max(load):.1f} over {len(load)} samples")
    goal = f"goal <= {GOAL_DEFAULT_MIN:g} min" if args.config == "default" and not args.target else "no goal"
    status = "" if proc.returncode == 0 else f" (FAILED, exit code {proc.returncode})"
    print(f"RESULT pipeline {args.config}{' ' + args.target if args.target else ''}: wall {wall_s / 60:.1f} min "
          f"on -j{args.jobs}{status} ({goal}); {len(rows)} solves, peak job memory {peak_mb:.0f} MB")
    if not args.keep and args.workdir is None:
        shutil.rmtree(workdir, ignore_errors=True)
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main())
