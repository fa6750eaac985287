# The study's cases at a reduced size: every figure and table of the paper, the tables in
# the study's layout and the reproduction status, on 2 cores (README, "The paper, quick").
#   snakemake --cores 2 --configfile configs/paper-quick.yaml
# Case ids are the study's (the paper figures pick their cases by id); what is reduced is the
# same for every case of a protocol, never tuned per case:
#   DT and GAP: the study's N and R/a (DT is cheap), 5 trials (D = 1.7, 1.9: 2) instead of 20;
#   CP and DT+CP: R/a divided by 8 and N = m round((R/a)^D) >= 2000 (N_min), with the
#     smallest m that CP allows (cp-1575, cp-d17-1497: m = 2), 2 trials,
#     the default scene's CP setting (below: t_c / 8 and KE per disk < 1e-8 kn a^2;
#     docs/results.md section 6: the same phi within 1e-3 and exponents within the
#     trials' spread at N = 2000-10000); the
#     study's sizes are cluster work (configs/paper.yaml), so the reproduction table shows
#     these rows as "not run" and the figures label them with their R/a and N;
#     and one fit range for all of them, {q_frac: [0, 0.4], r_frac: [0.2, 0.7]} (the shape
#     of the study's DT ranges, docs/methods.md section 8): the study's own ranges do not fit
#     a smaller R/a (cp-d19-292's qR 1.13 lies below the first lattice shell there);
#   pores: the study's 16384 pixels (at 8192 the smallest disk of dt-d17 is 0.86 pixel,
#     which the pores job refuses, and those of dt-1575 and dt-d19 1.0-1.1), 2 trials per case.
# DT and GAP fit ranges, smoothing and every other setting are configs/paper.yaml's.
# The radii are the quantiles (the default `disks` block); the other reading, for every case:
#   snakemake ... --configfile configs/paper-quick.yaml --config 'disks={radii: random}' results=DIR
# (docs/results.md section 10: at R/a 1575 its DT disk set does not reach phi 0.983).
results: results/paper-quick
# config.yaml's CP setting, for every CP and DT+CP case (configs/paper.yaml keeps the defaults)
cp: {dt_fraction: 0.125, ke_threshold: 1.0e-8}
report: {paper: true, packing_figures: []}
cases:
  - id: gap-1575
    protocol: gap
    ratio: 1575
    bc: zero
    sigma_r: 0.25
    fit: {q: [15.2, 85.1], r: [0.00397, 0.0366]}
    pores: true
  - id: dt-292
    protocol: dt
    D: 1.5
    N: 125000
    ratio: 292
    bc: periodic
    phi: 0.955
    trials: 5
    seed: 292
    sigma_r: 0.2
    fit: {q: [5.79, 65.0], r: [0.00909, 0.110]}
    pores: true
  - id: dt-1575
    protocol: dt
    D: 1.5
    N: 125000
    ratio: 1575
    bc: zero
    phi: 0.983
    trials: 5
    seed: 1575
    sigma_r: 0.2
    fit: {q: [5.12, 107.12], r: [0.0140, 0.177]}
    pores: true
  - id: dt-1575-trim
    protocol: trim
    source: dt-1575
    trim: 0.92
    sigma_r: 0.2
    fit: {q: [6.94, 99.28], r: [0.0140, 0.101]}
  - id: dt-2500
    protocol: dt
    D: 1.5
    N: 125000
    ratio: 2500
    bc: periodic
    phi: 0.987
    trials: 5
    seed: 2500
    sigma_r: 0.2
    fit: {q: [5.96, 197.0], r: [0.00422, 0.121]}
  - id: dt-d17
    protocol: dt
    D: 1.7
    N: 483000
    ratio: 2205
    bc: zero
    phi: 0.961
    trials: 2
    seed: 2205
    sigma_r: 0.2
    fit: {q: [3.71, 58.55], r: [0.028, 0.333]}
    pores: true
  - id: dt-d19
    protocol: dt
    D: 1.9
    N: 900000
    ratio: 1361
    bc: zero
    phi: 0.904
    trials: 2
    seed: 1361
    sigma_r: 0.2
    fit: {q: [2.68, 56.33], r: [0.047, 0.896]}
    pores: true
  # CP and DT+CP: R/a / 8, N >= 2000 (see the head of the file); `phi` is the DT start's
  - id: dtcp-292
    protocol: dtcp
    D: 1.5
    N_min: 2000
    ratio: 36.5
    bc: periodic
    phi: 0.955
    phi_policy: highest   # DT does not reach 0.955 at this R/a
    trials: 2
    seed: 1000
    sigma_r: 0.2
    fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
    pores: true
  - id: cp-292
    protocol: cp
    D: 1.5
    N_min: 2000
    ratio: 36.5
    bc: periodic
    phi: 0.66
    trials: 2
    seed: 1001
    sigma_r: 0.2
    fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
    pores: true
  - id: cp-1575
    protocol: cp
    D: 1.5
    # m = 2, the study's m at R/a 1575: with m = 1 (N 2763) the largest disk would reach
    # 0.31 of the box edge at phi = 1, which CP refuses (cp.checks.MAX_REACH)
    N_min: 5526
    ratio: 196.9
    bc: periodic
    phi: 0.66
    trials: 2
    seed: 1002
    sigma_r: 0.2
    fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
    pores: true
  - id: cp-d17-292
    protocol: cp
    D: 1.7
    N_min: 2000
    ratio: 36.5
    bc: periodic
    phi: 0.66
    trials: 2
    seed: 1003
    sigma_r: 0.2
    fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
    pores: true
  - id: cp-d17-1497
    protocol: cp
    D: 1.7
    # m = 2: with m = 1 (N 7287) the largest disk would reach 0.2504 of the box edge at
    # phi = 1 (the study's m = 1 at R/a 1497, N 249964, reaches 0.238)
    N_min: 14574
    ratio: 187.1
    bc: periodic
    phi: 0.66
    trials: 2
    seed: 1004
    sigma_r: 0.2
    fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
    pores: true
  - id: cp-d19-292
    protocol: cp
    D: 1.9
    N_min: 2000
    ratio: 36.5
    bc: periodic
    phi: 0.66
    trials: 2
    seed: 1005
    sigma_r: 0.2
    fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
    pores: true
  - id: cp-d19-693
    protocol: cp
    D: 1.9
    N_min: 2000
    ratio: 86.6
    bc: periodic
    phi: 0.66
    trials: 2
    seed: 1006
    sigma_r: 0.2
    fit: {q_frac: [0.0, 0.4], r_frac: [0.2, 0.7]}
    pores: true

pores:
  pixels: 16384
  neighbourhood: 8
  count: pixels
  p_range: [1, null]
  c_range: [1, null]
  trials: 2
  erosion: {pixels: 16384, size: 96}
