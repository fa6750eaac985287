"""DT protocol: random sequential addition with a triangulation gap finder.

Disks are placed one at a time, largest first, each at a uniformly random
position among those where it overlaps nothing (random sequential addition,
RSA; docs/methods.md section 2). Box: the unit square, radii and positions in box
units. ``bc = "zero"``: every disk lies wholly inside the square;
``bc = "periodic"``: the unit torus.

How the gaps are found (the spec's "choice", kept exact):

* Every so often the placed centres are triangulated: a power (weighted
  Delaunay) triangulation by default, the plain Delaunay one as an option,
  with image disks beyond the walls (periodic: translated copies; zero BC:
  mirror images, which are never closer to an inside point than the wall)
  and four far corner points so that the square is covered.
* For each triangle T an upper bound g_T of max_{p in T} min_i(|p-c_i|-r_i)
  over its three vertex disks: the maximum lies on an edge, where it is at
  most (d_ij - r_i - r_j)/2, or at the interior point tangent to all three
  disks, which is solved for exactly; for zero BC also the largest wall
  distance in T.
* For the smallest radius rho of the coming batch, each triangle with
  g_T >= rho gets the exact bounding box of its free region (the part of T
  at least r_i + rho from each vertex centre).
* Disk k draws a triangle with g_T >= r_k with probability proportional to
  its box area and a uniform point in the box; it accepts the point if it
  lies in T and the disk there overlaps no placed disk (an exact test on a
  multi-level cell grid that holds every disk, including those placed since
  the last triangulation).

Because g_T and the boxes bound the admissible region from outside and every
box is sampled with the same density, accepted points are uniform over the
admissible region: the statistics are those of RSA. The triangulation is
rebuilt when the number of disks has grown by a fixed fraction (O(log N)
rebuilds, O(N log N) in all) or when the sampler keeps failing.

That is ``placement="uniform"``, the default. The study's own rule is
unpublished; ``placement="contact"`` is the other common reading of "put the
disk into a Delaunay gap": the disk touches two vertex disks of the drawn
triangle (sequential contact addition, as in geometric packing generators).
It makes contacts where RSA leaves gaps of order a between small disks,
which raises M(r) at r of a few a. It is not RSA: the statistics are those
of the rule.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.spatial import ConvexHull, Delaunay
from tqdm.auto import tqdm

from .disks import ConfigError, check_bc
from .geometry import disk_square_overlap
from .io import Packing
from .resources import check_memory as _check_memory
from .resources import memory_limit, size_text
from .settings import PLACEMENTS, TRIANGULATIONS, DTSettings, TrimSettings  # noqa: F401 (re-exported)

log = logging.getLogger(__name__)

#: relative slack of the contact distances of ``placement="contact"``
CONTACT_SLACK = 1e-10

_BATCH_DONE, _STUCK, _NO_GAP = 0, 1, 2

#: levels of the cell grid beyond the first, at most (radii below R / 2^MAX_LEVEL share one)
MAX_LEVEL = 60
#: cells per side of one level of the cell grid, at most
MAX_CELLS = 1 << 14
#: max_failures of the continued packings that guess phi_policy highest's phi, as a
#: fraction of the packing's: a failure burns max_failures candidates (twice, on a stale
#: and a fresh triangulation), which dominated the guess's cost
CONTINUED_FAILURES = 0.1
#: fewest disks a trimmed packing may keep without a warning
MIN_TRIMMED = 100
#: peak bytes per disk of :func:`pack` besides its cell grid: positions, radii, grid links
#: and the triangulation of the placed disks with their images (measured: 1.2 kB at
#: N = 1e5, zero BC, R/a = 100; with a margin)
BYTES_PER_DISK = 1600


class PackingFailed(RuntimeError):
    """The target packing fraction is not reachable: not every disk found a place."""

    def __init__(self, message, placed, radius, positions=None):
        super().__init__(message)
        self.placed = placed
        self.radius = radius
        #: centres of the disks placed before the failure, shape (placed, 2)
        self.positions = positions
        #: the failed run's :class:`DTStats` (set by :func:`pack`)
        self.stats = None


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
    #: rejected points, ...; :func:`fracpack.dt_sampler.place_cells`)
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
def _in_free_region(x, y, txy, tr, t, s_add):
    """Is (x, y) in triangle t and at least r_i + s_add from its three vertex centres?

    Tolerances err on the inclusive side: the box built from such points must
    contain the whole free region.
    """
    x1, y1 = txy[t, 0], txy[t, 1]
    ax, ay = txy[t, 2] - x1, txy[t, 3] - y1
    bx, by = txy[t, 4] - x1, txy[t, 5] - y1
    det = ax * by - ay * bx
    if det == 0.0:
        return False
    qx, qy = x - x1, y - y1
    u = (qx * by - qy * bx) / det
    v = (ax * qy - ay * qx) / det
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
def _free_boxes(txy, tr, count, rho, zero_bc):
    """Bounding boxes of the free regions for radius ``rho`` in triangles 0..count-1.

    The free region of a triangle is the part of it at distance >= r_i + rho
    from each vertex centre. Its extreme points are among the crossings of
    the enlarged vertex circles with the edges and with each other and the
    circles' own axis extremes, so the box of those candidates that lie in
    the region is exact. Boxes are clipped to where a centre may lie in the
    square. Returns (x0, y0, width, height); empty regions get width 0.
    """
    box = np.zeros((count, 4))
    lo, hi = (rho, 1.0 - rho) if zero_bc else (0.0, 1.0)
    cand = np.empty((48, 2))
    for t in range(count):
        nc = 0
        for i in range(3):
            cx, cy = txy[t, 2 * i], txy[t, 2 * i + 1]
            s = tr[t, i] + rho
            # axis extremes of circle i
            cand[nc, 0], cand[nc, 1] = cx + s, cy
            cand[nc + 1, 0], cand[nc + 1, 1] = cx - s, cy
            cand[nc + 2, 0], cand[nc + 2, 1] = cx, cy + s
            cand[nc + 3, 0], cand[nc + 3, 1] = cx, cy - s
            nc += 4
            # crossings with the three edges
            for e in range(3):
                px, py = txy[t, 2 * e], txy[t, 2 * e + 1]
                f = (e + 1) % 3
                dx, dy = txy[t, 2 * f] - px, txy[t, 2 * f + 1] - py
                fx, fy = px - cx, py - cy
                qa = dx * dx + dy * dy
                qb = 2.0 * (fx * dx + fy * dy)
                qc = fx * fx + fy * fy - s * s
                disc = qb * qb - 4.0 * qa * qc
                if qa > 0.0 and disc >= 0.0:
                    sq = np.sqrt(disc)
                    for sign in (-1.0, 1.0):
                        lam = (-qb + sign * sq) / (2.0 * qa)
                        lam = min(1.0, max(0.0, lam))
                        cand[nc, 0] = px + lam * dx
                        cand[nc, 1] = py + lam * dy
                        nc += 1
            # crossings with the other circles
            for j in range(i + 1, 3):
                found, x1, y1, x2, y2 = _circle_crossings(
                    cx, cy, s, txy[t, 2 * j], txy[t, 2 * j + 1], tr[t, j] + rho)
                if not found:
                    continue
                cand[nc, 0], cand[nc, 1] = x1, y1
                cand[nc + 1, 0], cand[nc + 1, 1] = x2, y2
                nc += 2
        x0, x1, y0, y1 = np.inf, -np.inf, np.inf, -np.inf
        for c in range(nc):
            x, y = cand[c, 0], cand[c, 1]
            if _in_free_region(x, y, txy, tr, t, rho):
                x0, x1 = min(x0, x), max(x1, x)
                y0, y1 = min(y0, y), max(y1, y)
        if x1 < x0:
            continue
        pad = 1e-9 * max(x1 - x0, y1 - y0) + 1e-15
        x0, x1 = max(lo, x0 - pad), min(hi, x1 + pad)
        y0, y1 = max(lo, y0 - pad), min(hi, y1 + pad)
        if x1 > x0 and y1 > y0:
            box[t, 0], box[t, 1], box[t, 2], box[t, 3] = x0, y0, x1 - x0, y1 - y0
    return box


@njit(cache=True)
def _cell_of(x, n):
    c = int(x * n)
    if c < 0:
        c = 0
    elif c >= n:
        c = n - 1
    return c


@njit(cache=True)
def _grid_insert(k, x, y, level, ncell, offset, head, nxt):
    n = ncell[level]
    cell = offset[level] + _cell_of(y, n) * n + _cell_of(x, n)
    nxt[k] = head[cell]
    head[cell] = k


@njit(cache=True)
def _grid_insert_all(pos, level_of, count, ncell, offset, head, nxt):
    for k in range(count):
        _grid_insert(k, pos[k, 0], pos[k, 1], level_of[k], ncell, offset, head, nxt)


@njit(cache=True)
def _overlaps(x, y, rho, pos, rad, ncell, offset, head, nxt, periodic):
    """True if a disk of radius rho at (x, y) overlaps any disk in the grid."""
    for level in range(ncell.shape[0]):
        n = ncell[level]
        cx = _cell_of(x, n)
        cy = _cell_of(y, n)
        lo, hi = -1, 2
        if n <= 3:
            lo, hi = 0, n
        for dy in range(lo, hi):
            iy = dy if n <= 3 else cy + dy
            if periodic:
                iy %= n
            elif iy < 0 or iy >= n:
                continue
            for dx in range(lo, hi):
                ix = dx if n <= 3 else cx + dx
                if periodic:
                    ix %= n
                elif ix < 0 or ix >= n:
                    continue
                j = head[offset[level] + iy * n + ix]
                while j >= 0:
                    ddx = x - pos[j, 0]
                    ddy = y - pos[j, 1]
                    if periodic:
                        ddx -= np.floor(ddx + 0.5)
                        ddy -= np.floor(ddy + 0.5)
                    s = rho + rad[j]
                    if ddx * ddx + ddy * ddy < s * s:
                        return True
                    j = nxt[j]
    return False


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
def _uniform_candidate(t, box, txy, tr, rho, periodic, rng):
    """A uniform point of triangle t's free box; (ok, x, y), ok when it lies in
    the triangle, inside the walls and clear of the three vertex disks."""
    x = box[t, 0] + rng.random() * box[t, 2]
    y = box[t, 1] + rng.random() * box[t, 3]
    if periodic:
        if x >= 1.0 or y >= 1.0:
            return False, x, y
    elif x < rho or x > 1.0 - rho or y < rho or y > 1.0 - rho:
        return False, x, y
    x1, y1 = txy[t, 0], txy[t, 1]
    ax, ay = txy[t, 2] - x1, txy[t, 3] - y1
    bx, by = txy[t, 4] - x1, txy[t, 5] - y1
    det = ax * by - ay * bx
    u = ((x - x1) * by - (y - y1) * bx) / det
    v = (ax * (y - y1) - ay * (x - x1)) / det
    if u < 0.0 or v < 0.0 or u + v > 1.0:
        return False, x, y
    # cheap rejection against the triangle's own vertex disks first
    for i in range(3):
        ddx = x - txy[t, 2 * i]
        ddy = y - txy[t, 2 * i + 1]
        s = rho + tr[t, i]
        if ddx * ddx + ddy * ddy < s * s:
            return False, x, y
    return True, x, y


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
                ok, x, y = _uniform_candidate(t, box, txy, tr, rho, periodic, rng)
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


def _image_disks(pos, rad, bc, margin):
    """Image disks beyond the walls that reach within ``margin`` of the square."""
    out_p, out_r = [], []
    near_lo = pos - rad[:, None] < margin
    near_hi = pos + rad[:, None] > 1.0 - margin
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            if sx == 0 and sy == 0:
                continue
            sel = np.ones(len(rad), dtype=bool)
            for axis, s in ((0, sx), (1, sy)):
                if s == -1:
                    sel &= near_lo[:, axis]
                elif s == 1:
                    sel &= near_hi[:, axis]
            if not sel.any():
                continue
            p = pos[sel].copy()
            for axis, s in ((0, sx), (1, sy)):
                if s == 0:
                    continue
                if bc == "periodic":
                    p[:, axis] += 1.0 if s == -1 else -1.0
                else:  # mirror in the wall x = 0 (s = -1) or x = 1 (s = +1)
                    p[:, axis] = -p[:, axis] if s == -1 else 2.0 - p[:, axis]
            out_p.append(p)
            out_r.append(rad[sel])
    if not out_p:
        return np.zeros((0, 2)), np.zeros(0)
    return np.concatenate(out_p), np.concatenate(out_r)


_FAR = np.array([[-3.0, -3.0], [4.0, -3.0], [-3.0, 4.0], [4.0, 4.0]])


def _triangulate(pos, rad, bc, method):
    """Triangles (vertex coordinates, vertex radii) covering the unit square."""
    n = len(rad)
    # images within a few mean spacings of the walls keep the boundary triangles local
    margin = min(0.5, 4.0 / np.sqrt(n + 1.0) + 2.0 * (rad[-1] if n else 0.0))
    ip, ir = _image_disks(pos, rad, bc, margin)
    pts = np.concatenate([pos, ip, _FAR])
    rr = np.concatenate([rad, ir, np.zeros(len(_FAR))])
    if method == "power" and n >= 1:
        lifted = np.column_stack([pts, np.einsum("ij,ij->i", pts, pts) - rr**2])
        hull = ConvexHull(lifted)
        simplices = hull.simplices[hull.equations[:, 2] < 0.0]
    else:
        simplices = Delaunay(pts).simplices
    txy = pts[simplices].reshape(-1, 6)
    tr = rr[simplices]
    return np.ascontiguousarray(txy), np.ascontiguousarray(tr)


def _grid_cells(R, nlev):
    """Cells per side of each of the ``nlev`` levels of the cell grid below radius R."""
    rmax = R / 2.0 ** np.arange(nlev)
    ncell = np.maximum(1, np.floor(1.0 / (2.0 * rmax))).astype(np.int64)
    return np.minimum(ncell, MAX_CELLS)


def _grid(rad):
    """Multi-level cell grid: level L holds radii in (R/2^(L+1), R/2^L]."""
    R = rad[0]
    level_of = np.minimum(np.floor(np.log2(R / rad)).astype(np.int64), MAX_LEVEL)
    ncell = _grid_cells(R, int(level_of.max()) + 1)
    offset = np.concatenate([[0], np.cumsum(ncell**2)[:-1]]).astype(np.int64)
    head = np.full(int(np.sum(ncell**2)), -1, dtype=np.int64)
    nxt = np.full(len(rad), -1, dtype=np.int64)
    return level_of, ncell, offset, head, nxt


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


def validate_options(bc, rebuild_fraction, max_failures, triangulation, placement="uniform"):
    """Raise :class:`ConfigError` naming the first DT option out of its range.

    The rules are those of :class:`fracpack.settings.DTSettings`.
    """
    check_bc(bc)
    DTSettings.check_fields(rebuild_fraction=rebuild_fraction, max_failures=max_failures,
                            triangulation=triangulation, placement=placement)


def pack(radii, bc, rng, *, rebuild_fraction=0.5, max_failures=200_000,
         triangulation="power", placement="uniform", progress=False, attrs=None,
         placed_positions=None, sampler="boxes"):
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
        fraction (at least 64 disks).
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
        statistics; see the module docstring).
    progress : bool
        Show a tqdm progress bar.
    attrs : dict, optional
        Extra attributes stored with the packing.
    placed_positions : ndarray, shape (j, 2), optional
        Centres of disks 0..j-1, already placed (they must not overlap with these
        radii: e.g. a failed packing's :attr:`PackingFailed.positions` with the radii
        shrunk); the packing goes on from disk j.
    sampler : {"boxes", "cells"}
        How ``placement="uniform"`` draws its candidates: ``boxes``, uniform points of
        the triangles' free boxes (a disk fails after ``max_failures`` rejections in a
        row on a fresh triangulation); ``cells``, the refined cells of
        :mod:`fracpack.dt_sampler` (the same statistics, other bits; a disk fails when
        its admissible region is empty, decided exactly).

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
    validate_options(bc, rebuild_fraction, max_failures, triangulation, placement)
    if rad.ndim != 1 or len(rad) == 0 or np.any(rad <= 0):
        raise ConfigError("radii must be a non-empty 1-d array of positive numbers")
    if np.any(np.diff(rad) > 0):
        raise ConfigError("radii must be sorted in descending order (largest is placed first)")
    if rad[0] >= 0.5:
        raise ConfigError(f"largest radius {rad[0]:.4g} must be < 0.5 of the box")
    n_total = len(rad)
    check_memory(n_total, rad[0], rad[-1])
    periodic = bc == "periodic"
    if sampler not in ("boxes", "cells"):
        raise ConfigError(f"sampler must be boxes or cells, not {sampler!r}")
    cells = sampler == "cells" and placement == "uniform"
    pos = np.zeros((n_total, 2))
    level_of, ncell, offset, head, nxt = _grid(rad)
    stats = DTStats()
    if cells:
        from . import dt_sampler

        stats.per_disk = np.zeros(n_total, dtype=np.int64)
        stats.cell_info = np.zeros(12, dtype=np.int64)
        level_r = dt_sampler.level_radii(rad[0], ncell)
    t_start = time.perf_counter()
    placed = 0
    if placed_positions is not None:
        placed = len(placed_positions)
        pos[:placed] = placed_positions
        _grid_insert_all(pos, level_of, placed, ncell, offset, head, nxt)
    bar = tqdm(total=n_total, disable=not progress, unit="disk", desc=f"DT {bc}")
    while placed < n_total:
        t0 = time.perf_counter()
        txy, tr = _triangulate(pos[:placed], rad[:placed], bc, triangulation)
        g = _triangle_bounds(txy, tr, not periodic)
        order = np.argsort(-g, kind="stable")
        order = order[np.isfinite(g[order])]
        txy, tr = txy[order], tr[order]
        neg_g = -g[order]
        stop = min(n_total, placed + max(64, int(rebuild_fraction * placed)))
        # every disk of this batch is at least as large as the last one
        count = int(np.searchsorted(neg_g, -rad[stop - 1], side="right"))
        if cells:
            t1 = time.perf_counter()
            status, new_placed, attempts, made = dt_sampler.place_batch(
                pos, rad, level_of, placed, stop, txy, tr, neg_g, ncell, offset, head, nxt,
                level_r, periodic, int(max_failures), rng, stats.per_disk, stats.cell_info)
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
        if (status in (_STUCK, _NO_GAP) and fresh) or (cells and status == dt_sampler.EMPTY):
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
    if cells:
        meta["sampler"] = sampler
    meta.update(attrs or {})
    return Packing(positions=pos, radii=rad.copy(), attrs=meta), stats


def trim(packing: Packing, edge: float = TrimSettings.trim) -> Packing:
    """Boundary-trimmed construction: keep disks whose centres lie in the centred square of ``edge``.

    The kept disks are rescaled by 1/edge onto the unit square, so that the
    box stays the unit square for every analysis; R/a is unchanged. Disks may
    overhang the square: ``phi`` counts them whole, the attribute
    ``phi_square`` only their area inside it
    (:func:`fracpack.geometry.disk_square_overlap`). Zero BC
    only: a periodic packing cut out of its torus and called periodic again
    would put disks from the two sides of the cut next to each other.
    """
    TrimSettings.check_fields(trim=edge)
    edge = float(edge)
    if packing.bc != "zero":
        raise ConfigError(f"trim applies to bc = zero only; this packing has bc = {packing.bc}")
    lo = 0.5 * (1.0 - edge)
    p = packing.positions
    keep = np.all((p >= lo) & (p < lo + edge), axis=1)
    positions, radii = (p[keep] - lo) / edge, packing.radii[keep] / edge
    attrs = dict(packing.attrs)
    # phi (written by io.write_packing) counts the kept disks whole; phi_square is the
    # part of them inside the unit square, the area fraction an analysis of the square sees
    attrs.update(trim=edge, N_untrimmed=packing.N,
                 phi_square=float(disk_square_overlap(positions, radii).sum()))
    out = Packing(positions=positions, radii=radii, attrs=attrs)
    # what the rescaling makes of a square too small for the packing's disks (phi alone
    # can exceed 1 in a valid trim: disks overhanging the square are counted whole)
    if out.N == 0:
        raise ConfigError(f"trim = {edge:g} keeps no disk: no centre of the {packing.N} lies in "
                          f"the centred square of edge {edge:g}")
    R = float(out.radii.max())
    if R >= 0.5:
        need = 2.0 * float(packing.radii[keep].max())
        raise ConfigError(f"trim = {edge:g} keeps {out.N} disks whose largest becomes "
                          f"{R:.3g} box after rescaling (phi = {out.phi:.3g}): no packing of the "
                          f"unit square; trim must be above 2 R = {need:.3g}")
    if out.N < MIN_TRIMMED:
        log.warning("trim = %g keeps only %d of %d disks: S(q), M(r) and pores of so few "
                    "disks are noise", edge, out.N, packing.N)
    return out


def phi_steps(phi: float, phi_step: float) -> list[float]:
    """The packing fractions phi_policy highest may try: phi, phi - phi_step, ... > 0.

    Each is the previous one less ``phi_step``, rounded to 12 decimals (so a phi reads as
    written: 0.915, not 0.9149999999999999); the last is the first whose next would not
    be positive.
    """
    steps = [float(phi)]
    while steps[-1] - phi_step > 0.0:
        steps.append(round(steps[-1] - phi_step, 12))
    return steps


def pack_power_law(disks, bc, make_rng, *, policy="target", phi_step=0.005, progress=False,
                   attrs=None, **options):
    """Pack a :class:`~fracpack.disks.DiskSet` at its phi, or at the highest phi reachable.

    Parameters
    ----------
    disks : DiskSet
        Radii scaled to the target phi.
    bc : {"zero", "periodic"}
    make_rng : callable
        Returns a fresh ``numpy.random.Generator``; called once per attempt, so
        that every attempt (and a rerun) draws the same stream.
    policy : {"target", "highest"}
        ``target``: raise :class:`PackingFailed` if phi is not reached;
        ``highest``: the highest phi of :func:`phi_steps` at which every disk is
        placed by a packing from scratch (each with the same stream, so the packing
        at a phi is the same whichever were tried before). The failed packing at
        phi is continued at lower phi (:func:`_continued_step`) to guess that step
        cheaply; packings from scratch at the guess and the step above it confirm
        it (:func:`_highest_step` searches on if the guess was wrong). Stepping down
        one phi_step at a time took k + 1 packings for k steps. Where success is
        monotone in phi (more room never hurts, as in every case measured,
        benchmarks/results/phi-highest.md) the phi, and so the bits, are those of
        stepping down.
    options
        Passed to :func:`pack`.

    Returns
    -------
    Packing
        With attributes ``phi_target`` (the requested phi) and ``phi_policy``.
    """
    DTSettings.check_fields(phi_policy=policy)
    steps = phi_steps(disks.phi, phi_step) if policy == "highest" else [disks.phi]
    t0 = time.perf_counter()
    failures = {}  # step index -> its PackingFailed
    tried = []     # step indices in the order tried

    def attempt(k):
        """The packing at steps[k], or None (its failure kept in ``failures``)."""
        phi = steps[k]
        tried.append(k)
        radii = disks.radii * np.sqrt(phi / disks.phi)
        log.info("DT %s: N = %d, D = %g, R/a = %.4g, phi = %.4f", bc, disks.N, disks.D,
                 disks.ratio, phi)
        try:
            packing, stats = pack(radii, bc, make_rng(), progress=progress, **options)
        except PackingFailed as err:
            log.warning("%s", err)
            failures[k] = err
            return None
        log.info("placed %d disks in %.2f s: %d triangulations (%.2f s), %d candidates "
                 "(%.1f per disk)", disks.N, stats.wall_seconds, stats.triangulations,
                 stats.triangulation_seconds, stats.attempts, stats.attempts / disks.N)
        return packing

    found = attempt(0)
    if found is None:
        if len(steps) == 1:
            raise failures[0]
        guess = _continued_step(disks, bc, steps, failures[0], make_rng(), options)
        best, found = _highest_step(attempt, len(steps), guess, failures)
        log.info("phi_policy highest: phi = %.4f reached (target %.4f) with %d packings "
                 "from scratch (continuing the failed one pointed at phi = %.4f), %.1f s",
                 steps[best], steps[0], len(tried), steps[guess], time.perf_counter() - t0)
    found.attrs.update(attrs or {})
    found.attrs.update(phi_policy=policy)
    return found


def _continued_step(disks, bc, steps, failure, rng, options) -> int:
    """A step of ``steps`` at which the failed packing, continued, places every disk (the
    last step if none does).

    The disks placed before a failure shrink (about their centres, so they still do not
    overlap) to a lower phi and the packing goes on from where it stopped: a guess of the
    highest phi reachable from scratch at a fraction of the cost of a packing. Only its
    step is used: the packing returned is always one made from scratch. The steps are
    galloped (1, 3, 7, 15, ... below step 0) to a continuation that places every disk,
    then bisected between it and the last one that failed, each try continuing from
    that failure: near its threshold a continued packing stalls disk by disk, so a
    failed try costs about as much far above the threshold as just above it, and
    stepping down one phi_step at a time paid that price at every step
    (benchmarks/results/phi-highest.md).
    """
    positions = failure.positions
    # a guess: a failure here need not be as certain as one from scratch
    options = dict(options, max_failures=max(1, int(options.get(
        "max_failures", DTSettings.max_failures) * CONTINUED_FAILURES)))

    def places_all(k):
        """True if the packing, continued at steps[k], places every disk (else None)."""
        nonlocal positions
        radii = disks.radii * np.sqrt(steps[k] / disks.phi)
        try:
            pack(radii, bc, rng, placed_positions=positions, **options)
            return True
        except PackingFailed as err:
            positions = err.positions
            return None

    assert len(steps) >= 2, "step 0 failed: a guess needs a step below it"
    failed, k, placed = _gallop(places_all, 0, 1, len(steps), d=2)
    return k if placed is None else _bisect(places_all, failed, k, True)[0]


def _gallop(attempt, failed, k, n, d=1):
    """(failed, k, attempt(k)): tries step k, then after each failure the failed step + d
    with d doubling (never past n - 1), until a success; attempt(k) is None where the
    last step failed too. ``failed`` is the last step that failed before k."""
    while (got := attempt(k)) is None and k < n - 1:
        failed, k = k, min(k + d, n - 1)
        d *= 2
    return failed, k, got


def _bisect(attempt, failed, best, found):
    """(k, attempt(k)): the first success of ``attempt`` between step ``failed``, a failure,
    and step ``best``, a success that gave ``found`` (None: a failure)."""
    while best - failed > 1:
        mid = (failed + best) // 2
        got = attempt(mid)
        if got is None:
            failed = mid
        else:
            best, found = mid, got
    return best, found


def _highest_step(attempt, n, guess, failures):
    """(k, packing): the first step of 0..n-1 at which ``attempt`` succeeds; step 0 failed.

    From the guess: if it fails, gallop down (guess + 1, + 2, + 4, ...) to a success; then
    gallop up from the success (- 1, - 2, - 4, ...) to a failure; then bisect between
    the two. A good guess costs two packings (itself and the step above it). Raises the
    last step's PackingFailed if no step succeeds.
    """
    failed, best, found = _gallop(attempt, 0, max(1, min(guess, n - 1)), n)
    if found is None:
        raise failures[best]
    d = 1
    while best - failed > 1:
        k = max(failed + 1, best - d)
        packing = attempt(k)
        if packing is None:
            failed = k
            break
        best, found, d = k, packing, 2 * d
    return _bisect(attempt, failed, best, found)
