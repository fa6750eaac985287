# The default scene: small but real, a few minutes on 2 cores.
# Case fields are documented in workflow/schemas/config.schema.yaml;
# the study's cases are in configs/paper.yaml.
results: results
cases:
  - id: dt-100-periodic
    protocol: dt
    D: 1.5
    N: 20000
    ratio: 100
    bc: periodic
    phi: 0.95
    trials: 3
    seed: 1
    sigma_r: 0.2
    fit: {q: [4.0, 25.0], r: [0.03, 0.3]}   # qR and r/R (short fractal range at R/a = 100)
    pores: true
  - id: dt-100-zero
    protocol: dt
    D: 1.5
    N: 20000
    ratio: 100
    bc: zero
    phi: 0.95
    trials: 3
    seed: 2
    sigma_r: 0.2
    fit: {q: [4.0, 25.0], r: [0.03, 0.3]}
    pores: true
  - id: gap-300
    protocol: gap
    ratio: 300
    bc: zero
    sigma_r: 0.25
    fit: {q: [10.0, 60.0], r: [0.02, 0.2]}
    pores: true
  # CP and DT+CP: `phi` is that of the DT start (docs/methods.md section 3)
  - id: cp-34
    protocol: cp
    D: 1.5
    N: 2000
    m: 10
    bc: periodic
    phi: 0.66
    trials: 3
    seed: 3
    sigma_r: 0.2
    fit: {q: [5.0, 30.0], r: [0.1, 0.5]}
    pores: true
  - id: dtcp-34
    protocol: dtcp
    D: 1.5
    N: 2000
    m: 10
    bc: periodic
    phi: 0.955
    phi_policy: highest   # DT reaches about 0.915 here
    trials: 3
    seed: 4
    sigma_r: 0.2
    fit: {q: [5.0, 30.0], r: [0.1, 0.5]}
    pores: true

# CP of this scene (docs/results.md section 6, issue 23): a 3.1 times larger timestep
# (1/8 of t_c; the default 1/25) and the stop at a mean KE per disk below 1e-8 (the
# default 1e-9): a cp-34 trial takes 84000 steps instead of 386000 (19 CPU s instead
# of 90) at the same phi to 1.4e-3. configs/paper.yaml keeps the defaults.
cp: {dt_fraction: 0.125, ke_threshold: 1.0e-8}

# Pore analysis (docs/methods.md section 6); the paper uses 16384 pixels.
pores:
  pixels: 8192        # a is about 5.5 pixels in this scene
  neighbourhood: 8
  count: pixels
  p_range: [1, null]  # fit range of N_p(r) in units of a; null: the 10th largest pore
  c_range: [1, null]  # fit range of N(r) + N_p(r) in units of a; null: R/a
  erosion: {pixels: 8192, size: 96}
