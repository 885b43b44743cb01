# Local runs: `snakemake --workflow-profile workflow/profiles/default` (picked up by default
# as the workflow profile). Two cores, as on the reference laptop.
cores: 2
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
