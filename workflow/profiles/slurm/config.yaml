# SLURM profile (needs `pip install -e '.[slurm]'`, i.e. snakemake-executor-plugin-slurm).
# Every job is submitted with sbatch; the rules' `resources` (runtime in minutes, mem_mb)
# override the defaults below.  Set slurm_partition (and slurm_account if your site needs it)
# to your cluster's values, then run from a login node:
#   snakemake --profile workflow/profiles/slurm
executor: slurm
jobs: 50                      # jobs queued or running at once
printshellcmds: true
rerun-incomplete: true
latency-wait: 60              # seconds to wait for outputs on a shared file system
default-resources:
  slurm_partition: "CHANGE_ME"  # placeholder: your partition
  # slurm_account: "CHANGE_ME"
  runtime: 60                 # minutes
  mem_mb: 4000
  cpus_per_task: 1            # every rule is single-threaded (threads: 1)
