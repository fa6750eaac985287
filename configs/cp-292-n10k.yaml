# CP, DT(0.955)+CP and DT (both placement rules) at the study's R/a = 292 with N = 9980
# (m = 2), the same disk sets, 3 trials each, fit ranges of the study's cp-292 and
# dtcp-292 cases (docs/methods.md section 7). A CP trial costs about 1.5 million steps,
# 20-25 CPU-minutes (docs/results.md section 6); interrupted CP runs resume.
#   snakemake --cores 2 --configfile configs/cp-292-n10k.yaml
results: results/cp-292-n10k
cases:
  - id: cp-292-n10k
    protocol: cp
    D: 1.5
    N: 9980
    m: 2
    bc: periodic
    phi: 0.66
    trials: 3
    seed: 2921
    fit: {q: [6.74, 114.65], r: [0.0101, 0.148]}
    pores: true
  - id: dtcp-292-n10k
    protocol: dtcp
    D: 1.5
    N: 9980
    m: 2
    bc: periodic
    phi: 0.955
    phi_policy: highest
    trials: 3
    seed: 2922
    fit: {q: [5.07, 30.41], r: [0.0199, 0.145]}
    pores: true
  - id: dt-292-n10k
    protocol: dt
    D: 1.5
    N: 9980
    m: 2
    bc: periodic
    phi: 0.955
    phi_policy: highest
    trials: 3
    seed: 2923
    fit: {q: [6.74, 114.65], r: [0.0101, 0.148]}
    pores: true
  - id: dt-292-n10k-contact
    protocol: dt
    D: 1.5
    N: 9980
    m: 2
    bc: periodic
    phi: 0.955
    phi_policy: highest
    trials: 3
    seed: 2923
    fit: {q: [6.74, 114.65], r: [0.0101, 0.148]}
    dt: {placement: contact}
    pores: true
pores: {pixels: 16384}
