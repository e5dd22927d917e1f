"""Record a finished whole default run in docs/default_run/: the figures the README quotes.

Given the folder a clean clone ran `snakemake -j2` in, its Snakemake log and the run's start and
end (Unix seconds), writes:

- docs/default_run/validation.csv  the run's results/validation.csv (the README's table is
                                   `endopipe paper-table` of it; tests/test_readme.py checks it)
- docs/default_run/solves.csv      every solve: tree, model, case, variant, status, wall time,
                                   Newton iterations, increments, cut-backs
- docs/default_run/run.json        commit, wall time, solve time per main case and of the
                                   studies, the number of solves, the check's first line

and prints the same figures.

    python benchmarks/record_default_run.py --workdir /path/to/clone --log snakemake.log \
        --start 1797710992 --end 1797716000
"""
from __future__ import annotations

import argparse
import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from bench_pipeline import job_spans, run_rows, union_seconds  # noqa: E402

OUT = ROOT / "docs" / "default_run"
SOLVE_COLUMNS = ["tree", "model", "case", "variant", "status", "wall_time_s", "newton_iterations", "increments",
                 "cutbacks", "n_dofs"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workdir", type=Path, required=True, help="the folder the run ran in (holds results/)")
    ap.add_argument("--log", type=Path, required=True, help="Snakemake's output of the run")
    ap.add_argument("--start", type=float, required=True, help="Unix time the run started (s)")
    ap.add_argument("--end", type=float, required=True, help="Unix time the run ended (s)")
    ap.add_argument("--solve-commit", default=None,
                    help="the commit the solves ran (when the tables, validation and report were made again on a "
                         "later commit with the same fem, job and frame code); default: the workdir's HEAD")
    args = ap.parse_args(argv)
    results = args.workdir / "results"
    for name in ("validation.csv", "check.txt"):
        if not (results / name).exists():
            print(f"error: {results / name} does not exist: the run did not finish", file=sys.stderr)
            return 2
    OUT.mkdir(parents=True, exist_ok=True)
    shutil.copy2(results / "validation.csv", OUT / "validation.csv")
    rows = run_rows(args.workdir)
    with open(OUT / "solves.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=SOLVE_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for r in sorted(rows, key=lambda r: (r["tree"], r["model"], r["case"], r["variant"])):
            writer.writerow(r)
    main_rows = [r for r in rows if r["tree"] == "results"]
    per_case = {}
    for r in main_rows:
        key = f"{r['model']}/{r['case']}"
        per_case[key] = per_case.get(key, 0.0) + float(r["wall_time_s"] or 0.0)
    spans = job_spans(args.log.read_text())
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=args.workdir, capture_output=True, text=True).stdout.strip()
    record = {
        "commit": commit,
        "solve_commit": args.solve_commit or commit,
        "command": "snakemake -j2",
        "wall_time_s": round(args.end - args.start, 1),
        "solves": len(rows), "solves_converged": sum(r["status"] == "converged" for r in rows),
        "main_runs": len(main_rows),
        "solve_time_s": round(sum(float(r["wall_time_s"] or 0.0) for r in rows), 1),
        "solve_time_main_s_by_case": {k: round(v, 1) for k, v in sorted(per_case.items())},
        "solve_time_studies_s": round(sum(float(r["wall_time_s"] or 0.0) for r in rows if r["tree"] != "results"), 1),
        "time_with_a_solve_running_s": round(union_seconds(spans.get("solve", [])), 1),
        "check": (results / "check.txt").read_text().splitlines()[0],
    }
    (OUT / "run.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
