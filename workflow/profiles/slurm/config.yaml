# SLURM profile (needs `pip install -e '.[slurm]'`, i.e. snakemake-executor-plugin-slurm).
# Every job is one sbatch submission; the rules' `resources` (runtime in minutes, mem_mb)
# override the defaults below.  Run from a login node, targets first:
#   snakemake results/summary.csv --profile workflow/profiles/slurm
# It needs no edit on a cluster with a default partition (the executor then submits there).
# Optional keys, under default-resources (or once on the command line, e.g.
# `--set-resources solve:slurm_partition=long`):
#   slurm_partition: "NAME"   # a partition other than the cluster's default
#   slurm_account: "NAME"     # the account to charge, where the site requires one (without it
#                             # the executor guesses one from sshare/sacctmgr, or submits without)
# Without job accounting (sacct fails; AccountingStorageType=accounting_storage/none), add
# `--slurm-status-command squeue`: job states are then read from squeue, which keeps a finished
# job for MinJobAge seconds (scontrol show config); the executor needs at least 120 s there.
#
# Time limits: a job's runtime becomes `sbatch -t` (minutes).  A solve's is its estimate
# (endopipe.config.job_estimates: twice the slowest run of its case measured on two cores, scaled
# to the mesh, at least 2 min) times the config key resources.runtime_scale, plus 2 min for the
# warning below.  SLURM sends SIGURG 60 s before the limit (up to 120 s before: it checks its
# timers about every 30 s); a solve that gets it stops, records itself as failed "at the
# scheduler's time limit" in status.json and run_status.csv, and ends its job cleanly.  At the
# limit itself SLURM sends SIGTERM and, KillWait seconds later, SIGKILL; a solve that gets
# SIGTERM (also scancel) says so in its log and writes no status.json, so the next invocation
# runs it again.  (endopipe.scheduler)
executor: slurm
jobs: 50                      # jobs queued or running at once
printshellcmds: true
rerun-incomplete: true
latency-wait: 60              # seconds to wait for outputs on a shared file system
default-resources:
  runtime: 60                 # minutes (every rule states its own)
  mem_mb: 4000
  cpus_per_task: 1            # every rule is single-threaded (threads: 1)
  # the time-limit warning (above); quoted twice: the value is a Python string expression.
  # A slurm_extra of your own replaces this one: keep --signal=URG@60 in it.
  slurm_extra: "'--signal=URG@60'"
