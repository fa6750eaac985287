# configs/sweep-dt.yaml at 3 trials a point (issue 28): the same points, seeds and packings
# (trial k of a point is the same packing at any trial count), 168 packings. Its trials'
# curves are stored in docs/data/sweep-dt (scripts/long-scene.sh), so
#   bash scripts/long-scene.sh configs/sweep-dt-3trials.yaml docs/data/sweep-dt
# makes its table and figure from the store without packing (docs/results.md section 9).
results: results/sweep-dt-3trials
sweeps:
  - name: dt
    base:
      protocol: dt
      N_min: 125000
      phi: 0.995
      phi_policy: highest
      trials: 3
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
    figure: {x: ratio, series: D, panels: bc}
