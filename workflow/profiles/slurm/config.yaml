# SLURM through snakemake-executor-plugin-slurm (tested with 2.8.0 on Slurm 22.05,
# tests/cluster/run_slurm.sh):
#   pip install snakemake-executor-plugin-slurm
#   snakemake --workflow-profile workflow/profiles/slurm
# Each job is one single-threaded DEM run, one SLURM job. Its time limit (runtime, minutes)
# and memory (mem_mb) come from the rules themselves, derived from the size of the run
# (clump count x steps / measured throughput, src/rockshear/pipeline/resources.py), and grow with
# the attempt on each retry; the defaults below cover only the small aggregation jobs.
executor: slurm
jobs: 100
retries: 2            # attempt 2 and 3 ask for 2x and 3x the time and memory
rerun-incomplete: true
keep-going: true      # a failed run does not stop the independent ones
latency-wait: 60      # shared file systems: wait for outputs written on a node
printshellcmds: true
default-resources:
  runtime: 10         # minutes (aggregation: about a second)
  mem_mb: 1000
  cpus_per_task: 1
# The plugin polls sacct by default. On a cluster without accounting (no slurmdbd: sacct
# fails and finished jobs would be marked failed) query squeue instead, and keep the
# cluster's MinJobAge >= 3 x the init seconds (the plugin falls back to sacct otherwise):
# slurm-status-command: squeue
# slurm-init-seconds-before-status-checks: 40
# slurm-no-account: true   # clusters without accounts/associations
