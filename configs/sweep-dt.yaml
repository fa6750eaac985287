# DT over D and R/a, both BCs (issue 13, sweep 1): where do alpha and D_f reach D?
# N >= 125000 (N = m round((R/a)^D)); points with N0 = round((R/a)^D) above 1e6 are left
# out (the table lists them); phi is the highest DT reaches from 0.995 down in steps of
# 0.005 (the table gives it; the study's DT cases reach up to 0.987, and at D = 1.5,
# R/a >= 1000 a start of 0.98 is reached at once, so it would cap the answer). Fit ranges
# scale with R/a as fractions of the log range (docs/methods.md section 8), about those of
# the study's dt-292, dt-1575 and dt-2500.
# 10 trials, 5 where N > 5e5 (fewer_trials). Large: 56 points, 540 packings, N up to 6e5,
# about 9.5 million disks a trial over the grid -- run it in the background or on a cluster:
#   nohup snakemake --cores 2 --configfile configs/sweep-dt.yaml > sweep-dt.log 2>&1 &
results: results/sweep-dt
sweeps:
  - name: dt
    base:
      protocol: dt
      N_min: 125000
      phi: 0.995
      phi_policy: highest
      trials: 10
      seed: 1301
      sigma_r: 0.2
      fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
      # the cell sampler: the highest-phi search 5x cheaper than with boxes (issue 28)
      dt: {sampler: cells}
    product:
      D: [1.4, 1.5, 1.6, 1.7, 1.8, 1.9]
      ratio: [50, 100, 292, 1000, 2500]
      bc: [zero, periodic]
    max_N0: 1000000
    fewer_trials: {N_above: 500000, trials: 5}
    figure: {x: ratio, series: D, panels: bc}
