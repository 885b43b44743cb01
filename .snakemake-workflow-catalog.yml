# Read by the Snakemake workflow catalog: how to deploy and run this workflow.
usage:
  mandatory-flags:
    desc: >
      Install the package first (python -m pip install -e ".[workflow]"; on a SLURM cluster
      ".[slurm]"), then run from the repository root. No flag is mandatory: config/config.yaml
      is the study's whole campaign; --configfile config/small.yaml runs a smoke test of a
      few minutes. Every config key is described in config/README.md.
    flags: ""
  software-stack-deployment:
    conda: true
    apptainer: false
    apptainer+conda: false
  report: true
