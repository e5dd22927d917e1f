"""Record a finished monolayer overlay run in docs/monolayer_run/: the figures the README and
docs/monolayer.md quote (tests/test_monolayer_run.py checks them against it).

Given the overlay's results tree (results/monolayer) and the run's wall time, copies the
monolayer rows of summary.csv and validation.csv, run_status.csv, each study's
study_summary.csv and the report's monolayer pictures (report/figures/monolayer_*.png), and
writes run.json: the command, the commit, the wall time, the runs (main and study, in all and
failed) and every solve's wall time.

    python benchmarks/record_monolayer_run.py --tree results/monolayer \
        --command "snakemake -j2 --configfile config/monolayer.yaml" --wall-time-s 3600 --run-commit <sha>
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "monolayer_run"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tree", type=Path, required=True, help="the overlay's results_root")
    ap.add_argument("--command", required=True, help="the command that ran it")
    ap.add_argument("--wall-time-s", type=float, required=True, help="the whole run's wall time (s)")
    ap.add_argument("--run-commit", default="", help="the commit the run's solves ran (default: HEAD)")
    args = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    summary = pd.read_csv(args.tree / "summary.csv")
    summary.to_csv(OUT / "summary.csv", index=False)
    validation = pd.read_csv(args.tree / "validation.csv", keep_default_na=False)
    validation[validation["id"].str.startswith("monolayer_")].to_csv(OUT / "validation.csv", index=False)
    for picture in sorted((args.tree / "report" / "figures").glob("monolayer_*.png")):
        shutil.copyfile(picture, OUT / picture.name)
    status = [pd.read_csv(args.tree / "run_status.csv").assign(tree="main")]
    for study in sorted((args.tree / "studies").glob("*/study_summary.csv")):
        name = study.parent.name
        pd.read_csv(study).to_csv(OUT / f"study_{name}.csv", index=False)
        for point in sorted(study.parent.glob("*/run_status.csv")):
            status.append(pd.read_csv(point).assign(tree=f"{name}/{point.parent.name}"))
    runs = pd.concat(status, ignore_index=True)
    runs.to_csv(OUT / "run_status.csv", index=False)
    commit = args.run_commit or subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                                               text=True).stdout.strip()
    converged = runs["status"] == "converged"
    main_runs = runs["tree"] == "main"
    record = {"command": args.command, "commit": commit, "wall_time_s": args.wall_time_s,
              "main_runs": int(main_runs.sum()), "main_runs_failed": int((main_runs & ~converged).sum()),
              "study_runs": int((~main_runs).sum()), "study_runs_failed": int((~main_runs & ~converged).sum()),
              "solve_seconds": float(runs["wall_time_s"].sum()),
              "longest_solve_s": float(runs["wall_time_s"].max()),
              "longest_solve": str(runs.loc[runs["wall_time_s"].idxmax(), ["tree", "model", "case", "variant"]]
                                   .astype(str).str.cat(sep=" "))}
    (OUT / "run.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
