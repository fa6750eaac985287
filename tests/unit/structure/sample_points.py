"""Point sets the structure tests share: uniform and clustered, in [0, 1)^2."""

import numpy as np


def uniform(n, seed=0):
    return np.random.default_rng(seed).random((n, 2))


def clustered(n, seed=1, centres=6, width=0.02):
    rng = np.random.default_rng(seed)
    c = rng.random((centres, 2))
    p = c[rng.integers(0, centres, n)] + width * rng.standard_normal((n, 2))
    return np.mod(p, 1.0)
