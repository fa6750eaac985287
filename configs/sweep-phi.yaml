# DT at D = 1.5 over the packing fraction (issue 13, sweep 2): is there a critical phi above
# which alpha and D_f coincide (the study claims phi_c ~ 0.95 for DT)? R/a 292 and 1575, both
# BCs, N >= 125000, phi from 0.85 to 0.99 in steps of 0.01; targets above the highest
# reachable phi give that phi (policy highest; the table reports the phi reached). 10 trials each.
#   nohup snakemake --cores 2 --configfile configs/sweep-phi.yaml > sweep-phi.log 2>&1 &
results: results/sweep-phi
sweeps:
  - name: phi
    base:
      protocol: dt
      D: 1.5
      N_min: 125000
      phi_policy: highest
      trials: 10
      seed: 1302
      sigma_r: 0.2
      fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
      # the cell sampler: the highest-phi search 5x cheaper than with boxes (issue 28)
      dt: {sampler: cells}
    product:
      ratio: [292, 1575]
      bc: [zero, periodic]
      phi: [0.85, 0.86, 0.87, 0.88, 0.89, 0.9, 0.91, 0.92, 0.93, 0.94, 0.95, 0.96, 0.97, 0.98,
            0.99]
    figure: {x: phi, series: ratio, panels: bc}
