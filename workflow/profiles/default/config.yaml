# Default profile: one machine.  Use with `snakemake --profile workflow/profiles/default`.
cores: 2
printshellcmds: true
rerun-incomplete: true
default-resources:
  runtime: 30     # minutes
  mem_mb: 2000
