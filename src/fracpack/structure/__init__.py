"""Structure factor S(q) and mass-radius relation M(r) of disk centres (docs/methods.md section 5).

Conventions
-----------
Positions are disk centres in the unit square, shape (N, 2), box units.
Wavenumbers ``q`` are in 1/box (so q*R with R in box units is dimensionless),
distances ``r`` in box units. Every centre has unit weight.
S(q) = (1/N) <|sum_j exp(-i q.r_j)|^2>, the average running over directions.

Submodules, by concern
----------------------
:mod:`.zero_bc`
    S(q) of a finite set: the exact angular mean by type-3 NUFFT on a polar grid.
:mod:`.periodic`
    S(q) of a periodic packing: reciprocal-lattice vectors averaged over log shells.
:mod:`.mass_radius`
    M(r) by exact pair counts with a cell list.
:mod:`.smoothing`
    The log-normal smoothing of S(q) and the study's widths.
:mod:`.references`
    Exact O(N^2) references (Debye sum, direct sum, all pairs) for tests and benchmarks.
:mod:`.bessel`
    J0 for numba code (a port of Cephes j0.c), for the Debye sum.
:mod:`.curves`
    One packing to its curves (:func:`~.curves.analyse`), trials to case means
    (:func:`~.curves.average_trials`).
:mod:`.grids`, :mod:`.nufft`
    The arrays they take (positions, grids, :func:`~.grids.log_grid`); finufft's options.

Trial statistics (means, standard errors, spreads) are :mod:`fracpack.stats`.
Config ranges (eps, sigma_r, max_vectors, grid bounds) are checked where the
settings are built (:mod:`fracpack.settings`); these modules check only their arrays.
"""
