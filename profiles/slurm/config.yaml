executor: slurm
jobs: 50
latency-wait: 60
rerun-incomplete: true
slurm-status-command: squeue
groups:
  - dt_packing=trial
  - gap_packing=trial
  - trim_packing=trial
  - structure_trial=trial
  - pores=trial
  - structure_case=report
  - pores_summary=report
  - exponents_table=report
  - pores_table=report
  - structure_figure=report
  - packing_figure=report
  - pores_figures=report
group-components:
  - report=1000
