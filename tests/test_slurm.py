"""Scheduler faults on a real SLURM, through the shipped profile (workflow/profiles/slurm): a solve
cancelled with scancel mid-solve leaves nothing that looks complete and runs again on the next
invocation, to the local run's result; a solve that reaches its time limit is stopped by the
warning, and its log and run_status.csv say so; without the warning SLURM kills it, and its log
says it was the time limit.

These tests submit jobs, so they run only where ENDOPIPE_SLURM_TESTS=1 and sbatch is on the PATH:
.ci/slurm_stage starts a one-node cluster and runs them (python -m pytest -q tests/test_slurm.py).
Elsewhere they are skipped: on a cluster's login node they would otherwise submit jobs there.
They write two small trees of config/ci.yaml, results/ci-slurm-cancel/ (the suspended cell's
tension hybrid run, about 30 s) and results/ci-slurm-timelimit/ (its compression hybrid run on a
mesh of the paper's density, minutes: longer than a 2-min limit), and remove them afterwards.
"""
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from conftest import REPO

pytestmark = pytest.mark.skipif(
    not (os.environ.get("ENDOPIPE_SLURM_TESTS") == "1" and shutil.which("sbatch")),
    reason="needs a SLURM cluster: set ENDOPIPE_SLURM_TESTS=1 where sbatch may submit (.ci/slurm_stage does)")

SUSPENDED_ONLY = {"models": ["suspended"]}
CANCEL_TREE = {**SUSPENDED_ONLY, "results_root": "results/ci-slurm-cancel",
               "cases": {"suspended": {"compression": {"enabled": False}, "tension": {"variants": ["hybrid"]}}}}
TIME_LIMIT_TREE = {**SUSPENDED_ONLY, "results_root": "results/ci-slurm-timelimit",
                   "mesh": {"size_factor": 1.0},  # the paper's density (2.5 in config/ci.yaml): minutes, not seconds
                   "cases": {"suspended": {"compression": {"variants": ["hybrid"]}, "tension": {"enabled": False}}}}


def tree_fixture(tree: dict):
    @pytest.fixture(scope="module")
    def fixture(tmp_path_factory):
        """The tree's overlay config file; its results folder emptied before, removed after the test."""
        root = REPO / tree["results_root"]
        shutil.rmtree(root, ignore_errors=True)
        overlay = tmp_path_factory.mktemp("slurm") / "overlay.yaml"
        overlay.write_text(yaml.safe_dump(tree))
        yield overlay
        shutil.rmtree(root, ignore_errors=True)

    return fixture


cancel_tree = tree_fixture(CANCEL_TREE)
time_limit_tree = tree_fixture(TIME_LIMIT_TREE)


def snakemake(repo, overlay, *targets, extra=()) -> subprocess.Popen:
    """The README's cluster command on `targets`, without job accounting (squeue for job states),
    the first status check after 5 s (not 40)."""
    return subprocess.Popen(
        [sys.executable, "-m", "snakemake", *targets, "--profile", "workflow/profiles/slurm",
         "--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks", "5", *extra,
         "--configfile", "config/ci.yaml", str(overlay)],
        cwd=repo, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def finish(proc, timeout=600) -> tuple[int, str]:
    out, _ = proc.communicate(timeout=timeout)
    return proc.returncode, out


def squeue(*columns) -> list[list[str]]:
    """Every job the controller knows (finished ones for MinJobAge), as lists of `columns`."""
    out = subprocess.run(["squeue", "-h", "--states=all", "-o", "|".join(columns)], capture_output=True, text=True,
                         check=True).stdout
    return [line.split("|") for line in out.splitlines()]


def converged_increments(run: Path) -> int:
    partial = run / "curve.partial.csv"
    try:
        return len(pd.read_csv(partial))
    except (FileNotFoundError, pd.errors.EmptyDataError):
        return 0


def test_a_cancelled_solve_leaves_no_complete_output_and_runs_again(repo, cancel_tree):
    tree, target = cancel_tree, f"{CANCEL_TREE['results_root']}/runs/suspended/tension/hybrid"
    run = repo / target
    proc = snakemake(repo, tree, f"{target}/status.json")
    deadline = time.monotonic() + 300
    while converged_increments(run) < 2:  # mid-solve: after two converged increments
        assert proc.poll() is None and time.monotonic() < deadline, finish(proc)[1][-3000:]
        time.sleep(0.5)
    solve_jobs = [job for job, comment, state in squeue("%i", "%k", "%T")
                  if comment.startswith("rule_solve") and state == "RUNNING"]
    assert len(solve_jobs) == 1, solve_jobs
    subprocess.run(["scancel", solve_jobs[0]], check=True)
    code, out = finish(proc)
    assert code != 0 and "CANCELLED" in out, out[-3000:]  # Snakemake saw the job fail
    assert not (run / "status.json").exists() and not (run / "summary.json").exists()
    log = (run / "solver.log").read_text()
    assert "killed by the scheduler (SIGTERM)" in log and "cancelled (scancel" in log, log[-2000:]

    code, out = finish(snakemake(repo, tree, f"{target}/status.json"))  # the next invocation
    assert code == 0, out[-3000:]
    assert json.loads((run / "status.json").read_text())["status"] == "converged"
    assert "killed by the scheduler" not in (run / "solver.log").read_text()  # a fresh log
    local = repo / "results/ci/runs/suspended/tension/hybrid/summary.json"  # the local CI run, when there is one
    if local.exists():
        assert (run / "summary.json").read_bytes() == local.read_bytes()


def test_a_solve_at_its_time_limit_says_so_in_its_log_and_run_status(repo, time_limit_tree):
    root = TIME_LIMIT_TREE["results_root"]
    run = repo / root / "runs/suspended/compression/hybrid"
    # a 2-min limit: the warning (SIGURG, 60 to 120 s before it) comes about 40 to 60 s into the job
    code, out = finish(snakemake(repo, time_limit_tree, f"{root}/run_status.csv",
                                 extra=("--set-resources", "solve:runtime=2")))
    assert code == 0, out[-3000:]  # the stopped job ended cleanly: the tree's table was written
    status = json.loads((run / "status.json").read_text())
    assert status["status"] == "failed" and "stopped at the scheduler's time limit" in status["message"], status
    assert not (run / "summary.json").exists()
    assert "time-limit warning from the scheduler (SIGURG) during the solve" in (run / "solver.log").read_text()
    row = pd.read_csv(repo / root / "run_status.csv").iloc[0]  # the tree's only run
    assert row.status == "failed" and "time limit" in row.message and "resources.runtime_scale" in row.message
    # SLURM too saw a job that ended before its limit, not one it killed
    jobs = sorted((int(job), state) for job, comment, state in squeue("%i", "%k", "%T")
                  if comment.startswith("rule_solve") and "timelimit" in comment)
    assert jobs and jobs[-1][1] == "COMPLETED", jobs  # the latest such job


def test_a_solve_killed_at_a_time_limit_without_the_warning_says_so_in_its_log(repo, time_limit_tree):
    """A profile without the warning (slurm_extra of its own): SLURM kills the job at its limit with
    SIGTERM; the solve's log says so, and no status.json is left.  The log names the time limit
    from squeue's reason where squeue answers in the seconds after SIGTERM (it did on the machine
    this was written on); in two clean CI runs it did not, and the log then says the kill was a
    cancel or a time limit without a warning, which is all the job can know.  Without the warning,
    run_status.csv cannot list the run (Snakemake's executor deletes a timed-out job's outputs):
    the warning, on by default in the profile, is what makes a time limit a listed failure."""
    run = f"{TIME_LIMIT_TREE['results_root']}/runs/suspended/compression/hybrid"
    code, out = finish(snakemake(repo, time_limit_tree, f"{run}/status.json",
                                 extra=("--forcerun", f"{run}/status.json",
                                        "--set-resources", "solve:runtime=1", "solve:slurm_extra=''")))
    assert code != 0 and "TIMEOUT" in out, out[-3000:]  # SLURM's state, as Snakemake reports it
    assert not (repo / run / "status.json").exists() and not (repo / run / "summary.json").exists()
    last = (repo / run / "solver.log").read_text().splitlines()[-1]
    assert "killed by the scheduler (SIGTERM)" in last, last
    assert ("at its time limit (SLURM: " in last and "TimeLimit" in last) or "a time limit that came without a warning" in last, last
    assert "cancelled (scancel; SLURM:" not in last, last  # squeue answered: then it must say time limit
