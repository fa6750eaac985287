# A tiny scene for the Slurm test (tests/cluster/test_slurm.py): one DT case with pores,
# one ~300-disk CP case, their curves and the tables. Complete on its own (every key the
# workflow reads, `results:` included), so that nothing of the default scene runs.
results: results
cases:
  - id: slurm-dt
    protocol: dt
    D: 1.5
    N: 600
    m: 1
    bc: zero
    phi: 0.8
    trials: 1
    seed: 3
    fit: {q: [5.0, 30.0], r: [0.05, 0.5]}
    pores: true
  - id: slurm-cp
    protocol: cp
    D: 1.5
    N: 300
    m: 3
    bc: periodic
    phi: 0.66
    trials: 1
    seed: 5
    fit: {q: [5.0, 30.0], r: [0.1, 0.5]}
    pores: true
# a coarser kinetic-energy threshold than the default keeps the CP run to seconds
# (as in tests/unit/test_cp.py); runtime and mem_mb are the job's Slurm request
cp: {ke_threshold: 1.0e-8, runtime: 20, mem_mb: 1000}
structure: {nq: 60, nr: 60}
pores:
  pixels: 1024
  neighbourhood: 8
  count: pixels
  p_range: [1, null]
  c_range: [1, null]
  erosion: {pixels: 1024, size: 48}
report: {packing_figures: [slurm-dt]}
