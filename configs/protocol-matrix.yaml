# The study's six DT cases (docs/methods.md section 7) with each DT placement rule (issue 13,
# config 3): exponents over 20 trials; pores of the first 5 trials by the three pixel
# readings at P = 16384 and by the exact pores (a row per reading in the table). Sweep
# "matrix" holds the five untrimmed cases x rules, sweep "matrix-trim" the trimmed copies
# of dt-1575 per rule.
# Fit ranges: the study's own, per case (a zip axis).
#   nohup snakemake --cores 2 --configfile configs/protocol-matrix.yaml > matrix.log 2>&1 &
results: results/protocol-matrix
sweeps:
  - name: matrix
    id: "{label}-{dt.placement}"
    base: {protocol: dt, phi_policy: highest, trials: 20, seed: 1303, sigma_r: 0.2,
           pores: true}
    zip:
      label: [dt-292, dt-1575, dt-2500, dt-d17, dt-d19]
      D: [1.5, 1.5, 1.5, 1.7, 1.9]
      N: [125000, 125000, 125000, 483000, 900000]
      ratio: [292, 1575, 2500, 2205, 1361]
      phi: [0.955, 0.983, 0.987, 0.961, 0.904]
      bc: [periodic, zero, periodic, zero, zero]
      fit.q: [[5.79, 65], [5.12, 107.12], [5.96, 197], [3.71, 58.55], [2.68, 56.33]]
      fit.r: [[0.00909, 0.110], [0.0140, 0.177], [0.00422, 0.121], [0.028, 0.333],
              [0.047, 0.896]]
    product:
      dt.placement: [uniform, contact]
    figure: {x: label, series: dt.placement, panels: []}
  - name: matrix-trim
    id: "dt-1575-trim-{source}"
    base: {protocol: trim, trim: 0.92, sigma_r: 0.2,
           fit: {q: [6.94, 99.28], r: [0.0140, 0.101]}}
    product:
      source: [dt-1575-uniform, dt-1575-contact]
    figure: {x: source}
pores:
  pixels: 16384
  count: pixels
  trials: 5
  readings: [exact, islands, sequential]
