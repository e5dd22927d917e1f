"""Record a finished sensitivity overlay run in docs/sensitivity_run/<study>/: the figures the
README and docs/sensitivity.md quote (tests/test_sensitivity_run.py checks them against it).

Given the results tree of the overlay (e.g. results/sensitivity), the study and the run's wall
time, copies the study's sensitivity_indices.csv, sensitivity_ranges.csv and
sensitivity_samples.csv and writes run.json: the command, the commit, the wall time, the
sample runs (in all, failed, by step) and their solve seconds.

    python benchmarks/record_sensitivity_run.py --tree results/sensitivity --study morris_screening \
        --command "snakemake -j2 --configfile config/sensitivity.yaml" --wall-time-s 4085 --run-commit <sha>
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
TABLES = ("sensitivity_indices.csv", "sensitivity_ranges.csv", "sensitivity_samples.csv")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tree", type=Path, required=True, help="the overlay's results_root")
    ap.add_argument("--study", required=True)
    ap.add_argument("--command", required=True, help="the command that ran it")
    ap.add_argument("--wall-time-s", type=float, required=True, help="the whole run's wall time (s)")
    ap.add_argument("--run-commit", default="", help="the commit the run's solves ran (default: HEAD)")
    args = ap.parse_args(argv)
    study = args.tree / "studies" / args.study
    out = ROOT / "docs" / "sensitivity_run" / args.study
    out.mkdir(parents=True, exist_ok=True)
    for name in TABLES:
        shutil.copyfile(study / name, out / name)
    status = pd.concat([pd.read_csv(f).assign(point=f.parent.name)
                        for f in sorted(study.glob("sample_*/run_status.csv"))], ignore_index=True)
    failed = status[status["status"] != "converged"]
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    record = {"commit": commit, "run_commit": args.run_commit or commit, "command": args.command, "wall_time_s": args.wall_time_s,
              "sample_runs": len(status), "sample_runs_failed": len(failed),
              "sample_runs_failed_by_step": {k: int(v) for k, v in failed.groupby("step").size().items()},
              "sample_solve_time_s": round(float(status["wall_time_s"].sum()), 1),
              "sample_solve_time_mean_s": round(float(status["wall_time_s"].mean()), 2),
              "check": (args.tree / "check.txt").read_text().splitlines()[0]}
    (out / "run.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
