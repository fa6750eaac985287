"""The erosion picture's window (fracpack.pores.window)."""

import numpy as np
import pytest

from fracpack import disks, pores

from pore_helpers import rsa


# --- the erosion picture's window --------------------------------------------------

def brute_window_counts(iy, ix, P, size, bc, starts):
    """Points in each candidate window, counted point by point (the reference)."""
    def inside(v, a):
        return (v - a) % P < size if bc == "periodic" else (v >= a) & (v < a + size)
    return np.array([[np.sum(inside(iy, a) & inside(ix, b)) for b in starts] for a in starts])


@pytest.mark.parametrize("bc", ["periodic", "zero"])
@pytest.mark.parametrize("P,size,stride", [(50, 7, 2), (64, 16, 3), (40, 40, 5), (33, 5, 1)])
def test_densest_window_counts_every_candidate_exactly(bc, P, size, stride):
    rng = np.random.default_rng(P + size)
    iy, ix = rng.integers(0, P, 300), rng.integers(0, P, 300)
    iy[:40], ix[:40] = rng.integers(0, 6, 40), P - 1 - rng.integers(0, 6, 40)   # at the seam
    origin, count, counts = pores.densest_window(iy, ix, P, size, bc, stride)
    starts = pores.window_starts(P, size, bc, stride)
    ref = brute_window_counts(iy, ix, P, size, bc, starts)
    assert np.array_equal(counts, ref)
    assert count == ref.max() and origin[0] in starts and origin[1] in starts
    if bc == "zero":
        assert starts.max() == P - size and origin[0] + size <= P


@pytest.mark.parametrize("bc", ["periodic", "zero"])
def test_erosion_window_holds_the_most_pores(bc):
    """Against the literal step-by-step erosion of the same raster, window by window."""
    ds = disks.power_law_disks(1.5, 200, 0.6, m=2)
    pos, rad = rsa(ds.radii, np.random.default_rng(3), bc=bc)
    P, size = 160, 24
    win = pores.erosion_window(pos, rad, bc, pixels=P, size=size)
    y, x, n = pores.erosion_pores_literal(pores.rasterize(pos, rad, P, bc), 8, bc)
    iy, ix = y.astype(int), x.astype(int)
    starts = pores.window_starts(P, size, bc, max(1, size // 8))
    ref = brute_window_counts(iy, ix, P, size, bc, starts)
    y0, x0 = win.origin
    # the maximum pore count: the densest candidate's pores, all kept by the centring
    assert len(win.pore_steps) >= ref.max()
    assert ref.max() > np.median(ref)                       # a real choice, not any window
    # the pores drawn are the literal erosion's pores in the window, with their steps
    inside = ((iy - y0) % P < size) & ((ix - x0) % P < size)
    got = sorted(zip(win.pore_yx[:, 0], win.pore_yx[:, 1], win.pore_steps))
    want = sorted(zip((iy[inside] - y0) % P, (ix[inside] - x0) % P, n[inside]))
    assert np.allclose(np.array(got, dtype=float), np.array(want, dtype=float))
    # and the map is the distance map's window: the step of each pore's pixel is its radius
    assert all(win.map[int(a), int(b)] == s for a, b, s in got)


@pytest.mark.parametrize("bc", ["periodic", "zero"])
def test_erosion_window_with_min_steps_holds_the_most_deep_pores(bc):
    """min_steps k: the window holding the most pore disks of k steps or more (against the
    literal erosion, window by window), so that the picture shows steps 1 to k; on main the
    window held the most pores of any depth, mostly one-pixel ones at a low a/eps."""
    ds = disks.power_law_disks(1.5, 200, 0.6, m=2)
    pos, rad = rsa(ds.radii, np.random.default_rng(3), bc=bc)
    P, size, k = 160, 24, 4
    y, x, n = pores.erosion_pores_literal(pores.rasterize(pos, rad, P, bc), 8, bc)
    assert n.max() >= k and (n < k).sum() > (n >= k).sum()     # deep pores are the few
    deep = n >= k
    iy, ix = y.astype(int)[deep], x.astype(int)[deep]
    starts = pores.window_starts(P, size, bc, max(1, size // 8))
    ref = brute_window_counts(iy, ix, P, size, bc, starts)
    win = pores.erosion_window(pos, rad, bc, pixels=P, size=size, min_steps=k)
    assert (win.pore_steps >= k).sum() >= ref.max()
    # centred on the deep pores: their margins to the two edges differ by at most a pixel
    # (zero BC: unless the raster's edge stops the shift)
    yx = win.pore_yx[win.pore_steps >= k]
    for axis, start in enumerate(win.origin):
        lo, hi = yx[:, axis].min(), yx[:, axis].max()
        at_edge = bc == "zero" and start in (0, P - size)
        assert at_edge or abs(lo - (size - 1 - hi)) <= 1.5
    assert win.map.max() >= k                                   # steps 1..k all in the picture
    assert set(range(1, k + 1)) <= set(np.unique(win.map).tolist())
    # deeper than any pore: the deepest pores decide
    top = pores.erosion_window(pos, rad, bc, pixels=P, size=size, min_steps=10**6)
    assert top.pore_steps.max() == n.max()
