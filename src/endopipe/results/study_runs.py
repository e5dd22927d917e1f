"""The study runs, counted apart from the main runs: every study tree's run_status.csv, each run
named with the study points that read it, and each failure marked expected or not.

An expected failure is a study run documented to fail (docs/limitations.md) and listed, with
its reason, in `validation.expected_failures` (the one place that list lives):

    expected_failures:
      readings_tension/mt_single_beam:
        runs: [suspended/tension/hybrid]
        reason: inverted element in the prestress (docs/limitations.md)

A failure not listed there fails the final check, as a failed main run does; a listed run that
converged is reported as such (the list is then stale), without failing it.  A failed run of a
sensitivity study's sample is expected by construction (`SAMPLE_FAILURE_REASON`).
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from endopipe.config.studies import expand_studies, tree_jobs

#: why a failed run of a sensitivity sample does not fail the check: where in the sampled space a
#: run fails is one of the study's results, counted in its tables (endopipe.results.sensitivity)
SAMPLE_FAILURE_REASON = ("a sample of a sensitivity study: its failure is a result of the sampled space, "
                         "counted in the study's sensitivity tables")

COLUMNS = ["tree", "model", "case", "variant", "status", "step", "load_fraction", "message", "points",
           "expected_reason"]


def study_run_status(cfg: dict, results_dir) -> pd.DataFrame:
    """One row per run of every study tree (COLUMNS): its status (a run whose tree has no
    run_status.csv yet is "missing"), the study points reading it ("study/point", comma-separated)
    and, for a listed run, the reason `validation.expected_failures` gives."""
    root = cfg.get("results_root", "results")
    points = [p for p in expand_studies(cfg) if p.root != root]
    listed = _expected(cfg)
    sampled = {name for name, spec in (cfg.get("studies") or {}).items() if spec.get("sensitivity")}
    rows = []
    for tree in sorted({p.root for p in points}):
        local = Path(results_dir) / Path(tree).relative_to(root)
        jobs = tree_jobs(points, tree)
        table = (pd.read_csv(local / "run_status.csv", keep_default_na=False)
                 if (local / "run_status.csv").exists() else pd.DataFrame(columns=["model", "case", "variant"]))
        found = {(r.model, r.case, r.variant): r for r in table.itertuples()}
        for job in sorted(jobs):
            readers = [f"{p.study}/{p.name}" for p in points if p.root == tree and job in p.runs]
            reason = next((listed[(reader, "/".join(job))] for reader in readers if (reader, "/".join(job)) in listed), "")
            if not reason and any(p.study in sampled for p in points if p.root == tree and job in p.runs):
                reason = SAMPLE_FAILURE_REASON
            r = found.get(job)
            rows.append({"tree": str(Path(tree).relative_to(root)), "model": job[0], "case": job[1], "variant": job[2],
                         "status": r.status if r is not None else "missing",
                         "step": getattr(r, "step", "") if r is not None else "",
                         "load_fraction": getattr(r, "load_fraction", "") if r is not None else "",
                         "message": getattr(r, "message", "") if r is not None else "",
                         "points": ", ".join(readers), "expected_reason": reason})
    return pd.DataFrame(rows, columns=COLUMNS)


def _expected(cfg: dict) -> dict:
    """{("study/point", "model/case/variant"): reason} of `validation.expected_failures`."""
    return {(point, run): entry["reason"]
            for point, entry in (cfg["validation"].get("expected_failures") or {}).items() for run in entry["runs"]}


def run_name(r) -> str:
    """studies/<tree>/<model>/<case>/<variant> of one row."""
    return f"{r.tree}/{r.model}/{r.case}/{r.variant}"


def study_counts(table: pd.DataFrame) -> dict:
    """{"total", "converged", "missing": runs without a status yet (not run), and as DataFrames
    "expected": rows failed as listed, "unexpected": rows failed and not listed, "stale": listed
    rows that converged}."""
    failed = table[~table["status"].isin(["converged", "missing"])]
    return {"total": len(table), "converged": int((table["status"] == "converged").sum()),
            "missing": int((table["status"] == "missing").sum()),
            "expected": failed[failed["expected_reason"] != ""],
            "unexpected": failed[failed["expected_reason"] == ""],
            "stale": table[(table["status"] == "converged") & (table["expected_reason"] != "")
                           & (table["expected_reason"] != SAMPLE_FAILURE_REASON)]}


def study_sentence(counts: dict) -> str:
    """'Study runs: 150 of 154 converged (4 failed as documented).'"""
    if not counts["total"]:
        return "Study runs: none in this config."
    n_exp, n_unexp = len(counts["expected"]), len(counts["unexpected"])
    parts = [f"{n_unexp} failed unexpectedly"] if n_unexp else []
    parts += [f"{n_exp} failed as documented"] if n_exp else []
    parts += [f"{counts['missing']} not run"] if counts["missing"] else []
    return (f"Study runs: {counts['converged']} of {counts['total']} converged"
            + (f" ({', '.join(parts)})" if parts else "") + ".")


def study_problems(counts: dict) -> list[str]:
    """Lines of the final check for study runs that failed and are not listed as expected."""
    return [f"study run {run_name(r)} (points {r.points}) failed: {r.message or r.status}; if this failure is "
            "understood, document it and list it in validation.expected_failures"
            for r in counts["unexpected"].itertuples()]
