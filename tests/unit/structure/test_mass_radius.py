"""M(r) (fracpack.structure.mass_radius) against all pairs and image copies."""

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from fracpack.structure.mass_radius import mass_radius
from fracpack.structure.references import mass_radius_exact

from sample_points import clustered, uniform


@pytest.mark.parametrize("bc", ["zero", "periodic"])
@pytest.mark.parametrize("points", [uniform(1500, 7), clustered(1500, 8)], ids=["uniform", "clustered"])
def test_mass_radius_cell_list_equals_all_pairs(points, bc):
    for rmax in (0.02, 0.15, 0.45):
        r = np.geomspace(1e-4, rmax, 60)
        assert np.array_equal(mass_radius(points, r, bc), mass_radius_exact(points, r, bc))


def test_mass_radius_limits():
    pos = uniform(400, 9)
    d = pdist(pos)
    r = np.array([0.999 * d.min(), d.min(), 0.5 * (d.min() + d.max()), d.max(), 1.5])
    M = mass_radius(pos, r, "zero")
    assert M[0] == 1.0
    assert M[1] == 1.0 + 2.0 / 400
    assert M[3] == 400.0 and M[4] == 400.0


def test_periodic_minimum_image_equals_image_copies():
    pos = clustered(500, 10, width=0.05)
    r = np.geomspace(1e-3, 0.49, 40)
    shifts = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)])
    images = (pos[None, :, :] + shifts[:, None, :]).reshape(-1, 2)
    d = np.sqrt(((pos[:, None, :] - images[None, :, :]) ** 2).sum(-1))
    d = d[d > 0]  # drop each point's own copy
    ref = 1 + np.searchsorted(np.sort(d), r, side="right") / len(pos)
    assert np.array_equal(mass_radius(pos, r, "periodic"), ref)
