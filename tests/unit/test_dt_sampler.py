"""The cell sampler of DT's uniform placement (fracpack.dt.cell_sampler, place.pack(sampler="cells"))."""

import numpy as np
import pytest
from scipy import stats

from fracpack.dt import cell_sampler, place
from fracpack.errors import PackingFailed
from fracpack.disks import power_law_disks, trial_rng
from rsa_helpers import brute_force_rsa


def _cells(radii, bc, rng, **kw):
    return place.pack(radii, bc, rng, sampler="cells", **kw)


def _admissible_fraction(fixed, rfix, rho, bc, bins, fine=1600):
    """Per bin of a bins x bins histogram of [0, 1]^2: the admissible area (centres where a
    disk of radius rho overlaps no fixed disk and, zero BC, stays inside), on a fine
    lattice."""
    g = (np.arange(fine) + 0.5) / fine
    x, y = np.meshgrid(g, g, indexing="ij")
    ok = np.ones_like(x, dtype=bool)
    for (cx, cy), r in zip(fixed, rfix):
        dx, dy = x - cx, y - cy
        if bc == "periodic":
            dx -= np.round(dx)
            dy -= np.round(dy)
        ok &= dx * dx + dy * dy >= (r + rho) ** 2
    if bc == "zero":
        ok &= (x >= rho) & (x <= 1 - rho) & (y >= rho) & (y <= 1 - rho)
    f = fine // bins
    return ok.reshape(bins, f, bins, f).sum(axis=(1, 3)) / fine**2


@pytest.mark.parametrize("box_draws,root_cost", [
    (cell_sampler.BOX_DRAWS, cell_sampler.ROOT_COST),  # as packed: mostly from the boxes
    # every disk from the cells; one box draw, then the cells (3000 packings each: slow tier)
    pytest.param(0, 0, marks=pytest.mark.slow),
    pytest.param(1, 0, marks=pytest.mark.slow),
])
@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_one_disk_is_uniform_over_the_admissible_region(bc, box_draws, root_cost, monkeypatch):
    # two fixed disks; the third disk's centre, over many streams, against the exact
    # admissible area of each bin (chi-square): the cells, their refinement and the
    # proven-empty pieces dropped must leave the density flat, and so must the switch from
    # the boxes to the cells after a count of misses
    monkeypatch.setattr(cell_sampler, "BOX_DRAWS", box_draws)
    monkeypatch.setattr(cell_sampler, "ROOT_COST", root_cost)
    fixed = np.array([[0.3, 0.45], [0.71, 0.55]])
    rfix = np.array([0.2, 0.18])
    rho = 0.06
    radii = np.array([0.2, 0.18, rho])
    bins, trials = 8, 3000
    got = np.zeros((bins, bins))
    got_from_cells = np.zeros((bins, bins))
    for s in range(trials):
        p, st = _cells(radii, bc, np.random.default_rng(1000 + s), placed_positions=fixed)
        ix, iy = np.minimum((p.positions[2] * bins).astype(int), bins - 1)
        got[ix, iy] += 1
        got_from_cells[ix, iy] += st.cell_info[7] == 0
    from_cells = got_from_cells.sum()
    area = _admissible_fraction(fixed, rfix, rho, bc, bins)
    _assert_uniform(got, area)
    if box_draws == 0:
        assert from_cells == trials
    elif box_draws == 1:
        # a real mixture: the free-region boxes land one draw in about 90% of streams
        # (periodic), so some hundreds come from the cells. Given that the box draw missed,
        # the cells' point is uniform on its own, which tests the switch more sharply
        # than the mixture does; on 2 x 2 bins, so that a few hundred draws fill them
        assert 100 < from_cells < trials - 100
        _assert_uniform(*(h.reshape(2, bins // 2, 2, bins // 2).sum(axis=(1, 3))
                          for h in (got_from_cells, area)))


def _assert_uniform(got, area):
    """Chi-square of a histogram of centres against the admissible area of each bin."""
    expect = got.sum() * area / area.sum()
    use = expect > 5  # bins too thin for the chi-square approximation are pooled
    pooled = [got[~use].sum()] if (~use).any() else []
    obs = np.r_[got[use], pooled]
    exp = np.r_[expect[use], [expect[~use].sum()] if pooled else []]
    assert got[area == 0].sum() == 0
    assert stats.chisquare(obs, exp).pvalue > 1e-3


def _square_lattice(rho):
    """Four disks of radius 1/4 on the torus, touching: four holes of clearance
    (sqrt 2 - 1) / 4, each the union of the four exclusion disks' complement."""
    fixed = np.array([[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]])
    return fixed, np.array([0.25, 0.25, 0.25, 0.25, rho])


HOLE = 0.25 * (np.sqrt(2.0) - 1.0)


def test_a_tiny_admissible_region_is_found():
    # clearance of the holes exceeds rho by 1e-6 relative: four admissible specks of
    # about (2e-7)^2 each, in a torus whose boxes and cells start at the gap's size
    fixed, radii = _square_lattice(HOLE * (1 - 1e-6))
    p, st = _cells(radii, "periodic", np.random.default_rng(0), placed_positions=fixed)
    c = p.positions[4]
    holes = np.array([[0.5, 0.5], [0.0, 0.5], [0.5, 0.0], [0.0, 0.0]])
    d = c - holes
    d -= np.round(d)
    assert np.min(np.hypot(d[:, 0], d[:, 1])) < 1e-6
    assert st.attempts < 10_000


def test_no_admissible_region_is_reported_empty_at_once():
    fixed, radii = _square_lattice(HOLE * (1 + 1e-6))
    with pytest.raises(PackingFailed, match="admissible region is empty") as err:
        _cells(radii, "periodic", np.random.default_rng(0), placed_positions=fixed)
    assert err.value.placed == 4
    # decided by refinement, not by max_failures rejections (and without a rebuild)
    assert err.value.stats.attempts < 10_000
    assert err.value.stats.triangulations == 1


def test_a_failure_is_a_real_saturation():
    # R/a = 11.7 at phi 0.97, zero BC: RSA saturates. Where the cell sampler declares
    # the failing disk's admissible region empty, no point of a fine lattice is admissible
    ds = power_law_disks(1.5, 1000, 0.97, m=25)
    with pytest.raises(PackingFailed, match="admissible region is empty") as err:
        _cells(ds.radii, "zero", np.random.default_rng(0))
    n, rho = err.value.placed, err.value.radius
    pos, rad = err.value.positions, ds.radii[:n]
    fine = 3000
    h = 1.0 / fine
    g = (np.arange(fine) + 0.5) * h
    free = np.ones((fine, fine), dtype=bool)
    for (x, y), r in zip(pos, rad):
        s = r + rho
        ix = slice(max(int((x - s) / h), 0), min(int((x + s) / h) + 2, fine))
        iy = slice(max(int((y - s) / h), 0), min(int((y + s) / h) + 2, fine))
        free[ix, iy] &= (g[ix, None] - x) ** 2 + (g[None, iy] - y) ** 2 >= s * s
    inside = (g >= rho) & (g <= 1 - rho)
    free &= inside[:, None] & inside[None, :]
    assert not free.any()
    # and the disks before it were placed validly
    assert 0 < n < ds.N


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_packing_is_valid_and_same_seed_same_bits(bc, valid_packing):
    ds = power_law_disks(1.5, 3000, 0.9, m=10)
    a, st = _cells(ds.radii, bc, trial_rng(4, 0))
    valid_packing(a.positions, a.radii, bc)
    assert a.phi == pytest.approx(0.9, rel=1e-12)
    assert a.attrs["sampler"] == "cells"
    assert st.per_disk.sum() == st.attempts and st.cells > 0
    b, _ = _cells(ds.radii, bc, trial_rng(4, 0))
    c, _ = _cells(ds.radii, bc, trial_rng(4, 1))
    assert a.positions.tobytes() == b.positions.tobytes()
    assert not np.array_equal(a.positions, c.positions)


def test_a_dense_packing_is_valid_and_needs_few_candidates(valid_packing):
    # R/a = 100, zero BC, phi 0.95: near saturation, where the box sampler draws hundreds
    # of candidates a disk (benchmarks/results/dt.md)
    ds = power_law_disks(1.5, 5000, 0.95, ratio=100)
    p, st = _cells(ds.radii, "zero", np.random.default_rng(1))
    valid_packing(p.positions, p.radii, "zero")
    assert st.attempts / ds.N < 60


def _last_gaps(pos, radii, bc, last=40):
    out = []
    for k in range(len(radii) - last, len(radii)):
        d = pos[k] - pos[:k]
        if bc == "periodic":
            d -= np.round(d)
        out.append(np.min(np.hypot(d[:, 0], d[:, 1]) - radii[:k]) - radii[k])
    return np.array(out), np.minimum(pos[-last:], 1 - pos[-last:]).min(axis=1)


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_cells_have_the_statistics_of_brute_force_rsa(bc):
    # as test_dt.py's test for the box sampler: the gap of each of the last 40 disks to
    # its nearest earlier one, and its wall distance, against O(N^2) RSA (KS tests)
    ds = power_law_disks(1.5, 200, 0.6, m=1)
    ref_gap, ref_wall, got_gap, got_wall = [], [], [], []
    for trial in range(150):
        rng = trial_rng(12, trial)
        p_ref = brute_force_rsa(ds.radii, bc, rng)
        p_got = _cells(ds.radii, bc, rng)[0].positions
        for p, gaps, walls in ((p_ref, ref_gap, ref_wall), (p_got, got_gap, got_wall)):
            g, w = _last_gaps(p, ds.radii, bc)
            gaps.append(g)
            walls.append(w)
    assert stats.ks_2samp(np.concatenate(ref_gap), np.concatenate(got_gap)).pvalue > 1e-3
    if bc == "zero":
        assert stats.ks_2samp(np.concatenate(ref_wall), np.concatenate(got_wall)).pvalue > 1e-3
