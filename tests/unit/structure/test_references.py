"""The exact references: J0 and the Debye sum against scipy."""

import numpy as np
from scipy.spatial.distance import pdist
from scipy.special import j0 as scipy_j0

from fracpack.structure.bessel import j0
from fracpack.structure.references import structure_factor_debye

from sample_points import clustered


def test_j0_matches_scipy():
    x = np.concatenate([np.linspace(0, 40, 4001), np.geomspace(1e-8, 1e6, 2000)])
    ours = np.array([j0(v) for v in x])
    assert np.max(np.abs(ours - scipy_j0(x))) < 1e-15


def test_debye_matches_pair_distance_sum():
    pos = clustered(300)
    q = np.geomspace(0.3, 3000, 25)
    d = pdist(pos)
    ref = 1 + 2 * scipy_j0(np.outer(q, d)).sum(axis=1) / len(pos)
    assert np.allclose(structure_factor_debye(pos, q), ref, rtol=1e-12, atol=1e-12)
