"""Fixtures of the pores tests."""

import numpy as np
import pytest

from fracpack import disks

from pore_helpers import rsa


@pytest.fixture(scope="session")
def packing():
    ds = disks.power_law_disks(1.5, 400, 0.6, m=2)
    return rsa(ds.radii, np.random.default_rng(11))
