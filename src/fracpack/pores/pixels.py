"""Pixel pores: rasterisation, distance transform and the erosion's readings (section 6).

Conventions
-----------
The box is the unit square; positions and radii are in box units. A packing
is rasterised on ``P x P`` pixels of edge ``eps = 1/P``; pixel ``(iy, ix)``
has its centre at ``((ix + 0.5)/P, (iy + 0.5)/P)`` (arrays are indexed
``[iy, ix]``, rows are y). A pixel is *mass* (0) when its centre lies in a
disk (distance <= radius), otherwise *pore* (1). ``bc="zero"``: everything
outside the square is mass; ``bc="periodic"``: the image wraps.

Erosion (the spec's literal algorithm). At step n = 1, 2, ... every pore
pixel with a mass neighbour becomes mass; a pixel removed at step n none of
whose neighbours is pore after the step is a pore disk of radius ``n*eps``
centred on the pixel. "Neighbour" is the 8-neighbourhood (default) or the
4-neighbourhood, both for "touches" and for "all neighbours are mass".

One-pass form. A pixel is removed at step n exactly when its chessboard
(8-neighbourhood) or city-block (4-neighbourhood) distance transform value
``dt`` -- the distance in pixels to the nearest mass pixel centre in that
metric -- equals n. The transform changes by at most 1 between neighbours,
so "no neighbour is pore after step n" means "no neighbour has dt = n + 1",
i.e. ``dt[p] >= dt[q]`` for every neighbour q: the *non-strict* local maxima
of dt. Plateaus therefore count pixel by pixel, exactly as in the erosion
(a 2 x 2 block of equal maxima gives four pore disks, a ridge of constant
height one disk per ridge pixel). ``erosion_pores_literal`` (:mod:`.literal`)
performs the erosion step by step and is the test reference for ``erosion_pores``.

Choice ``reading`` (config key ``pores.count``) (the spec's parenthesis "an island vanishing" and the
study's wording admit several readings). "pixels" (default, the rule as
written): every pixel above. On a packing, ridges of the distance map
between nearly touching disks are plateaus, so the number of pore disks and
S_pcov, F_p grow about linearly with P. "islands": one pore disk per
connected island (same neighbourhood) that vanishes whole at step n,
centred at the island's centroid -- the regional maxima of the map; its
count stays near that of the continuum pores.
"sequential" (the study's "all its neighbors are zero or have become zero at
the current step" read as a scan): the pixels of step n, fixed at the start of
the step, are removed one by one in row-major order, and a pixel is a pore
disk when every neighbour is zero at that moment (mass before the step, or
removed earlier in it). In the one-pass form: ``dt[p] >= dt[q]`` for the
neighbours q before p in row-major order (by array index, wrapped when
periodic) and ``dt[p] > dt[q]`` for those after it -- local maxima with ties
broken by scan order, a subset of "pixels".

Metric caveat, a property of the spec's algorithm, not of this code: the
8-neighbour erosion front advances as a square, so a circular pore of radius
rho pixels gives a pore disk of radius about rho/sqrt(2) + 1, while an
axis-aligned square gives its inscribed circle; the 4-neighbour front is a
diamond, which gives about rho for a circle. In the continuum the chessboard
value lies between 1/sqrt(2) and 1 times the Euclidean clearance, the
city-block value between 1 and sqrt(2) times it. ``exact_pores`` gives the
Euclidean, pixel-free answer: the local maxima of the clearance, the distance
to the nearest disk and (zero BC) to the nearest of the wall lines x = 0, 1,
y = 0, 1. Near a wall the pixel transform measures to the first mass pixel
centre outside, half a pixel beyond the wall line.
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np
from numba import njit, prange

from ..disks import check_bc
from ..errors import ConfigError
from .metrics import PoreSet, _check_disks, packing_fraction, pore_set

log = logging.getLogger(__name__)

NEIGHBOURHOODS = (8, 4)
#: largest raster edge accepted: the uint16 distance map then takes 2 GiB
MAX_PIXELS = 32768
#: "infinite" distance of a pore pixel before the transform (fits uint16)
_INF = 65535


def _check_neighbourhood(neighbourhood) -> int:
    if neighbourhood not in NEIGHBOURHOODS:
        raise ConfigError(f"neighbourhood = {neighbourhood!r} is not allowed; choose one of "
                          f"{NEIGHBOURHOODS}")
    return int(neighbourhood)


def _raster_edge(pixels) -> int:
    """The raster edge P as an int (its range, 8 <= P <= MAX_PIXELS, is the settings': the
    ``pixels`` of :class:`fracpack.settings.PoreSettings` and ``ErosionSettings``)."""
    return int(pixels)


# ----------------------------------------------------------------------------
# rasterisation
# ----------------------------------------------------------------------------

@njit(cache=True, parallel=True)
def _raster_kernel(out, positions, radii, periodic):
    # Writes 0 (mass) into ``out``; concurrent writes from overlapping disks
    # all store the same value, so the race is harmless.
    P = out.shape[0]
    for k in prange(radii.shape[0]):
        cx = positions[k, 0] * P - 0.5   # centre in pixel-index units
        cy = positions[k, 1] * P - 0.5
        r = radii[k] * P
        r2 = r * r
        iy0 = int(math.ceil(cy - r))
        iy1 = int(math.floor(cy + r))
        for iy in range(iy0, iy1 + 1):
            dy = iy - cy
            h2 = r2 - dy * dy
            if h2 < 0.0:
                continue
            h = math.sqrt(h2)
            ix0 = int(math.ceil(cx - h))
            ix1 = int(math.floor(cx + h))
            if periodic:
                jy = iy % P
                for ix in range(ix0, ix1 + 1):
                    out[jy, ix % P] = 0
            else:
                if iy < 0 or iy >= P:
                    continue
                for ix in range(max(ix0, 0), min(ix1, P - 1) + 1):
                    out[iy, ix] = 0


def rasterize(positions, radii, pixels: int, bc: str = "periodic") -> np.ndarray:
    """Pixel image of a packing: 1 = pore, 0 = mass, by pixel centre.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Disk centres in the unit square (box units).
    radii : ndarray, shape (N,)
        Disk radii in box units.
    pixels : int
        Edge P of the raster, eps = 1/P.
    bc : {"periodic", "zero"}
        Periodic: disks crossing an edge wrap around.

    Returns
    -------
    ndarray, shape (P, P), uint8
        Indexed ``[iy, ix]``; pixel centre ((ix+0.5)/P, (iy+0.5)/P).
    """
    P = _raster_edge(pixels)
    bc = check_bc(bc)
    positions, radii = _check_disks(positions, radii)
    img = np.ones((P, P), dtype=np.uint8)
    _raster_kernel(img, positions, radii, bc == "periodic")
    return img


# ----------------------------------------------------------------------------
# distance transform (chessboard / city-block), Rosenfeld-Pfaltz two passes
# ----------------------------------------------------------------------------

@njit(cache=True, inline="always")
def _relax(best, nb):
    return nb + 1 if nb + 1 < best else best


@njit(cache=True)
def _chamfer_pass(dt, eight, periodic, forward):
    # One raster pass of the sequential (Rosenfeld-Pfaltz) transform with unit
    # weights; a forward and a backward pass are exact for these metrics with
    # walls. Outside the image is mass (0) for walls, the opposite edge for
    # periodic. Edge columns are handled apart so the interior loop has no
    # index arithmetic.
    P = dt.shape[0]
    changed = False
    s = -1 if forward else 1
    for t in range(P):
        iy = t if forward else P - 1 - t
        ya = iy + s
        yin = 0 <= ya < P
        if periodic:
            ya %= P
            yin = True
        row = dt[iy]
        prev = dt[ya] if yin else dt[iy]    # dummy when not yin
        for u in range(P):
            ix = u if forward else P - 1 - u
            v = np.int32(row[ix])
            if v == 0:
                continue
            xb = ix + s
            xl = ix - 1
            xr = ix + 1
            if 0 < ix < P - 1:
                best = _relax(v, np.int32(row[xb]))
                if yin:
                    best = _relax(best, np.int32(prev[ix]))
                    if eight:
                        best = _relax(best, np.int32(prev[xl]))
                        best = _relax(best, np.int32(prev[xr]))
                else:
                    best = 1
            else:
                if periodic:
                    best = _relax(v, np.int32(row[xb % P]))
                    best = _relax(best, np.int32(prev[ix]))
                    if eight:
                        best = _relax(best, np.int32(prev[xl % P]))
                        best = _relax(best, np.int32(prev[xr % P]))
                else:
                    best = 1     # a wall pixel of a wall column touches the outside mass
            if best < v:
                row[ix] = best
                changed = True
    return changed


@njit(cache=True)
def _distance_transform_inplace(dt, eight, periodic):
    # Walls: one forward and one backward pass are exact. Periodic: paths may
    # cross the seams, so repeat the pair until a pair changes nothing (three
    # pairs on dense packings: two to settle, one to confirm).
    passes = 0
    while True:
        c1 = _chamfer_pass(dt, eight, periodic, True)
        c2 = _chamfer_pass(dt, eight, periodic, False)
        passes += 2
        if not periodic or not (c1 or c2):
            break
    return passes


def _as_distance_map(image) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim != 2 or img.shape[0] != img.shape[1] or img.shape[0] < 3:
        raise ConfigError(f"image must be a square 2-d array with edge >= 3, got shape {img.shape}")
    if img.shape[0] > MAX_PIXELS:
        raise ConfigError(f"image edge {img.shape[0]} is outside the allowed range "
                          f"[3, {MAX_PIXELS}]")
    dt = np.where(img != 0, np.uint16(_INF), np.uint16(0)).astype(np.uint16)
    return dt


def distance_transform(image, neighbourhood: int = 8, bc: str = "periodic") -> np.ndarray:
    """Chessboard (8) or city-block (4) distance of each pore pixel to the mass.

    Parameters
    ----------
    image : ndarray, shape (P, P)
        Nonzero = pore, 0 = mass.
    neighbourhood : {8, 4}
    bc : {"periodic", "zero"}
        Zero: outside the image is mass.

    Returns
    -------
    ndarray, shape (P, P), uint16
        0 on mass; on pore pixels the step of the erosion that removes them
        (pixel units). A periodic image without mass is an error.
    """
    eight = _check_neighbourhood(neighbourhood) == 8
    bc = check_bc(bc)
    dt = _as_distance_map(image)
    _transform_checked(dt, eight, bc)
    return dt


def _transform_checked(dt, eight, bc):
    if bc == "periodic" and not (dt == 0).any():
        raise ConfigError("the periodic image has no mass pixel: the erosion never ends")
    _distance_transform_inplace(dt, eight, bc == "periodic")


# ----------------------------------------------------------------------------
# local maxima = the erosion's pore disks
# ----------------------------------------------------------------------------

@njit(cache=True)
def _is_local_max(dt, iy, ix, eight, periodic, sequential):
    # sequential: an equal neighbour later in row-major order (by its array
    # index, wrapped when periodic) is still pore when (iy, ix) is removed.
    P = dt.shape[0]
    v = dt[iy, ix]
    me = iy * P + ix
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy == 0 and dx == 0:
                continue
            if not eight and dy != 0 and dx != 0:
                continue
            y = iy + dy
            x = ix + dx
            if periodic:
                y %= P
                x %= P
            elif y < 0 or y >= P or x < 0 or x >= P:
                continue          # outside is mass, dt = 0 <= v
            w = dt[y, x]
            if w > v or (sequential and w == v and y * P + x > me):
                return False
    return True


@njit(cache=True)
def _is_local_max_interior(dt, iy, ix, eight, sequential):
    # Rows are y: the row above and the left neighbour come earlier in
    # row-major order, the right neighbour and the row below later.
    v = dt[iy, ix]
    if dt[iy - 1, ix] > v or dt[iy, ix - 1] > v:
        return False
    if eight and (dt[iy - 1, ix - 1] > v or dt[iy - 1, ix + 1] > v):
        return False
    # later neighbours: larger, or (sequential) equal and so not yet removed
    u = v - 1 if sequential else v
    if dt[iy + 1, ix] > u or dt[iy, ix + 1] > u:
        return False
    if eight and (dt[iy + 1, ix - 1] > u or dt[iy + 1, ix + 1] > u):
        return False
    return True


@njit(cache=True)
def _row_maxima(dt, iy, eight, periodic, sequential, ys, xs, ns, j, fill):
    # Count (fill=False) or store (fill=True) the maxima of row iy from slot j.
    P = dt.shape[0]
    edge_row = iy == 0 or iy == P - 1
    for ix in range(P):
        if dt[iy, ix] == 0:
            continue
        if edge_row or ix == 0 or ix == P - 1:
            ok = _is_local_max(dt, iy, ix, eight, periodic, sequential)
        else:
            ok = _is_local_max_interior(dt, iy, ix, eight, sequential)
        if ok:
            if fill:
                ys[j] = iy
                xs[j] = ix
                ns[j] = dt[iy, ix]
            j += 1
    return j


@njit(cache=True, parallel=True)
def _local_maxima(dt, eight, periodic, sequential=False):
    # The non-strict local maxima of dt (sequential: with ties broken by
    # row-major order), in row-major order.
    P = dt.shape[0]
    counts = np.zeros(P + 1, dtype=np.int64)
    dummy = np.empty(0, dtype=np.int32)
    for iy in prange(P):
        counts[iy + 1] = _row_maxima(dt, iy, eight, periodic, sequential, dummy, dummy, dummy, 0,
                                     False)
    offsets = np.cumsum(counts)
    K = offsets[P]
    ys = np.empty(K, dtype=np.int32)
    xs = np.empty(K, dtype=np.int32)
    ns = np.empty(K, dtype=np.int32)
    for iy in prange(P):
        _row_maxima(dt, iy, eight, periodic, sequential, ys, xs, ns, offsets[iy], True)
    return ys, xs, ns


_LM_BIT = np.uint16(0x8000)
_VAL_MASK = np.uint16(0x7FFF)


@njit(cache=True)
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True)
def _index_in_row(xs, lo, hi, x):
    # position of column x among the sorted columns xs[lo:hi], or -1
    while lo < hi:
        mid = (lo + hi) // 2
        if xs[mid] < x:
            lo = mid + 1
        else:
            hi = mid
    return lo if lo < xs.shape[0] and xs[lo] == x else -1


@njit(cache=True)
def _islands(dt, ys, xs, ns, eight, periodic):
    # Group the local maxima into plateaus (same value, adjacent) and keep the
    # plateaus none of whose pixels has an equal neighbour that is not a local
    # maximum: exactly the islands that vanish whole at step n. Marks the
    # maxima in bit 15 of dt (values stay below 2**15 since P <= 32768).
    P = dt.shape[0]
    K = ys.shape[0]
    for j in range(K):
        dt[ys[j], xs[j]] |= _LM_BIT
    row_start = np.searchsorted(ys, np.arange(P + 1))
    parent = np.arange(K)
    bad = np.zeros(K, dtype=np.bool_)
    for j in range(K):
        iy, ix, n = ys[j], xs[j], ns[j]
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if (dy == 0 and dx == 0) or (not eight and dy != 0 and dx != 0):
                    continue
                y, x = iy + dy, ix + dx
                if periodic:
                    y %= P
                    x %= P
                elif y < 0 or y >= P or x < 0 or x >= P:
                    continue
                w = dt[y, x]
                if np.int32(w & _VAL_MASK) != n:
                    continue
                if not (w & _LM_BIT):
                    bad[j] = True       # the plateau goes on to higher ground
                elif dy < 0 or (dy == 0 and dx < 0):
                    k = _index_in_row(xs, row_start[y], row_start[y + 1], x)
                    a, b = _find(parent, j), _find(parent, k)
                    if a != b:
                        parent[max(a, b)] = min(a, b)
    for j in range(K):
        dt[ys[j], xs[j]] &= _VAL_MASK
    # per root: badness, pixel count and centroid (unwrapped about the root)
    root = np.empty(K, dtype=np.int64)
    for j in range(K):
        root[j] = _find(parent, j)
        if bad[j]:
            bad[root[j]] = True
    cnt = np.zeros(K, dtype=np.int64)
    sy = np.zeros(K)
    sx = np.zeros(K)
    for j in range(K):
        r = root[j]
        ddy = ys[j] - ys[r]
        ddx = xs[j] - xs[r]
        if periodic:
            ddy = (ddy + P // 2) % P - P // 2
            ddx = (ddx + P // 2) % P - P // 2
        cnt[r] += 1
        sy[r] += ddy
        sx[r] += ddx
    M = 0
    for j in range(K):
        if root[j] == j and not bad[j]:
            M += 1
    oy = np.empty(M)
    ox = np.empty(M)
    on = np.empty(M, dtype=np.int32)
    m = 0
    for j in range(K):
        if root[j] == j and not bad[j]:
            oy[m] = ys[j] + sy[j] / cnt[j]
            ox[m] = xs[j] + sx[j] / cnt[j]
            if periodic:
                oy[m] %= P
                ox[m] %= P
            on[m] = ns[j]
            m += 1
    return oy, ox, on


COUNTS = ("pixels", "islands", "sequential")
#: every pore reading: the erosion's (:data:`COUNTS`) and the exact continuum pores
READINGS = COUNTS + ("exact",)


def _check_reading(reading) -> str:
    if reading not in COUNTS:
        raise ConfigError(f"reading = {reading!r} is not allowed; choose one of {COUNTS}")
    return reading


def _pores_of_map(dt, eight, periodic, reading):
    ys, xs, ns = _local_maxima(dt, eight, periodic, reading == "sequential")
    if reading == "islands":
        return _islands(dt, ys, xs, ns, eight, periodic)
    return ys.astype(np.float64), xs.astype(np.float64), ns


def erosion_pores(image, neighbourhood: int = 8, bc: str = "periodic", reading: str = "pixels"):
    """The erosion's pore disks of an image, in one pass.

    Parameters
    ----------
    image : ndarray, shape (P, P)
        Nonzero = pore, 0 = mass.
    neighbourhood : {8, 4}
    bc : {"periodic", "zero"}
    reading : {"pixels", "islands", "sequential"}
        "pixels" (the spec's rule read pixel by pixel): every removed pixel
        with no pore neighbour left is a pore disk, so a plateau gives one
        disk per pixel. "islands": one disk per connected island that
        vanishes whole at a step, at the island's centroid. "sequential":
        the step's pixels are removed one by one in row-major order, and a
        pixel is a pore disk when no neighbour is pore at that moment, so a
        plateau gives one disk per pixel with no equal neighbour after it
        (a straight ridge one disk, at its last pixel).

    Returns
    -------
    y, x : ndarray, shape (K,), float64
        Pore centres in pixel-index units (pixel (iy, ix) is at (iy, ix));
        ordered by the island's first pixel in row-major order.
    n : ndarray, shape (K,), int32
        Radii in pixels (the erosion step).
    """
    eight = _check_neighbourhood(neighbourhood) == 8
    bc = check_bc(bc)
    reading = _check_reading(reading)
    dt = _as_distance_map(image)
    _transform_checked(dt, eight, bc)
    return _pores_of_map(dt, eight, bc == "periodic", reading)


# ----------------------------------------------------------------------------
# a packing's erosion pores
# ----------------------------------------------------------------------------

def find_pores(positions, radii, bc: str = "periodic", pixels: int = 2048,
               neighbourhood: int = 8, reading: str = "pixels") -> PoreSet:
    """The erosion pores of a packing (section 6), rasterised at ``pixels``.

    The packing is rasterised straight into a uint16 distance map (2 bytes
    a pixel, the only P x P array), transformed in place and scanned for the
    non-strict local maxima.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Disk centres in the unit square.
    radii : ndarray, shape (N,)
        Disk radii, box units.
    bc : {"periodic", "zero"}
    pixels : int
        Raster edge P, 8 <= P <= 32768 (eps = 1/P).
    neighbourhood : {8, 4}
    reading : {"pixels", "islands", "sequential"}
        See :func:`erosion_pores`.

    Returns
    -------
    PoreSet
        Pore centres (pixel centres, or island centroids), radii n/P.
    """
    P = _raster_edge(pixels)
    bc = check_bc(bc)
    eight = _check_neighbourhood(neighbourhood) == 8
    reading = _check_reading(reading)
    positions, radii = _check_disks(positions, radii)
    packing_fraction(radii)               # checked before the P x P work
    t0 = time.perf_counter()
    dt = np.full((P, P), _INF, dtype=np.uint16)
    _raster_kernel(dt, positions, radii, bc == "periodic")
    t1 = time.perf_counter()
    _transform_checked(dt, eight, bc)
    t2 = time.perf_counter()
    y, x, n = _pores_of_map(dt, eight, bc == "periodic", reading)
    del dt
    log.info("pores: raster %.2f s, distance transform %.2f s, maxima %.2f s",
             t1 - t0, t2 - t1, time.perf_counter() - t2)
    centers = np.column_stack([(x + 0.5) / P, (y + 0.5) / P])
    if bc == "periodic":            # an island centroid within half a pixel of the seam
        centers %= 1.0
    log.info("pores: P=%d neighbourhood=%d bc=%s reading=%s: %d pore disks", P, neighbourhood,
             bc, reading, len(n))
    return pore_set(centers, n / P, radii, pixels=P, neighbourhood=neighbourhood, bc=bc,
                    reading=reading)
