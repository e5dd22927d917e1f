"""Where Newton's iterations go on a cell model: the elements whose law changes branch.

Runs one (model, case, variant) job of a config and, at every evaluation of the residual
(Newton iterates and line-search trials), counts the membrane quadrature points whose
tension-field state (taut, wrinkled, slack: `MembraneElementSet.outputs()["tension_state"]`)
differs from the evaluation before, and the tension-only trusses (AFs, ABs, IFs) that went
slack or taut (`TrussElementSet.outputs()["slack"]`).  A law that changes branch at many
points has a tangent that jumps there, and Newton converges only linearly until the branches
settle (`benchmarks/RESULTS.md`, section 13).

    python benchmarks/bench_newton_states.py                                  # CI hybrid sphere
    python benchmarks/bench_newton_states.py --config config/config.yaml --max-evaluations 150
    python benchmarks/bench_newton_states.py --job flat/shear/hybrid --csv states.csv

The counting wraps the solver's evaluator for this process only; the job itself is the
pipeline's (`endopipe.job.run.run_job`).
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_solver_readings import frame  # noqa: E402
from endopipe.config import load_config  # noqa: E402
from endopipe.fem import newton  # noqa: E402
from endopipe.fem.elements.membrane import MembraneElementSet  # noqa: E402
from endopipe.fem.elements.truss import TrussElementSet  # noqa: E402
from endopipe.job.run import run_job  # noqa: E402


class _StopRun(Exception):
    """--max-evaluations reached."""


class BranchCounter:
    """Counts, per evaluation, the points and elements whose branch changed since the last one."""

    def __init__(self, max_evaluations: int | None):
        self.rows: list[dict] = []
        self.previous: dict = {}
        self.max_evaluations = max_evaluations

    def record(self, element_sets, state, load) -> None:
        row = {"evaluation": len(self.rows) + 1}
        for es in element_sets:
            if isinstance(es, MembraneElementSet):
                branch = es.outputs(state, load)["tension_state"]
                row[f"{es.name}_wrinkled"] = int((branch == 1).sum())
                row[f"{es.name}_slack"] = int((branch == 2).sum())
            elif isinstance(es, TrussElementSet) and es.tension_only:
                branch = np.asarray(es.outputs(state, load)["slack"])
                row[f"{es.name}_slack"] = int(branch.sum())
            else:
                continue
            before = self.previous.get(es.name)
            row[f"{es.name}_switched"] = int((before != branch).sum()) if before is not None else 0
            self.previous[es.name] = branch
        self.rows.append(row)
        if self.max_evaluations and len(self.rows) >= self.max_evaluations:
            raise _StopRun


def counted_run(job: str, cfg: dict, work: Path, max_evaluations: int | None) -> tuple[pd.DataFrame, str]:
    """The job run with every evaluation counted; (per-evaluation table, how it ended)."""
    model, case, variant = job.split("/")
    topo, mesh = frame(model, cfg, work)
    cfg["output"]["state_series"] = False
    counter = BranchCounter(max_evaluations)
    evaluate = newton._Evaluator.evaluate

    def counting(self, state, load, with_tangent=True):
        out = evaluate(self, state, load, with_tangent)
        counter.record(self.element_sets, state, load)
        return out

    newton._Evaluator.evaluate = counting
    try:
        run_job(model, case, variant, cfg, mesh, topo, work / "run")
        ended = "the run completed"
    except _StopRun:
        ended = f"stopped after {max_evaluations} evaluations"
    finally:
        newton._Evaluator.evaluate = evaluate
    return pd.DataFrame(counter.rows).fillna(0).astype(int), ended


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default=str(ROOT / "config" / "ci.yaml"))
    ap.add_argument("--job", default="suspended/compression/hybrid", help="model/case/variant")
    ap.add_argument("--max-evaluations", type=int, default=0, help="stop after this many (0: the whole run)")
    ap.add_argument("--csv", help="write the per-evaluation counts here")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    with tempfile.TemporaryDirectory() as tmp:
        table, ended = counted_run(args.job, cfg, Path(tmp), args.max_evaluations or None)
    if args.csv:
        table.to_csv(args.csv, index=False)
    print(f"{args.job} ({Path(args.config).name}): {len(table)} evaluations, {ended}")
    for column in [c for c in table.columns if c.endswith("_switched")]:
        name = column[: -len("_switched")]
        switched = table[column].iloc[1:]
        states = [c for c in table.columns if c.startswith(name + "_") and c != column]
        held = ", ".join(f"{c[len(name) + 1:]} {table[c].min()}-{table[c].max()}" for c in states)
        print(f"  {name:10s} switched at {int((switched > 0).sum()):5d} of {len(switched)} evaluations; "
              f"per evaluation median {switched.median():.0f}, 90th percentile {switched.quantile(0.9):.0f}, "
              f"max {switched.max()}; {held}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
