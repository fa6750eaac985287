# Snakemake profile for a Slurm cluster (snakemake-executor-plugin-slurm 2.8, the
# `cluster` extra): snakemake --profile profiles/slurm [--configfile ...]
# See docs/cluster.md. Every rule declares threads, mem_mb and runtime (minutes); the
# plugin turns them into sbatch --cpus-per-task, --mem (MB) and -t (minutes).
executor: slurm
# jobs queued or running at once
jobs: 100
# a shared file system may show a job's outputs to the submitting node late
latency-wait: 60
# the outputs of a job killed by Slurm (walltime, scancel, node failure) are incomplete:
# the next invocation remakes them instead of stopping
rerun-incomplete: true
# job states from squeue, which works without Slurm accounting (slurmdbd), as on the
# local test Slurm of scripts/local-slurm.sh. The plugin itself falls back to sacct when
# the cluster's MinJobAge is too short for squeue to still list finished jobs; where
# slurmdbd runs, `--slurm-status-command sacct` (the plugin's default) works too.
slurm-status-command: squeue
# One Slurm job per trial for the DT, GAP and trimmed packings: the packing, then its
# S(q)/M(r) and pores jobs inside the same allocation (a trim case's trial joins the
# trial of its source). The CP jobs (cp_start, cp_packing) stay jobs of their own with
# exactly the rule's request; the per-case and table rules too (grouped, the per-case
# jobs of all cases would run side by side in one very wide job).
groups:
  - dt_packing=trial
  - gap_packing=trial
  - trim_packing=trial
  - structure_trial=trial
  - pores=trial
