"""One packing to its curves (fracpack.structure.curves): shapes, bits, refused input."""

import numba
import numpy as np
import pytest

from fracpack.errors import ConfigError
from fracpack.structure.curves import analyse
from fracpack.structure.grids import log_grid
from fracpack.structure.mass_radius import mass_radius
from fracpack.structure.periodic import structure_factor_periodic
from fracpack.structure.references import mass_radius_exact
from fracpack.structure.zero_bc import structure_factor_zero

from sample_points import clustered, uniform


def test_bad_input_names_field():
    pos = uniform(50)
    with pytest.raises(ConfigError, match="q"):
        structure_factor_zero(pos, [-1.0, 2.0])
    with pytest.raises(ConfigError, match="strictly increasing"):
        structure_factor_zero(pos, [3.0, 2.0])
    with pytest.raises(ConfigError, match="0.5"):
        mass_radius(pos, [0.1, 0.6], "periodic")
    with pytest.raises(ConfigError, match=r"\[0, 1\)"):
        structure_factor_periodic(pos + 1.0, [10.0, 20.0])
    with pytest.raises(ConfigError, match="bc"):
        mass_radius(pos, [0.1], "open")


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_analyse_shapes_and_determinism(bc):
    pos = clustered(400, 11)
    radii = np.full(400, 0.01)
    qR = np.geomspace(0.1, 10, 40)
    rR = np.geomspace(0.5, 20, 30)
    a = analyse(pos, radii, bc, qR=qR, rR=rR, sigma_r=0.2)
    b = analyse(pos, radii, bc, qR=qR, rR=rR, sigma_r=0.2)
    assert np.allclose(a["q"] * 0.01, qR) and np.allclose(a["r"] / 0.01, rR)
    for k in ("S", "S_smooth", "M"):
        assert np.array_equal(a[k], b[k], equal_nan=True)
    assert a["S"].shape == a["S_smooth"].shape == (40,)
    assert np.all(np.diff(a["M"]) >= 0)
    assert np.array_equal(a["M"], mass_radius_exact(pos, rR * 0.01, bc))


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_curves_are_the_same_bits_with_one_and_two_threads(bc):
    # finufft with two threads adds its sub-grids in another order than with one (S of
    # these points differed by up to 5e-13 in the zero-BC S, issue 27 item 17), so finufft
    # itself always runs on one thread: the zero-BC S(q) spreads its independent NUFFT
    # calls over the threads, the periodic one (a few calls) runs on one; M(r) counts
    # integers on numba's threads. Both numba's threads and the NUFFT's argument are
    # set, as `--threads` sets them.
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has fewer than two threads here")
    pos = uniform(4000, 12)
    radii = np.full(4000, 0.01)
    qR = log_grid(0.1, 3000.0 if bc == "periodic" else 300.0, 300)
    rR = log_grid(1e-4, 1.0, 300)
    before = numba.get_num_threads()
    runs = {}
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            runs[threads] = analyse(pos, radii, bc, qR=qR, rR=rR, sigma_r=0.2,
                                    nthreads=threads)
    finally:
        numba.set_num_threads(before)
    for key in ("S", "S_smooth", "S_count", "M"):
        np.testing.assert_array_equal(runs[1][key], runs[2][key], err_msg=key)
