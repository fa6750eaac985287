# The study's cases (docs/methods.md section 7; arXiv:2504.10095, Table I).
# Fit ranges: q in units of 1/R (qR), r in units of R.
# Run: snakemake --cores N --configfile configs/paper.yaml   (hours: CP cases are cluster work)
results: results/paper
# the paper's figures (figures/paper/), the tables in the study's layout and the reproduction
# status (tables/reproduction.*) beside fracpack's own outputs (workflow/rules/paper.smk)
report: {paper: true}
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
    trials: 20
    seed: 292
    sigma_r: 0.2
    fit: {q: [5.79, 65.0], r: [0.00909, 0.110]}
    pores: true
  # not a study case: dt-292 with the contact placement rule (the study's DT
  # gap rule is unpublished; README, "DT placement rule")
  - id: dt-292-contact
    protocol: dt
    D: 1.5
    N: 125000
    ratio: 292
    bc: periodic
    phi: 0.955
    trials: 20
    seed: 292
    sigma_r: 0.2
    fit: {q: [5.79, 65.0], r: [0.00909, 0.110]}
    dt: {placement: contact}
  - id: dt-1575
    protocol: dt
    D: 1.5
    N: 125000
    ratio: 1575
    bc: zero
    phi: 0.983
    trials: 20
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
    trials: 20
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
    trials: 20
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
    trials: 20
    seed: 1361
    sigma_r: 0.2
    fit: {q: [2.68, 56.33], r: [0.047, 0.896]}
    pores: true
  # CP and DT+CP (LAMMPS; cluster work: about 4.8 CPU-hours (3.1-7.4) a trial at N = 125000,
  # R/a = 292, by the measured cost law, benchmarks/results/cp-cost-law.md).
  # `phi` is the phi of the DT start.
  - id: dtcp-292
    protocol: dtcp
    D: 1.5
    N: 125000
    ratio: 292
    bc: periodic
    phi: 0.955
    trials: 20
    seed: 1000
    sigma_r: 0.2
    fit: {q: [5.07, 30.41], r: [0.0199, 0.145]}
    pores: true
    cp: {runtime: 2880, mem_mb: 8000}
  - id: cp-292
    protocol: cp
    D: 1.5
    N: 125000
    ratio: 292
    bc: periodic
    phi: 0.66
    trials: 20
    seed: 1001
    sigma_r: 0.2
    fit: {q: [6.74, 114.65], r: [0.0101, 0.148]}
    pores: true
    cp: {runtime: 2880, mem_mb: 8000}
  - id: cp-1575
    protocol: cp
    D: 1.5
    N: 125000
    ratio: 1575
    bc: periodic
    phi: 0.66
    trials: 20
    seed: 1002
    sigma_r: 0.2
    fit: {q: [5.12, 310.0], r: [0.00364, 0.177]}
    pores: true
    cp: {runtime: 2880, mem_mb: 8000}
  - id: cp-d17-292
    protocol: cp
    D: 1.7
    N: 124400
    ratio: 292
    bc: periodic
    phi: 0.66
    trials: 20
    seed: 1003
    sigma_r: 0.2
    fit: {q: [3.96, 46.76], r: [0.136, 1.976]}
    structure: {rR_max: 2.0}   # M(r) up to the fit range's end
    pores: true
    cp: {runtime: 2880, mem_mb: 8000}
  - id: cp-d17-1497
    protocol: cp
    D: 1.7
    N: 250000
    ratio: 1497
    bc: periodic
    phi: 0.66
    trials: 20
    seed: 1004
    sigma_r: 0.2
    fit: {q: [4.32, 105.33], r: [0.063, 1.838]}
    structure: {rR_max: 1.9}   # M(r) up to the fit range's end
    pores: true
    cp: {runtime: 2880, mem_mb: 8000}
  - id: cp-d19-292
    protocol: cp
    D: 1.9
    N: 145200
    ratio: 292
    bc: periodic
    phi: 0.66
    trials: 20
    seed: 1005
    sigma_r: 0.2
    fit: {q: [1.13, 23.78], r: [0.179, 2.073]}
    structure: {rR_max: 2.1}   # M(r) up to the fit range's end
    pores: true
    cp: {runtime: 2880, mem_mb: 8000}
  - id: cp-d19-693
    protocol: cp
    D: 1.9
    N: 250000
    ratio: 693
    bc: periodic
    phi: 0.66
    trials: 20
    seed: 1006
    sigma_r: 0.2
    fit: {q: [2.11, 28.86], r: [0.144, 1.663]}
    structure: {rR_max: 1.7}   # M(r) up to the fit range's end
    pores: true
    cp: {runtime: 2880, mem_mb: 8000}

cp:
  runtime: 2880   # minutes, per trial (scheduler hint)
  mem_mb: 8000

pores:
  pixels: 16384
  neighbourhood: 8
  count: pixels
  p_range: [1, null]
  c_range: [1, null]
  erosion: {pixels: 16384, size: 96}
