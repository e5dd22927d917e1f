"""A solve in a SLURM job stopped by its scheduler (endopipe.scheduler), without a cluster: the
time-limit warning (SIGURG) records a failed run that names the time limit, in status.json and in
run_status.csv; SIGTERM (scancel) ends the job with exit status 143 and no status.json, so that
the workflow runs it again.  Each solve is an `endopipe solve` subprocess with SLURM_JOB_ID set,
signalled after its first converged increments; tests/test_slurm.py does the same through a real
one-node SLURM."""
import json
import os
import signal
import subprocess
import sys

import pytest
import yaml

from endopipe.config import load_config
from endopipe.results.collect import collect_summaries

from conftest import COARSE


@pytest.fixture(scope="module")
def coarse_config(coarse_sphere_frame, tmp_path_factory):
    """The coarse sphere's compression (1 prestress and 4 load increments) as a config file."""
    cfg = load_config("config/ci.yaml", COARSE)
    cfg["cases"]["suspended"]["compression"].update(compression=0.2, n_increments=4, prestress_increments=1)
    path = tmp_path_factory.mktemp("signals") / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path, coarse_sphere_frame


def solve_until(coarse_config, out, increments: int, signum, slurm_job: bool = True):
    """Run the solve, send `signum` once `increments` increments have converged; returns the
    finished process (stdout and stderr as text)."""
    config, frame = coarse_config
    env = {**os.environ, "SLURM_JOB_ID": "4242"} if slurm_job else {k: v for k, v in os.environ.items()
                                                                    if k != "SLURM_JOB_ID"}
    proc = subprocess.Popen([sys.executable, "-m", "endopipe.cli", "solve", "--config", str(config), "--model",
                             "suspended", "--case", "compression", "--variant", "no_CSK", "--mesh",
                             str(frame / "m.npz"), "--topology", str(frame / "t.json"), "--out-dir", str(out),
                             "--record-failure"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    lines = []
    for line in proc.stdout:  # one line per converged increment ("... increment    2  step ...")
        lines.append(line)
        if f"increment {increments:4d} " in line:
            proc.send_signal(signum)
            break
    stdout, stderr = proc.communicate(timeout=300)
    return subprocess.CompletedProcess(proc.args, proc.returncode, "".join(lines) + stdout, stderr)


def test_the_time_limit_warning_records_a_failed_run_that_says_so(coarse_config, tmp_path):
    out = tmp_path / "run"
    res = solve_until(coarse_config, out, 2, signal.SIGURG)
    assert res.returncode == 0, res.stderr  # --record-failure: the job ends cleanly, before its limit
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "failed" and "time limit" in status["message"], status
    assert "resources.runtime_scale" in status["message"]
    assert status["load_fraction"] > 0 and status["step"] == "compression"  # the last converged increment
    assert not (out / "summary.json").exists() and (out / "curve.partial.csv").exists()
    assert not list(out.rglob("*.tmp"))  # no half-written file, wherever the warning came
    assert "time-limit warning from the scheduler (SIGURG) during the solve" in (out / "solver.log").read_text()
    # run_status.csv (rule collect_runs) lists it as failed with that message
    collect_summaries([out / "status.json"], tmp_path / "summary.csv", tmp_path / "run_status.csv")
    table = (tmp_path / "run_status.csv").read_text()
    assert ",failed," in table and "stopped at the scheduler's time limit" in table


def test_sigterm_ends_the_job_without_a_status_so_that_it_runs_again(coarse_config, tmp_path):
    out = tmp_path / "run"
    res = solve_until(coarse_config, out, 1, signal.SIGTERM)
    assert res.returncode == 143, (res.returncode, res.stderr)  # 128 + SIGTERM, as a shell reports it
    assert not (out / "status.json").exists() and not (out / "summary.json").exists()
    last = (out / "solver.log").read_text().splitlines()[-1]
    assert "killed by the scheduler (SIGTERM)" in last and "runs this job again" in last
    assert "killed by the scheduler (SIGTERM)" in res.stderr  # the job's log (the workflow's logs/solve/)


def test_outside_a_slurm_job_the_warning_signal_changes_nothing(coarse_config, tmp_path):
    out = tmp_path / "run"
    res = solve_until(coarse_config, out, 2, signal.SIGURG, slurm_job=False)
    assert res.returncode == 0, res.stderr
    assert json.loads((out / "status.json").read_text())["status"] == "converged"
