"""The erosion pores on pixels (fracpack.pores.pixels, .literal) against the literal erosion,
scipy.ndimage's chamfer transforms and analytic shapes."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import ndimage

from fracpack import pores
from fracpack.errors import ConfigError

from pore_helpers import disk_image, same


# --- one pass == literal erosion -------------------------------------------------

@pytest.mark.slow
@settings(max_examples=80, deadline=None)
@given(P=st.integers(3, 18), density=st.floats(0.3, 0.995), seed=st.integers(0, 2**31),
       nb=st.sampled_from([8, 4]), bc=st.sampled_from(["zero", "periodic"]),
       count=st.sampled_from(["pixels", "islands", "sequential"]))
def test_one_pass_equals_literal_erosion(P, density, seed, nb, bc, count):
    img = (np.random.default_rng(seed).random((P, P)) < density).astype(np.uint8)
    if bc == "periodic" and img.all():
        img[0, 0] = 0
    *lit, steps = pores.erosion_pores_literal(img, nb, bc, count, return_steps=True)
    assert same(pores.erosion_pores(img, nb, bc, count), lit)
    np.testing.assert_array_equal(pores.distance_transform(img, nb, bc), steps)


def sequential_erosion(img, nb, bc):
    """The study's erosion, pixel by pixel, in plain Python (reference of "sequential").

    Each step fixes the pore pixels that touch a zero pixel, then removes them
    one at a time in row-major order; a pixel is recorded when all its
    neighbours are zero at the moment it is removed.
    """
    P = len(img)
    grid = [[int(v != 0) for v in row] for row in img]
    offsets = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
               if (dy, dx) != (0, 0) and (nb == 8 or dy == 0 or dx == 0)]

    def neighbour_values(y, x):
        for dy, dx in offsets:
            v, u = y + dy, x + dx
            if bc == "periodic":
                yield grid[v % P][u % P]
            elif 0 <= v < P and 0 <= u < P:
                yield grid[v][u]
            else:
                yield 0                                   # outside the square is mass

    found, step = [], 0
    while any(map(any, grid)):
        step += 1
        leaving = [(y, x) for y in range(P) for x in range(P)
                   if grid[y][x] and 0 in neighbour_values(y, x)]
        for y, x in leaving:
            if not any(neighbour_values(y, x)):
                found.append((y, x, step))
            grid[y][x] = 0
    return found


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(P=st.integers(3, 14), density=st.floats(0.5, 1.0), seed=st.integers(0, 2**31),
       nb=st.sampled_from([8, 4]), bc=st.sampled_from(["zero", "periodic"]))
def test_sequential_reading_equals_pixel_by_pixel_erosion(P, density, seed, nb, bc):
    img = (np.random.default_rng(seed).random((P, P)) < density).astype(np.uint8)
    if bc == "periodic" and img.all():
        img[seed % P, (seed // P) % P] = 0
    y, x, n = pores.erosion_pores(img, nb, bc, "sequential")
    assert sorted(zip(y.astype(int), x.astype(int), n)) == sorted(sequential_erosion(img, nb, bc))


def test_sequential_plateaus_keep_their_last_pixel():
    # a 4 x 4 pore: its 2 x 2 top leaves at step 2; in row-major order only
    # the last of the four has no pore neighbour left; a 1-wide ridge: its last pixel
    img = np.zeros((8, 8), np.uint8)
    img[2:6, 2:6] = 1
    for nb in (8, 4):
        y, x, n = pores.erosion_pores(img, nb, "zero", "sequential")
        top = n == n.max()
        assert list(zip(y[top], x[top])) == [(4, 4)] and n.max() == 2
    ridge = np.zeros((5, 9), np.uint8)
    ridge[2, 1:8] = 1
    img = np.zeros((9, 9), np.uint8)
    img[:5] = ridge
    y, x, n = pores.erosion_pores(img, 8, "zero", "sequential")
    assert list(zip(y, x, n)) == [(2, 7, 1)]
    y, x, n = pores.erosion_pores(img, 8, "zero", "pixels")
    assert len(n) == 7


@pytest.mark.parametrize("nb,metric", [(8, "chessboard"), (4, "taxicab")])
def test_distance_transform_matches_scipy_with_walls(nb, metric):
    img = (np.random.default_rng(5).random((60, 60)) < 0.97).astype(np.uint8)
    ref = ndimage.distance_transform_cdt(np.pad(img, 1), metric=metric)[1:-1, 1:-1]
    np.testing.assert_array_equal(pores.distance_transform(img, nb, "zero"), ref)


def test_plateau_counts_pixel_by_pixel():
    # a 4 x 4 pore: the central 2 x 2 all vanish at step 2 -> four disks, one island
    img = np.zeros((8, 8), np.uint8)
    img[2:6, 2:6] = 1
    y, x, n = pores.erosion_pores(img, 8, "zero", "pixels")
    assert sorted(zip(y, x)) == [(3, 3), (3, 4), (4, 3), (4, 4)] and set(n) == {2}
    y, x, n = pores.erosion_pores(img, 8, "zero", "islands")
    assert [list(y), list(x), list(n)] == [[3.5], [3.5], [2]]


# --- analytic shapes ---------------------------------------------------------------

@pytest.mark.parametrize("rho", [4.3, 9.7, 17.2])
def test_circular_pore(rho):
    P, c = 64, 31.0
    img = disk_image(P, c, c, rho)
    # city-block front is a diamond: one island of radius about rho (pixel centres -> +1)
    y, x, n = pores.erosion_pores(img, 4, "zero", "islands")
    assert len(n) == 1 and (y[0], x[0]) == (c, c) and rho <= n[0] <= rho + 1
    # pixel by pixel, the same largest disk (the 4-neighbour rule also records
    # pixels whose larger neighbour is diagonal: smaller disks around it)
    y4, x4, n4 = pores.erosion_pores(img, 4, "zero", "pixels")
    assert np.sum(n4 == n4.max()) == 1 and n4.max() == n[0]
    # chessboard front is a square: one island at the centre, radius about rho/sqrt(2)
    y, x, n = pores.erosion_pores(img, 8, "zero", "islands")
    assert len(n) == 1 and np.allclose((y[0], x[0]), (c, c))
    assert rho / np.sqrt(2) <= n[0] <= rho / np.sqrt(2) + 1


@pytest.mark.parametrize("side", [5, 6, 11, 16])
@pytest.mark.parametrize("nb", [8, 4])
def test_square_pore_gives_inscribed_circle(side, nb):
    P, lo = 40, 7
    img = np.zeros((P, P), np.uint8)
    img[lo:lo + side, lo:lo + side] = 1
    y, x, n = pores.erosion_pores(img, nb, "zero", "islands")
    centre = lo + (side - 1) / 2
    assert len(n) == 1 and np.allclose((y[0], x[0]), (centre, centre))
    assert abs(n[0] - side / 2) <= 0.5                  # inscribed radius side/2, +- half a pixel
    yp, xp, n_pix = pores.erosion_pores(img, nb, "zero", "pixels")
    central = n_pix == n_pix.max()
    assert n_pix.max() == n[0] and central.sum() == (1 if side % 2 else 4)
    # the 4-neighbour rule also records every pixel of the diagonals (their
    # larger neighbours are diagonal ones), with radius = distance to the edge
    if nb == 8:
        assert central.all()
    else:
        on_diag = np.abs(yp - centre) == np.abs(xp - centre)
        assert on_diag.all() and len(n_pix) == 2 * side - side % 2
        assert np.array_equal(n_pix, np.minimum(yp - lo, lo + side - 1 - yp) + 1)


def test_mass_of_disk_set_gives_the_disks():
    # disks as pore: the 4-neighbour erosion returns each disk, centre and radius
    rng = np.random.default_rng(3)
    P = 256
    centres = np.array([[40.3, 50.8], [120.6, 60.1], [200.2, 190.7], [70.9, 180.4],
                        [160.5, 120.5]])
    rhos = rng.uniform(8, 30, len(centres))
    img = np.zeros((P, P), np.uint8)
    for (cy, cx), r in zip(centres, rhos):
        img |= disk_image(P, cy, cx, r)
    y, x, n = pores.erosion_pores(img, 4, "zero", "islands")
    assert len(n) == len(centres)
    for (cy, cx), r in zip(centres, rhos):
        k = np.argmin((y - cy) ** 2 + (x - cx) ** 2)
        assert np.hypot(y[k] - cy, x[k] - cx) <= 1.0
        assert r - 1 <= n[k] <= r + 1.5


# --- packings ------------------------------------------------------------------------

@pytest.mark.slow
def test_normalisation_and_raster_area(packing):
    pos, r = packing
    phi = np.pi * np.sum(r**2)
    ps = pores.find_pores(pos, r, "periodic", 1024)
    assert np.isclose(np.sum(np.pi * ps.radii**2) / ps.F_p, 1 - phi, rtol=1e-12)
    assert np.isclose(pores.pore_distribution(ps, 0.0) * ps.F_p, len(ps.radii))
    img = pores.rasterize(pos, r, 1024, "periodic")
    # pore pixel fraction: 1 - phi up to the pixels cut by the perimeter
    perimeter_pixels = 2 * np.pi * r.sum() * 1024
    assert abs(img.mean() - (1 - phi)) < 0.3 * perimeter_pixels / 1024**2


def test_periodic_seam_pore_found_once():
    P = 48
    img = np.zeros((P, P), np.uint8)
    img[np.ix_(np.r_[40:48, 0:9], np.r_[43:48, 0:6])] = 1        # pore across both seams
    for count in ("pixels", "islands"):
        y, x, n = pores.erosion_pores(img, 8, "periodic", count)
        ys, xs, ns = pores.erosion_pores(np.roll(img, (10, 8), axis=(0, 1)), 8, "periodic", count)
        a = sorted(zip(np.round(y, 9), np.round(x, 9), n))
        b = sorted(zip(np.round((ys - 10) % P, 9), np.round((xs - 8) % P, 9), ns))
        assert a == b
        if count == "islands":
            assert len(n) == 1


def test_periodic_packing_shift_invariance(packing):
    pos, r = packing
    P = 512
    pos = np.round(pos * 2**20) / 2**20                     # exact under pixel shifts
    a = pores.find_pores(pos, r, "periodic", P, 8, "islands")
    b = pores.find_pores((pos + (200 / P, 77 / P)) % 1.0, r, "periodic", P, 8, "islands")
    ka = sorted(zip(np.round(a.centers[:, 0] * P, 6) % P, np.round(a.centers[:, 1] * P, 6) % P,
                    a.radii))
    kb = sorted(zip(np.round(((b.centers[:, 0] - 200 / P) % 1) * P, 6) % P,
                    np.round(((b.centers[:, 1] - 77 / P) % 1) * P, 6) % P, b.radii))
    assert ka == kb


def test_same_input_same_bits(packing):
    pos, r = packing
    a = pores.find_pores(pos, r, "periodic", 512)
    b = pores.find_pores(pos, r, "periodic", 512)
    assert np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii)


# --- bad input -------------------------------------------------------------------------

# (the ranges of pixels and the other settings: tests/unit/test_settings.py)
@pytest.mark.parametrize("kw,field", [({"neighbourhood": 6}, "neighbourhood"),
                                      ({"bc": "open"}, "bc"), ({"reading": "all"}, "reading")])
def test_bad_input_names_the_field(kw, field):
    args = {"positions": [[0.5, 0.5]], "radii": [0.1], "bc": "periodic", "pixels": 64}
    args.update(kw)
    with pytest.raises(ConfigError, match=field):
        pores.find_pores(**args)


def test_periodic_image_without_mass_is_an_error():
    with pytest.raises(ConfigError, match="no mass"):
        pores.erosion_pores(np.ones((5, 5), np.uint8), 8, "periodic")
