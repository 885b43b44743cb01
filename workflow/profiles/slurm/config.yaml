# SLURM through snakemake-executor-plugin-slurm:
#   pip install snakemake-executor-plugin-slurm
#   snakemake --workflow-profile workflow/profiles/slurm
# Each job is one single-threaded DEM run; resources per rule below. On clusters without
# accounting (no sacct), add `slurm-status-command: squeue` (plugin option) or pass
# --slurm-status-command squeue.
executor: slurm
jobs: 100
retries: 2
rerun-incomplete: true
latency-wait: 60
printshellcmds: true
default-resources:
  runtime: 60        # minutes
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  specimen:
    runtime: 20
    mem_mb: 1500
  calibration_run:
    runtime: 45
    mem_mb: 2000
  campaign_run:
    runtime: 45
    mem_mb: 2000
  aggregate_campaign:
    runtime: 10
    mem_mb: 2000
  aggregate_calibration:
    runtime: 10
    mem_mb: 2000
