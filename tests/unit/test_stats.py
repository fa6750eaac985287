"""Trial statistics (fracpack.stats)."""

import numpy as np

from fracpack.stats import trial_mean


def test_trial_mean():
    c = np.random.default_rng(0).random((5, 7))
    m, e = trial_mean(c)
    assert np.allclose(m, c.mean(0))
    assert np.allclose(e, c.std(0, ddof=1) / np.sqrt(5))
    m1, e1 = trial_mean(c[:1])
    assert np.allclose(m1, c[0]) and np.all(np.isnan(e1))
