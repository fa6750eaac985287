"""The DT placement: random sequential addition with a triangulation gap finder, :func:`pack`.

The method, and what it guarantees: :mod:`fracpack.dt`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from tqdm.auto import tqdm

from ..errors import ConfigError, PackingFailed
from ..packing import Packing
from ..resources import check_memory as _check_memory
from ..resources import memory_limit, size_text
from .grid import MAX_LEVEL, _grid, _grid_cells, _grid_insert, _grid_insert_all, _overlaps
from .triangulation import DiskTriangulation, _triangulate

#: the package's logger (its messages read "fracpack.dt" as they did before the split)
log = logging.getLogger("fracpack.dt")

#: relative slack of the contact distances of ``placement="contact"``
CONTACT_SLACK = 1e-10

_BATCH_DONE, _STUCK, _NO_GAP = 0, 1, 2

#: consecutive rejected candidates for one disk before the triangulation is rebuilt, and on
#: a fresh one before the target is declared unreachable (the default of :func:`pack`)
MAX_FAILURES = 200_000
#: peak bytes per disk of :func:`pack` besides its cell grid: positions, radii, grid links
#: and the triangulation of the placed disks with their images (measured: 1.2 kB at
#: N = 1e5, zero BC, R/a = 100; with a margin)
BYTES_PER_DISK = 1600


@dataclass
class DTStats:
    """What a DT run did: counts and timings.

    ``log`` has one row per triangulation: (placed before, placed after,
    candidate triangles, candidates drawn, triangulation s, placement s).
    """

    triangulations: int = 0
    attempts: int = 0
    triangulation_seconds: float = 0.0
    placement_seconds: float = 0.0
    wall_seconds: float = 0.0
    log: list = field(default_factory=list)
    #: sampler "cells": candidates drawn by each disk, and the cells made
    per_disk: np.ndarray | None = None
    cells: int = 0
    #: sampler "cells": its counters (draws on dead cells, on cells too tight for the disk,
    #: rejected points, ...; :func:`fracpack.dt.cell_sampler.place_cells`)
    cell_info: np.ndarray | None = None


# ---------------------------------------------------------------- kernels


@njit(cache=True)
def _tangent_clearance(x1, y1, r1, x2, y2, r2, x3, y3, r3):
    """Largest t with a point inside the triangle at clearance t from all three disks.

    Solves |p - c_i| = r_i + t; returns -inf when no solution lies inside.
    """
    ax, ay, bx, by = x2 - x1, y2 - y1, x3 - x1, y3 - y1
    det = ax * by - ay * bx
    if det == 0.0:
        return -np.inf
    e2, e3 = r2 - r1, r3 - r1
    b2 = 0.5 * (ax * ax + ay * ay - e2 * (r2 + r1))
    b3 = 0.5 * (bx * bx + by * by - e3 * (r3 + r1))
    # q = p - c1 = Q0 - t * Q1 from the two linear equations
    q0x = (by * b2 - ay * b3) / det
    q0y = (-bx * b2 + ax * b3) / det
    q1x = (by * e2 - ay * e3) / det
    q1y = (-bx * e2 + ax * e3) / det
    qa = q1x * q1x + q1y * q1y - 1.0
    qb = -2.0 * (q0x * q1x + q0y * q1y + r1)
    qc = q0x * q0x + q0y * q0y - r1 * r1
    best = -np.inf
    roots = np.empty(2)
    nroots = 0
    if abs(qa) < 1e-14:
        if qb != 0.0:
            roots[0] = -qc / qb
            nroots = 1
    else:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            s = np.sqrt(disc)
            roots[0] = (-qb + s) / (2.0 * qa)
            roots[1] = (-qb - s) / (2.0 * qa)
            nroots = 2
    rmin = min(r1, min(r2, r3))
    for k in range(nroots):
        t = roots[k]
        if t + rmin < 0.0 or t <= best:
            continue
        qx = q0x - t * q1x
        qy = q0y - t * q1y
        # barycentric coordinates of q in the triangle (0, b-a, c-a)
        u = (qx * by - qy * bx) / det
        v = (ax * qy - ay * qx) / det
        tol = 1e-9
        if u >= -tol and v >= -tol and u + v <= 1.0 + tol:
            best = t
    return best


@njit(cache=True)
def _triangle_bounds(txy, tr, zero_bc):
    """Upper bound of the clearance in each triangle.

    Triangles that miss the unit square get -inf.
    """
    k = txy.shape[0]
    g = np.empty(k)
    for t in range(k):
        x1, y1, x2, y2, x3, y3 = txy[t, 0], txy[t, 1], txy[t, 2], txy[t, 3], txy[t, 4], txy[t, 5]
        r1, r2, r3 = tr[t, 0], tr[t, 1], tr[t, 2]
        xmin = min(x1, min(x2, x3))
        xmax = max(x1, max(x2, x3))
        ymin = min(y1, min(y2, y3))
        ymax = max(y1, max(y2, y3))
        if xmax < 0.0 or xmin > 1.0 or ymax < 0.0 or ymin > 1.0:
            g[t] = -np.inf
            continue
        e12 = 0.5 * (np.hypot(x2 - x1, y2 - y1) - r1 - r2)
        e23 = 0.5 * (np.hypot(x3 - x2, y3 - y2) - r2 - r3)
        e13 = 0.5 * (np.hypot(x3 - x1, y3 - y1) - r1 - r3)
        best = max(e12, max(e23, e13))
        best = max(best, _tangent_clearance(x1, y1, r1, x2, y2, r2, x3, y3, r3))
        if zero_bc:
            wall = min(min(1.0, xmax), 1.0 - max(0.0, xmin))
            wall = min(wall, min(min(1.0, ymax), 1.0 - max(0.0, ymin)))
            best = min(best, wall)
        # slack so that rounding never turns the bound into an underestimate
        g[t] = best + 1e-9 * abs(best) + 1e-15
    return g


@njit(cache=True)
def _barycentric(x, y, txy, t):
    """(u, v): (x, y) = c_1 + u (c_2 - c_1) + v (c_3 - c_1) for triangle t's corners c_i;
    (-1, -1), outside, for a degenerate triangle."""
    x1, y1 = txy[t, 0], txy[t, 1]
    ax, ay = txy[t, 2] - x1, txy[t, 3] - y1
    bx, by = txy[t, 4] - x1, txy[t, 5] - y1
    det = ax * by - ay * bx
    if det == 0.0:
        return -1.0, -1.0
    qx, qy = x - x1, y - y1
    return (qx * by - qy * bx) / det, (ax * qy - ay * qx) / det


@njit(cache=True)
def _in_free_region(x, y, txy, tr, t, s_add):
    """Is (x, y) in triangle t and at least r_i + s_add from its three vertex centres?

    Tolerances err on the inclusive side: the box built from such points must
    contain the whole free region.
    """
    u, v = _barycentric(x, y, txy, t)
    tol = 1e-9
    if u < -tol or v < -tol or u + v > 1.0 + tol:
        return False
    for i in range(3):
        s = (tr[t, i] + s_add) * (1.0 - 1e-9)
        dx = x - txy[t, 2 * i]
        dy = y - txy[t, 2 * i + 1]
        if dx * dx + dy * dy < s * s:
            return False
    return True


@njit(cache=True)
def _in_triangle_clear(x, y, rho, t, txy, tr):
    """Is (x, y) in triangle t and clear of its three vertex disks (for radius rho)?"""
    u, v = _barycentric(x, y, txy, t)
    if u < 0.0 or v < 0.0 or u + v > 1.0:
        return False
    for i in range(3):
        ddx = x - txy[t, 2 * i]
        ddy = y - txy[t, 2 * i + 1]
        s = rho + tr[t, i]
        if ddx * ddx + ddy * ddy < s * s:
            return False
    return True


@njit(cache=True)
def _circle_crossings(cx, cy, s, ox, oy, so):
    """Crossing points of the circles (c, s) and (o, so): (found, x1, y1, x2, y2).

    (x1, y1) lies to the left of the direction c -> o, (x2, y2) to the right.
    """
    dx, dy = ox - cx, oy - cy
    d = np.hypot(dx, dy)
    if d == 0.0 or d > s + so or d < abs(s - so):
        return False, 0.0, 0.0, 0.0, 0.0
    along = (d * d + s * s - so * so) / (2.0 * d)
    h = np.sqrt(max(0.0, s * s - along * along))
    mx, my = cx + along * dx / d, cy + along * dy / d
    return True, mx - h * dy / d, my + h * dx / d, mx + h * dy / d, my - h * dx / d


@njit(cache=True)
def _line_circle(px, py, dx, dy, cx, cy, s):
    """Where the line p + lam d crosses the circle (c, s): (found, lam_minus, lam_plus)."""
    fx, fy = px - cx, py - cy
    qa = dx * dx + dy * dy
    qb = 2.0 * (fx * dx + fy * dy)
    qc = fx * fx + fy * fy - s * s
    disc = qb * qb - 4.0 * qa * qc
    if qa > 0.0 and disc >= 0.0:
        sq = np.sqrt(disc)
        return True, (-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)
    return False, 0.0, 0.0


@njit(cache=True)
def _axis_extremes(cand, nc, cx, cy, s):
    """The circle (c, s)'s leftmost, rightmost, lowest and highest points into cand[nc:];
    returns nc + 4."""
    cand[nc, 0], cand[nc, 1] = cx + s, cy
    cand[nc + 1, 0], cand[nc + 1, 1] = cx - s, cy
    cand[nc + 2, 0], cand[nc + 2, 1] = cx, cy + s
    cand[nc + 3, 0], cand[nc + 3, 1] = cx, cy - s
    return nc + 4


@njit(cache=True)
def _corner_crossings(txy, tr, t, rho, out):
    """The crossings of triangle t's enlarged corner circles (radius r_i + rho about each
    vertex centre) with t's edges and with each other, into out[:n] (at most 24 points,
    in a fixed order); returns n. The free region's corners are among them (the ones
    :func:`_in_free_region` accepts)."""
    n = 0
    for i in range(3):
        cx, cy = txy[t, 2 * i], txy[t, 2 * i + 1]
        s = tr[t, i] + rho
        for e in range(3):
            px, py = txy[t, 2 * e], txy[t, 2 * e + 1]
            f = (e + 1) % 3
            dx, dy = txy[t, 2 * f] - px, txy[t, 2 * f + 1] - py
            found, lam0, lam1 = _line_circle(px, py, dx, dy, cx, cy, s)
            if found:
                for lam in (lam0, lam1):
                    if 0.0 <= lam <= 1.0:
                        out[n, 0], out[n, 1] = px + lam * dx, py + lam * dy
                        n += 1
        for j in range(i + 1, 3):
            found, x1, y1, x2, y2 = _circle_crossings(
                cx, cy, s, txy[t, 2 * j], txy[t, 2 * j + 1], tr[t, j] + rho)
            if found:
                out[n, 0], out[n, 1] = x1, y1
                out[n + 1, 0], out[n + 1, 1] = x2, y2
                n += 2
    return n


@njit(cache=True)
def _free_box(txy, tr, t, rho, zero_bc, cand):
    """Bounding box of the free region for radius ``rho`` in triangle t: (x0, y0, width,
    height), width 0 where the region is empty; ``cand`` (48, 2) is scratch.

    The free region of a triangle is the part of it at distance >= r_i + rho
    from each vertex centre. Its extreme points are among the crossings of
    the enlarged vertex circles with the edges and with each other and the
    circles' own axis extremes, so the box of those candidates that lie in
    the region is exact. Boxes are clipped to where a centre may lie in the
    square.
    """
    lo, hi = (rho, 1.0 - rho) if zero_bc else (0.0, 1.0)
    nc = _corner_crossings(txy, tr, t, rho, cand)
    for i in range(3):
        nc = _axis_extremes(cand, nc, txy[t, 2 * i], txy[t, 2 * i + 1], tr[t, i] + rho)
    x0, x1, y0, y1 = np.inf, -np.inf, np.inf, -np.inf
    for c in range(nc):
        x, y = cand[c, 0], cand[c, 1]
        if _in_free_region(x, y, txy, tr, t, rho):
            x0, x1 = min(x0, x), max(x1, x)
            y0, y1 = min(y0, y), max(y1, y)
    if x1 < x0:
        return 0.0, 0.0, 0.0, 0.0
    pad = 1e-9 * max(x1 - x0, y1 - y0) + 1e-15
    x0, x1 = max(lo, x0 - pad), min(hi, x1 + pad)
    y0, y1 = max(lo, y0 - pad), min(hi, y1 + pad)
    if x1 > x0 and y1 > y0:
        return x0, y0, x1 - x0, y1 - y0
    return 0.0, 0.0, 0.0, 0.0


@njit(cache=True)
def _free_boxes(txy, tr, count, rho, zero_bc):
    """:func:`_free_box` of triangles 0..count-1: (count, 4)."""
    box = np.zeros((count, 4))
    cand = np.empty((48, 2))
    for t in range(count):
        box[t, 0], box[t, 1], box[t, 2], box[t, 3] = _free_box(txy, tr, t, rho, zero_bc, cand)
    return box


@njit(cache=True)
def _two_disk_contact(xi, yi, ri, xj, yj, rj, xm, ym, rho):
    """Centre of a disk of radius rho touching disks i and j, on the side of point m.

    Returns (found, x, y). The contact distances carry the relative slack
    CONTACT_SLACK, so that rounding never turns a contact into an overlap.
    """
    found, x1, y1, x2, y2 = _circle_crossings(xi, yi, (ri + rho) * (1.0 + CONTACT_SLACK),
                                              xj, yj, (rj + rho) * (1.0 + CONTACT_SLACK))
    if not found:
        return False, 0.0, 0.0
    if (xm - xi) * (yi - yj) + (ym - yi) * (xj - xi) > 0.0:  # m left of i -> j
        return True, x1, y1
    return True, x2, y2


@njit(cache=True)
def _into_box(x, y, rho, periodic):
    """(ok, x, y): a centre wrapped onto the torus, or (walls) whether the disk fits inside."""
    if periodic:
        return True, x - np.floor(x), y - np.floor(y)
    return rho <= x <= 1.0 - rho and rho <= y <= 1.0 - rho, x, y


@njit(cache=True)
def _uniform_candidate(rect, t, txy, tr, rho, periodic, rng):
    """A uniform point of the rectangle (x0, y0, width, height) ``rect`` (triangle t's free
    box or one of its cells); (ok, x, y), ok when it lies in triangle t, inside the walls
    and clear of the three vertex disks."""
    x = rect[0] + rng.random() * rect[2]
    y = rect[1] + rng.random() * rect[3]
    if periodic:
        if x >= 1.0 or y >= 1.0:
            return False, x, y
    elif x < rho or x > 1.0 - rho or y < rho or y > 1.0 - rho:
        return False, x, y
    return _in_triangle_clear(x, y, rho, t, txy, tr), x, y


@njit(cache=True)
def _slide_to_contact(x, y, rho, t, txy, tr, pos, rad, ncell, offset, head, nxt, periodic):
    """Move a clear point towards the nearest vertex disk of triangle t until contact.

    The other vertex disks keep a clearance >= 0 (their clearance was at least
    the distance moved); the move is dropped if it meets a wall or another disk.
    """
    best, near = np.inf, 0
    for i in range(3):
        if tr[t, i] == 0.0:  # a far corner point, not a disk
            continue
        c = np.hypot(x - txy[t, 2 * i], y - txy[t, 2 * i + 1]) - tr[t, i] - rho
        if c < best:
            best, near = c, i
    dx, dy = txy[t, 2 * near] - x, txy[t, 2 * near + 1] - y
    d = np.hypot(dx, dy)
    step = best - (tr[t, near] + rho) * CONTACT_SLACK
    if not np.isfinite(step) or step <= 0.0 or d == 0.0:
        return x, y
    inside, xs, ys = _into_box(x + step * dx / d, y + step * dy / d, rho, periodic)
    if not inside or _overlaps(xs, ys, rho, pos, rad, ncell, offset, head, nxt, periodic):
        return x, y
    return xs, ys


@njit(cache=True)
def _place(pos, rad, level_of, start, stop, txy, tr, neg_g_sorted, box, cum_area,
           ncell, offset, head, nxt, periodic, contact, max_failures, rng):
    """Place disks start..stop-1 with the current triangles and their free boxes.

    A triangle is drawn with probability proportional to its box area.
    ``contact=False``: a uniform point in the box is kept only if it lies in
    the triangle, clear of the vertex disks and, finally, of every placed
    disk; box density is the same everywhere, so accepted points are uniform
    over the admissible region. ``contact=True``: the disk is put where it
    touches two vertex disks of the triangle (the three pairs in random
    order, first clear one kept); where no pair admits such a point (the
    first disks, a small disk in a wide gap) the uniform point is slid
    towards the nearest vertex disk until it touches it. Returns (status,
    placed_until, attempts).
    """
    attempts = 0
    k = start
    while k < stop:
        rho = rad[k]
        # candidates: the prefix of triangles (sorted by bound, descending) with g >= rho
        nc = np.searchsorted(neg_g_sorted, -rho, side="right")
        if nc == 0 or cum_area[nc - 1] == 0.0:
            return _NO_GAP, k, attempts
        total = cum_area[nc - 1]
        fails = 0
        while True:
            if fails >= max_failures:
                return _STUCK, k, attempts
            attempts += 1
            fails += 1
            t = np.searchsorted(cum_area, rng.random() * total, side="right")
            if t >= nc:
                t = nc - 1
            ok = False
            touching = False
            if contact:
                first = int(rng.random() * 3.0)
                for e in range(3):
                    i = (first + e) % 3
                    j = (i + 1) % 3
                    m = (i + 2) % 3
                    found, x, y = _two_disk_contact(
                        txy[t, 2 * i], txy[t, 2 * i + 1], tr[t, i],
                        txy[t, 2 * j], txy[t, 2 * j + 1], tr[t, j],
                        txy[t, 2 * m], txy[t, 2 * m + 1], rho)
                    if not found:
                        continue
                    touching = True
                    inside, x, y = _into_box(x, y, rho, periodic)
                    if not inside:
                        continue
                    if not _overlaps(x, y, rho, pos, rad, ncell, offset, head, nxt, periodic):
                        ok = True
                        break
            if not touching:
                ok, x, y = _uniform_candidate(box[t], t, txy, tr, rho, periodic, rng)
                ok = ok and not _overlaps(x, y, rho, pos, rad, ncell, offset, head, nxt,
                                          periodic)
                if ok and contact:
                    x, y = _slide_to_contact(x, y, rho, t, txy, tr, pos, rad, ncell, offset,
                                             head, nxt, periodic)
            if not ok:
                continue
            pos[k, 0] = x
            pos[k, 1] = y
            _grid_insert(k, x, y, level_of[k], ncell, offset, head, nxt)
            break
        k += 1
    return _BATCH_DONE, k, attempts


# ---------------------------------------------------------------- driver


def memory_estimate(N, R=None, a=None) -> int:
    """Peak bytes of :func:`pack` for N disks of radii R (largest) to a (smallest), box units.

    ``BYTES_PER_DISK`` per disk and 8 bytes per cell of the cell grid; without R and a, the
    disks alone (the grid is known once the disk set is).
    """
    if R is None:
        return int(N) * BYTES_PER_DISK
    nlev = min(int(np.floor(np.log2(R / a))), MAX_LEVEL) + 1
    cells = int(np.sum(_grid_cells(R, nlev).astype(float) ** 2))
    return int(N) * BYTES_PER_DISK + 8 * cells


def check_memory(N, R=None, a=None) -> None:
    """Refuse a packing of N disks (radii R to a) that cannot fit this machine's memory."""
    estimate = memory_estimate(N, R, a)
    grid = estimate - int(N) * BYTES_PER_DISK
    largest = max(0, (memory_limit() - grid) // BYTES_PER_DISK)
    detail = f"{BYTES_PER_DISK} B a disk" + (f" and a {size_text(grid)} cell grid" if grid else "")
    _check_memory(f"N = {int(N)}", estimate, detail,
                  f"N must be at most about {largest:.3g} here")


def pack(radii, bc, rng, *, rebuild_fraction=0.5, max_failures=MAX_FAILURES,
         triangulation="power", placement="uniform", progress=False, attrs=None,
         placed_positions=None, sampler="cells"):
    """Pack disks one at a time, largest first: RSA, or contact addition.

    Parameters
    ----------
    radii : array_like, shape (N,)
        Radii in box units, descending (as from :func:`fracpack.disks.power_law_disks`).
    bc : {"zero", "periodic"}
        Hard walls or the unit torus.
    rng : numpy.random.Generator
        The only source of randomness: the same generator state gives the
        same bits.
    rebuild_fraction : float
        Re-triangulate when the number of placed disks has grown by this
        fraction (at least 64 disks); ``sampler="cells"`` grows its triangulation
        by the new disks instead (:class:`~fracpack.dt.triangulation.DiskTriangulation`).
    max_failures : int
        Consecutive rejected candidates for one disk after which the
        triangulation is rebuilt; on a fresh triangulation, after which the
        target is declared unreachable.
    triangulation : {"power", "delaunay"}
        Power (weighted Delaunay) or plain Delaunay triangulation of centres.
    placement : {"uniform", "contact"}
        Where in a drawn gap the disk goes: ``uniform``, a uniform admissible
        point (RSA, the default); ``contact``, touching two disks of the
        drawn triangle (sequential contact addition: denser locally, not RSA
        statistics; see :mod:`fracpack.dt`).
    progress : bool
        Show a tqdm progress bar.
    attrs : dict, optional
        Extra attributes stored with the packing.
    placed_positions : ndarray, shape (j, 2), optional
        Centres of disks 0..j-1, already placed (they must not overlap with these
        radii: e.g. a failed packing's :attr:`PackingFailed.positions` with the radii
        shrunk); the packing goes on from disk j.
    sampler : {"cells", "boxes"}
        How ``placement="uniform"`` draws its candidates: ``cells`` (the default), the
        refined cells of :mod:`fracpack.dt.cell_sampler` (a disk fails when its admissible
        region is empty, decided exactly); ``boxes``, uniform points of the triangles'
        free boxes (the same statistics, other bits; a disk fails after ``max_failures``
        rejections in a row on a fresh triangulation).

    Returns
    -------
    packing : Packing
        Positions (N, 2) in [0, 1)^2 and radii (N,).
    stats : DTStats

    Raises
    ------
    PackingFailed
        When some disk finds no place (the message says how many were placed
        and which radius failed).
    """
    rad = np.ascontiguousarray(radii, dtype=np.float64)
    # the options' ranges are checked where they are set (fracpack.settings.DTSettings)
    assert bc in ("zero", "periodic") and triangulation in ("power", "delaunay") and \
        placement in ("uniform", "contact") and sampler in ("boxes", "cells"), \
        (bc, triangulation, placement, sampler)
    if rad.ndim != 1 or len(rad) == 0 or np.any(rad <= 0):
        raise ConfigError("radii must be a non-empty 1-d array of positive numbers")
    if np.any(np.diff(rad) > 0):
        raise ConfigError("radii must be sorted in descending order (largest is placed first)")
    if rad[0] >= 0.5:
        raise ConfigError(f"largest radius {rad[0]:.4g} must be < 0.5 of the box")
    n_total = len(rad)
    check_memory(n_total, rad[0], rad[-1])
    periodic = bc == "periodic"
    cells = sampler == "cells" and placement == "uniform"
    pos = np.zeros((n_total, 2))
    level_of, ncell, offset, head, nxt = _grid(rad)
    stats = DTStats()
    if cells:
        from . import cell_sampler

        stats.per_disk = np.zeros(n_total, dtype=np.int64)
        stats.cell_info = np.zeros(12, dtype=np.int64)
        level_r = cell_sampler.level_radii(rad[0], ncell)
        # triangulated once, then grown by each batch's disks (issue 28: the rebuilds were
        # half of a packing's time)
        mesh = DiskTriangulation(bc, triangulation, n_total + n_total // 4)
        bound = np.zeros(0)  # g of each triangle slot of the mesh
        dead = np.zeros(0)  # the radius above which each slot is proven empty (inf: not)
    t_start = time.perf_counter()
    placed = 0
    if placed_positions is not None:
        placed = len(placed_positions)
        pos[:placed] = placed_positions
        _grid_insert_all(pos, level_of, placed, ncell, offset, head, nxt)
    bar = tqdm(total=n_total, disable=not progress, unit="disk", desc=f"DT {bc}")
    while placed < n_total:
        t0 = time.perf_counter()
        stop = min(n_total, placed + max(64, int(rebuild_fraction * placed)))
        if cells:
            slots, txy, tr, new = mesh.update(pos[:placed], rad[:placed])
            # the bounds of the triangles that the batch's disks left as they were are kept
            if len(bound) < mesh.mesh.nt:
                bound = np.resize(bound, 2 * mesh.mesh.nt)
                dead = np.resize(dead, 2 * mesh.mesh.nt)
            bound[slots[new]] = _triangle_bounds(txy[new], tr[new], not periodic)
            dead[slots[new]] = np.inf
            g = bound[slots]
            # the sampler never reads a triangle with g below the batch's smallest radius:
            # sorted are only the others (a stable sort: the same order as sorting them all)
            order = np.flatnonzero(g >= rad[stop - 1])
            order = order[np.argsort(-g[order], kind="stable")]
        else:
            txy, tr = _triangulate(pos[:placed], rad[:placed], bc, triangulation)
            g = _triangle_bounds(txy, tr, not periodic)
            order = np.argsort(-g, kind="stable")
            order = order[np.isfinite(g[order])]
        txy, tr = txy[order], tr[order]
        neg_g = -g[order]
        # every disk of this batch is at least as large as the last one
        count = int(np.searchsorted(neg_g, -rad[stop - 1], side="right"))
        if cells:
            t1 = time.perf_counter()
            dead_sorted = dead[slots[order]]
            status, new_placed, attempts, made = cell_sampler.place_batch(
                pos, rad, level_of, placed, stop, txy, tr, neg_g, ncell, offset, head, nxt,
                level_r, periodic, int(max_failures), rng, stats.per_disk, stats.cell_info,
                dead_sorted)
            dead[slots[order]] = dead_sorted
            stats.cells += made
        else:
            box = _free_boxes(txy, tr, count, rad[stop - 1], not periodic)
            t1 = time.perf_counter()
            cum_area = np.cumsum(box[:, 2] * box[:, 3])
            status, new_placed, attempts = _place(
                pos, rad, level_of, placed, stop, txy, tr, neg_g, box, cum_area, ncell,
                offset, head, nxt, periodic, placement == "contact", int(max_failures), rng)
        t2 = time.perf_counter()
        stats.triangulations += 1
        stats.attempts += attempts
        stats.triangulation_seconds += t1 - t0
        stats.placement_seconds += t2 - t1
        fresh = new_placed == placed
        stats.log.append((placed, new_placed, len(order), attempts, t1 - t0, t2 - t1))
        log.debug("triangulation %d: %d candidate triangles, placed %d -> %d in %d attempts",
                  stats.triangulations, len(order), placed, new_placed, attempts)
        bar.update(new_placed - placed)
        placed = new_placed
        # the cell sampler's EMPTY is exact: a fresh triangulation would not change it
        if (status in (_STUCK, _NO_GAP) and fresh) or (cells and status == cell_sampler.EMPTY):
            bar.close()
            why = ("no gap of the triangulation can hold it" if status == _NO_GAP else
                   "its admissible region is empty" if status != _STUCK else
                   f"{max_failures} consecutive random candidates overlapped")
            stats.wall_seconds = time.perf_counter() - t_start
            err = PackingFailed(
                f"target not reachable: placed {placed} of {n_total} disks; disk {placed} "
                f"(radius {rad[placed]:.6g}, {rad[placed] / rad[-1]:.4g} a) failed: {why}; "
                f"{n_total - placed} disks left", placed=placed, radius=float(rad[placed]),
                positions=pos[:placed].copy())
            err.stats = stats
            raise err
    bar.close()
    stats.wall_seconds = time.perf_counter() - t_start
    meta = {"protocol": "dt", "bc": bc, "triangulation": triangulation, "placement": placement,
            "rebuild_fraction": rebuild_fraction, "max_failures": int(max_failures),
            "triangulations": stats.triangulations, "attempts": stats.attempts}
    if placement == "uniform":  # the contact placement draws no candidates to sample
        meta["sampler"] = sampler
    meta.update(attrs or {})
    return Packing(positions=pos, radii=rad.copy(), attrs=meta), stats
