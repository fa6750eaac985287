# CP, DT(0.955)+CP and DT (uniform and contact rules) at D = 1.5 over R/a (issue 15): does
# the gap between CP and DT exponents narrow as R/a grows? N >= 9980 (N = m round((R/a)^D):
# 10000 up to R/a 184.2, 9980 at 292), 3 trials each, one fit range for every protocol as
# fractions of the log range (docs/methods.md section 8). CP trials cost 10-25 CPU-minutes
# at this N (docs/results.md section 6); interrupted CP runs resume.
#   nohup snakemake --cores 2 --configfile configs/sweep-cp.yaml > sweep-cp.log 2>&1 &
results: results/sweep-cp
sweeps:
  - name: cp
    id: "{protocol}-{dt.placement}-R{ratio}"
    base:
      D: 1.5
      bc: periodic
      N_min: 9980
      trials: 3
      seed: 11
      sigma_r: 0.2
      fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.65]}
    zip:
      protocol: [cp, dtcp, dt, dt]
      phi: [0.66, 0.955, 0.955, 0.955]         # cp: the DT start; dtcp and dt: the target
      phi_policy: [target, highest, highest, highest]
      dt.placement: [uniform, uniform, uniform, contact]
    product:
      ratio: [21.5, 63, 100, 184.2, 292]
    figure: {x: ratio, series: [protocol, dt.placement], panels: []}
