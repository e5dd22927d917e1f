"""What a solve job does when a cluster's scheduler stops it (SLURM, workflow/profiles/slurm).

SLURM ends a job, at its time limit or on `scancel`, with SIGTERM to every process of the job,
then SIGKILL KillWait seconds later (30 s by default).  Snakemake's SLURM executor then sees the
job failed and deletes its declared output, so nothing a job writes in those seconds reaches the
tables.  The SLURM profile therefore also asks for a warning before the limit: SIGURG 60 s
before it (`sbatch --signal=URG@60`; SLURM checks its timers about every 30 s and may send it up
to 60 s earlier still, so 60 to 120 s before).  SIGURG is ignored by default, so the shells and
Snakemake processes around the solve go on; only the solve acts on it.

- The warning (SIGURG) during the solve: the solve stops where it is and `run_job` records a
  failure naming the time limit (status.json "failed", curve.partial.csv up to the last
  converged increment).  `endopipe solve --record-failure` exits 0, so the SLURM job ends
  COMPLETED before its limit, Snakemake keeps status.json, and the run is listed as failed in
  run_status.csv with that message; the final check then fails the workflow.  A warning that
  comes before the solve starts stops it as soon as it starts; one that comes while the
  converged results are being written is noted in the log and the job finishes.
- SIGTERM (scancel, or a time limit reached without the warning): a line in solver.log and in
  the job's log says which (from squeue: reason TimeLimit at a time limit), no status.json is
  written and the command exits 143 (128 + SIGTERM, as a shell reports a process ended by it).  Snakemake sees a failed job and the next invocation
  runs it again from the start (`run_job` empties the run folder of the earlier attempt's files).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from contextlib import contextmanager

#: the time-limit warning the SLURM profile asks for (its slurm_extra: --signal=URG@60); ignored by
#: default, unlike SIGUSR1, whose default action would end the shell around the solve
TIME_LIMIT_SIGNAL = signal.SIGURG
EXIT_TERMINATED = 128 + signal.SIGTERM  # 143
#: minutes added to a solve's time limit for the warning, which may stop it up to 120 s early
TIME_LIMIT_WARNING_MIN = 2


class TimeLimitReached(BaseException):
    """The scheduler's warning that the job's time limit is near.  A BaseException, so that no
    `except Exception` on the way up (the solver's own recoveries) takes it for a solver error."""


class SchedulerSignals:
    """The solve job's handlers of SIGTERM and of the time-limit warning (module docstring).

    `log(message)` writes a line to the job's solver.log.  The handlers are installed only in a
    SLURM job (SLURM_JOB_ID set) and in the main thread (Python allows no other), so a local run
    keeps the default actions (SIGTERM ends it at once) and a test calling `run_job` changes no
    handler of its own process.
    """

    def __init__(self, log):
        self.log = log
        self.t0 = time.perf_counter()
        self.warned_s = None  # seconds into the job when the warning came
        self.solving_now = False
        self.installed = bool(os.environ.get("SLURM_JOB_ID")) and threading.current_thread() is threading.main_thread()
        if self.installed:
            signal.signal(signal.SIGTERM, self._on_terminate)
            signal.signal(TIME_LIMIT_SIGNAL, self._on_warning)

    def _log(self, message: str):
        try:
            self.log(message)
        except ValueError:  # the job has closed solver.log (it is writing its last files)
            pass

    def _elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def _reached(self) -> TimeLimitReached:
        return TimeLimitReached(
            f"stopped at the scheduler's time limit: its warning ({TIME_LIMIT_SIGNAL.name}, sent 60 to 120 s "
            f"before the limit) came {self.warned_s:.0f} s into the job. The job's time limit (its runtime "
            "resource: the estimate of endopipe.config.job_estimates times resources.runtime_scale, plus 2 min) is "
            "too short on this cluster: raise resources.runtime_scale (config/README.md), then run the job again "
            "(delete its status.json, or pass that file to snakemake with --forcerun).")

    def _on_warning(self, signum, frame):
        if self.warned_s is None:
            self.warned_s = self._elapsed()
            self._log(f"time-limit warning from the scheduler ({TIME_LIMIT_SIGNAL.name}) "
                     + ("during the solve: stopping it" if self.solving_now else
                        "outside the solve: finishing the job"))
        if self.solving_now:
            self.solving_now = False
            raise self._reached()

    @contextmanager
    def solving(self):
        """The solve proper: the time-limit warning stops it (raises TimeLimitReached)."""
        if self.warned_s is not None:  # the warning came before the solve began
            raise self._reached()
        self.solving_now = True
        try:
            yield
        finally:
            self.solving_now = False

    def _on_terminate(self, signum, frame):
        self.solving_now = False
        job = slurm_job_state()
        if job is not None and ("TimeLimit" in job or "TIMEOUT" in job):
            why = f"at its time limit (SLURM: {' '.join(job)}); raise resources.runtime_scale (config/README.md)"
        elif self.warned_s is not None:
            why = "at its time limit (after the time-limit warning)"
        elif job is not None:
            why = f"cancelled (scancel; SLURM: {' '.join(job)})"
        else:
            why = "cancelled (scancel, or the workflow stopping), or at a time limit that came without a warning"
        message = (f"killed by the scheduler (SIGTERM) {self._elapsed():.0f} s into the job: {why}. No status.json "
                   "is written, so the workflow runs this job again on its next invocation.")
        self._log(message)
        print(f"endopipe solve: {message}", file=sys.stderr, flush=True)
        raise SystemExit(EXIT_TERMINATED)


def slurm_job_state(attempts: int = 3) -> tuple[str, str] | None:
    """(state, reason) of this SLURM job as squeue has it, or None where squeue does not answer.
    At the SIGTERM of a time limit squeue shows (COMPLETING, TimeLimit) or (TIMEOUT, TimeLimit); at
    that of scancel (COMPLETING, None) or (CANCELLED, None).  The controller is busiest just then
    (it is ending the job), so squeue is asked up to `attempts` times, 5 s each, 1 s apart: at most
    17 s of SLURM's default KillWait of 30 s before SIGKILL (a CI run once saw the single 5 s
    attempt fail at a time limit)."""
    job = os.environ.get("SLURM_JOB_ID")
    if not job:
        return None
    for attempt in range(attempts):
        if attempt:
            time.sleep(1.0)
        try:
            out = subprocess.run(["squeue", "-h", "-j", job, "-o", "%T %r"], capture_output=True, text=True,
                                 timeout=5)
        except (OSError, subprocess.SubprocessError):
            continue
        fields = out.stdout.split()
        if out.returncode == 0 and len(fields) == 2:
            return fields[0], fields[1]
    return None
