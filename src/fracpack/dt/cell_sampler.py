"""DT placement sampler on refined cells (issue 28): RSA that does not slow near saturation.

``place.pack(..., sampler="cells")``. Within a batch of :func:`fracpack.dt.place.pack` (the disks
placed between two triangulations) the disks go in *runs* of radii within a factor
SUB_RATIO. A run of radii r >= rho starts from the triangles' free boxes for rho
(``dt._free_boxes``), each a *cell*: a rectangle tied to its triangle T with an upper
bound u of the clearance min_i (|p - c_i| - r_i) (and, zero BC, the wall distance)
over the points p of the cell that lie in T.

Disk k (radius r_k) first draws up to BOX_DRAWS candidates as the box sampler does, but
from a convex polygon of each triangle's free region instead of its bounding box (a
polygon by area, a uniform point in it: :func:`fracpack.dt.free_region.free_hulls`, for
the batch's smallest radius; cheap where the polygons are mostly free; they are still
called the boxes below), and goes
on drawing from the boxes until the run's cells exist or are worth making: the run's
failed box draws have reached ROOT_COST a root cell (at phi 0.955 a third as many cells
are made as without the rule, at 0.97 nine tenths; the switch depends on counts of failures only,
not on where they fell, so it keeps the statistics); once the cells exist, a disk skips the
boxes while they have placed fewer than one of the run's disks per BOX_DRAWS draws (a
count of the run's past too). Then it draws a live cell with
u >= r_k with probability proportional to its
area and a uniform point in it, and keeps the point if it lies in T, inside the walls
and clear of every placed disk (the exact test of ``dt.grid._overlaps`` on the multi-level
grid, with the disks placed since the triangulation). A rejected point *refines* its
cell: the cell dies and is cut to the exact bounding box of its part admissible for rho
(:func:`fracpack.dt.free_region.free_bbox`, with the vertex disks and the grid disks
near it), kept whole if that halved it, else split into halves or quarters by its aspect,
each cut likewise; a piece is dropped when that box is empty or its bound u (the
smaller of its parent's and the farthest-corner distance to each of those disks, minus
that disk's radius) is below rho. A triangle whose cells have all been dropped is
marked empty for rho (its *dead* radius, kept by triangle slot across batches while the
triangle stays: disks are only added) and, where a proof at PROBE rho succeeds, for that
smaller radius: later runs make no cells in it down to there. Live cells only ever lose
parts that are proven to hold no
admissible centre for any disk of the run, and the cells of one triangle are disjoint,
so every admissible centre lies in exactly one live cell with u >= r_k and every such
cell is sampled with the same density: an accepted centre is uniform over the
admissible region. So is one accepted from the boxes, and a disk's centre comes from
the one or, after rejections whose count does not depend on where the admissible
region is, from the other: the statistics of RSA, exactly.

Near saturation the cells shrink onto the admissible region, so a disk's candidates do
not grow with its index, and emptiness is decided exactly: the admissible region of
disk k is empty when no live cell has u >= r_k, which the refinement of every failing
cell reaches (a cell wholly covered by the exclusion disks r_i + r_k of its neighbours
has an empty admissible box as soon as they are gathered). The batch then ends with
:data:`EMPTY`: a failure that no fresh triangulation could undo.

The sampling structure, all flat arrays: the live cells of the last compaction sorted
by u (descending) with their cumulative area (the eligible ones for r_k are a prefix),
and the cells made since (appended, with their own cumulative area). Dead cells keep
their area in the sums and a draw on one is a rejection (it holds no admissible point,
so uniformity is kept); the arrays are compacted when dead or new cells make up a
quarter of them and, at doubling intervals, while one disk keeps failing, which is
what turns the last live eligible cell into a decided emptiness. Cost: O(cells log
cells) a run at most; no pairwise loops.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import _grid_insert, _overlaps, _separation, _span, _wrap
from .free_region import free_bbox, free_hulls, hull_candidate
from .place import _free_box, _uniform_candidate

#: batch status: the admissible region of the disk is empty (decided exactly)
EMPTY = 3
_DONE, _STUCK = 0, 1

#: cells narrower than this (box units) are not split further (a rejection there is
#: only a rejection; the max_failures safety net then ends the disk)
MIN_CELL = 1e-13
#: candidates a disk draws from the batch's free boxes (the box sampler) before the cells
BOX_DRAWS = 32
#: failed box draws of a run, per root cell its cells would have, at which the run's cells
#: are made (the cost of making a root cell, in box draws; benchmarks/results/dt.md)
ROOT_COST = 1
#: most circles of one cell's disks that cut it to its admissible box
#: (:func:`~fracpack.dt.free_region.free_bbox`)
CIRCLES = 48
#: a triangle found empty for a run's smallest radius rho is tried at PROBE rho, with at
#: most PROBE_DISKS disks near it; where empty there, no later run makes its cells above it
PROBE, PROBE_DISKS = 0.8, 24
#: most disks gathered to bound the pieces of one cell
NEIGHBOURS = 256
#: a disk's consecutive rejections at which the cells are first compacted (then 2x, 4x, ...)
COMPACT_FAILS = 64

#: radii of one run of the cell structure lie within this factor (dt.pack's batches,
#: between triangulations, span up to 1.5^(1/D))
SUB_RATIO = 1.03
#: but a run has at least MIN_RUN disks, and a batch at most MAX_RUNS runs
MIN_RUN, MAX_RUNS = 64, 16

# columns of the cell array
_X0, _Y0, _W, _H, _U = 0, 1, 2, 3, 4


@njit(cache=True)
def _gather(x0, y0, x1, y1, t, txy, tr, pos, rad, ncell, offset, head, nxt, level_r,
            top_level, rho, periodic, nb):
    """The disks that may cover part of the rectangle for radius rho: the triangle's three
    vertex disks and the grid's disks with |q - c| - r < rho + h (q the centre, h the
    half diagonal), periodic ones at their image nearest q, into nb (x, y, r); returns
    how many. A grid level whose neighbourhood would be wider than about 6 x 6 cells is
    left out (large cells only) and so is any disk past nb's length: any subset of the
    disks gives a valid upper bound of the clearance, the complete set a tight one."""
    hw, hh = 0.5 * (x1 - x0), 0.5 * (y1 - y0)
    qx, qy = x0 + hw, y0 + hh
    h = np.hypot(hw, hh)
    cap = nb.shape[0]
    m = 0
    for i in range(3):
        nb[m, 0], nb[m, 1], nb[m, 2] = txy[t, 2 * i], txy[t, 2 * i + 1], tr[t, i]
        m += 1
    for level in range(top_level + 1):
        n = ncell[level]
        reach = level_r[level] + rho + h
        if reach * n > 2.5 and n > 5:
            continue
        # the grid cells within reach of q (a disk of this level farther away cannot
        # cover any of the rectangle)
        lo_x, hi_x = _span(int(np.floor((qx - reach) * n)), int(np.floor((qx + reach) * n)) + 1,
                           n, periodic)
        lo_y, hi_y = _span(int(np.floor((qy - reach) * n)), int(np.floor((qy + reach) * n)) + 1,
                           n, periodic)
        for iy in range(lo_y, hi_y):
            row = offset[level] + _wrap(iy, n) * n
            for ix in range(lo_x, hi_x):
                j = head[row + _wrap(ix, n)]
                while j >= 0:
                    dx, dy = _separation(qx, qy, j, pos, periodic)
                    if m < cap and np.sqrt(dx * dx + dy * dy) - rad[j] < rho + h:
                        nb[m, 0], nb[m, 1], nb[m, 2] = qx - dx, qy - dy, rad[j]
                        m += 1
                    j = nxt[j]
    return m


@njit(cache=True)
def _rect_bound(x0, y0, x1, y1, nb, m, periodic):
    """Upper bound of the clearance over the rectangle from the disks nb[:m] (farthest-
    corner distance minus radius) and, zero BC, the walls."""
    u = np.inf
    for j in range(m):
        dx = max(abs(x0 - nb[j, 0]), abs(x1 - nb[j, 0]))
        dy = max(abs(y0 - nb[j, 1]), abs(y1 - nb[j, 1]))
        u = min(u, np.sqrt(dx * dx + dy * dy) - nb[j, 2])
    if not periodic:
        u = min(u, min(min(x1, 1.0 - x0), min(y1, 1.0 - y0)))
    # slack so that rounding never turns the bound into an underestimate
    return u + 1e-12 * abs(u) + 1e-18


@njit(cache=True)
def _refine(x0, y0, x1, y1, u0, t, txy, nb, m, rho, periodic, out, cs, cand, info):
    """The pieces of a rejected cell that may hold an admissible centre for radius rho,
    into out (x0, y0, w, h, u); returns how many. The cell is cut to its admissible box
    (:func:`~fracpack.dt.free_region.free_bbox`, exact for the disks nb[:m]); kept whole
    if that halved it, else split in halves or quarters by its aspect, each cut to its own
    admissible box. A piece with no admissible point, or whose clearance bound u is below
    rho, is dropped."""
    lo, hi = (0.0, 1.0) if periodic else (rho, 1.0 - rho)
    ok, a0, b0, a1, b1 = free_bbox(x0, y0, x1, y1, t, txy, nb, m, rho, lo, hi, cs, cand)
    if not ok:
        info[4] += 1
        return 0
    w, hgt = a1 - a0, b1 - b0
    whole = w * hgt <= 0.5 * (x1 - x0) * (y1 - y0) or max(w, hgt) < MIN_CELL
    nx = 1 if whole or hgt > 2.0 * w else 2
    ny = 1 if whole or w > 2.0 * hgt else 2
    cw, ch = w / nx, hgt / ny
    nout = 0
    for a in range(nx):
        for b in range(ny):
            c0 = a0 + a * cw
            d0 = b0 + b * ch
            c1 = a1 if a == nx - 1 else c0 + cw
            d1 = b1 if b == ny - 1 else d0 + ch
            if not whole:
                ok, c0, d0, c1, d1 = free_bbox(c0, d0, c1, d1, t, txy, nb, m, rho, lo, hi,
                                                cs, cand)
            u = min(u0, _rect_bound(c0, d0, c1, d1, nb, m, periodic)) if ok else -np.inf
            if u < rho:
                info[4] += 1
                continue
            out[nout, 0], out[nout, 1] = c0, d0
            out[nout, 2], out[nout, 3], out[nout, 4] = c1 - c0, d1 - d0, u
            nout += 1
    return nout


@njit(cache=True)
def _grow(cell, ctri, alive, pcum, need):
    cap = cell.shape[0]
    if need <= cap:
        return cell, ctri, alive, pcum
    cap = max(need, 2 * cap)
    c2 = np.empty((cap, 5))
    c2[:cell.shape[0]] = cell
    t2 = np.empty(cap, dtype=np.int64)
    t2[:ctri.shape[0]] = ctri
    a2 = np.zeros(cap, dtype=np.bool_)
    a2[:alive.shape[0]] = alive
    p2 = np.empty(cap)
    p2[:pcum.shape[0]] = pcum
    return c2, t2, a2, p2


@njit(cache=True)
def _compact(cell, ctri, alive, nstat, ncells):
    """Live cells sorted by u, descending: (cell, ctri, alive, n, cum_area).

    Cells 0..nstat-1 are sorted already (the last compaction); the ones made since are
    sorted and merged in after them where u ties, so the order depends on the cells only.
    """
    new = np.empty(ncells - nstat, dtype=np.int64)
    p = 0
    for i in range(nstat, ncells):
        if alive[i]:
            new[p] = i
            p += 1
    new = new[:p]
    new = new[np.argsort(-cell[new, _U], kind="mergesort")]
    cap = max(cell.shape[0], 16)
    c2 = np.empty((cap, 5))
    t2 = np.empty(cap, dtype=np.int64)
    a2 = np.zeros(cap, dtype=np.bool_)
    cum = np.empty(cap)
    total = 0.0
    n = 0
    i, q = 0, 0
    while True:
        while i < nstat and not alive[i]:
            i += 1
        if i >= nstat and q >= p:
            break
        if q >= p or (i < nstat and cell[i, _U] >= cell[new[q], _U]):
            src = i
            i += 1
        else:
            src = new[q]
            q += 1
        c2[n] = cell[src]
        t2[n] = ctri[src]
        a2[n] = True
        total += cell[src, _W] * cell[src, _H]
        cum[n] = total
        n += 1
    return c2, t2, a2, n, cum


@njit(cache=True)
def _root_cells(txy, tr, neg_g, rho, periodic, dead):
    """The cells of a run: the free boxes for rho of the triangles with bound >= rho and
    not proven empty for rho (dead[t] <= rho), in the triangles' order (bound
    descending): (cell, ctri, alive, pcum, n, cum_area). A triangle whose free box is
    empty is marked dead for rho."""
    count = np.searchsorted(neg_g, -rho, side="right")
    cap = max(16, 2 * count)
    boxcand = np.empty((48, 2))
    cell = np.empty((cap, 5))
    ctri = np.empty(cap, dtype=np.int64)
    alive = np.zeros(cap, dtype=np.bool_)
    pcum = np.empty(cap)
    cum = np.empty(cap)
    n = 0
    total = 0.0
    for t in range(count):
        if dead[t] <= rho:
            continue
        x0, y0, w, h = _free_box(txy, tr, t, rho, not periodic, boxcand)
        if w > 0.0 and h > 0.0:
            cell[n, _X0], cell[n, _Y0], cell[n, _W], cell[n, _H] = x0, y0, w, h
            cell[n, _U] = -neg_g[t]
            ctri[n] = t
            alive[n] = True
            total += w * h
            cum[n] = total
            n += 1
        else:
            dead[t] = rho
    return cell, ctri, alive, pcum, n, cum


@njit(cache=True)
def _proven_empty(t, txy, tr, rho, pos, rad, ncell, offset, head, nxt, level_r, top,
                  periodic, nb, cs, cand, boxcand):
    """True where triangle t holds no admissible centre for radius rho, proven by
    :func:`~fracpack.dt.free_region.free_bbox` on its free box with the disks near it
    (False: not proven; also where more than PROBE_DISKS disks are near, which would make
    the proof costly)."""
    x0, y0, w, h = _free_box(txy, tr, t, rho, not periodic, boxcand)
    if w <= 0.0 or h <= 0.0:
        return True
    m = _gather(x0, y0, x0 + w, y0 + h, t, txy, tr, pos, rad, ncell, offset, head, nxt,
                level_r, top, rho, periodic, nb)
    if m > PROBE_DISKS:
        return False
    lo, hi = (0.0, 1.0) if periodic else (rho, 1.0 - rho)
    return not free_bbox(x0, y0, x0 + w, y0 + h, t, txy, nb, m, rho, lo, hi, cs, cand)[0]


@njit(cache=True)
def place_cells(pos, rad, level_of, start, stop, txy, tr, neg_g, hull_v, hull_o, cum_b, ncell,
                offset, head, nxt, level_r, periodic, max_failures, rng, per_disk, info,
                box_draws, root_cost, dead):
    """Place disks start..stop-1 (a run); see the module docstring.

    ``txy, tr, neg_g``: the triangles sorted by bound (descending) and minus their bounds;
    ``hull_v, hull_o, cum_b``: the free regions' polygons of the batch (for a radius <=
    rad[stop - 1]; :func:`~fracpack.dt.free_region.free_hulls`) and their cumulative area.
    Each disk first draws up to ``box_draws`` candidates from the polygons as the box
    sampler does from its boxes (cheap where they are mostly free), then, if none
    was admissible, from the run's cells, made at the first such disk. Either way an
    accepted centre is uniform over the disk's admissible region. Returns (status,
    placed_until, candidates, cells made); ``per_disk[k]`` gets disk k's candidates,
    ``info`` adds up the draws on dead cells (0), on cells with u < r (1), the rejected
    points of cells (2), the compactions (3), the pieces proven empty (4), the rejected
    points of cells outside the walls, the triangle or its vertex disks (5) or
    overlapping a grid disk (6), the disks placed from the boxes (7), the disks gathered
    to bound pieces (8), the cells copied by compactions (9), the runs that made cells
    (10) and their root cells (11).
    """
    rho_min = rad[stop - 1]
    built = False
    cell = np.empty((1, 5))
    ctri = np.empty(1, dtype=np.int64)
    alive = np.zeros(1, dtype=np.bool_)
    pcum = np.empty(1)
    cum = np.empty(1)
    nstat = ncells = made = 0
    neg_u = np.empty(0)
    pcum_total = 0.0   # cumulative area of the cells made since the compaction
    nb = np.empty((NEIGHBOURS, 3))
    leaves = np.empty((4, 5))
    cs = np.empty((CIRCLES, 3))
    cand = np.empty((19 + 18 * CIRCLES + CIRCLES * (CIRCLES - 1), 2))
    boxcand = np.empty((48, 2))
    nlive = np.zeros(1, np.int64)
    attempts = 0
    ndead = 0          # cells dead since the compaction
    nbox = cum_b.shape[0]
    # the run's cells cost about root_cost box draws a root cell: made once the run's
    # disks have missed that many times in the boxes
    build_at = root_cost * np.searchsorted(neg_g, -rho_min, side="right")
    misses = 0
    tries = hits = 0   # the run's box draws and the disks they placed
    k = start
    while k < stop:
        rho = rad[k]
        top = level_of[k]
        # the box sampler's draws first
        nt = min(nbox, np.searchsorted(neg_g, -rho, side="right"))
        done = False
        # once the cells are made, the boxes only while they place at least one disk in
        # box_draws draws (a count of the run's past, so the choice keeps RSA exact)
        if nt > 0 and cum_b[nt - 1] > 0.0 and not (built and hits * box_draws < tries):
            draws = 0
            # past box_draws, on to the cells once they are made or worth making
            while draws < box_draws or not (built or misses >= build_at):
                draws += 1
                tries += 1
                attempts += 1
                per_disk[k] += 1
                t = np.searchsorted(cum_b, rng.random() * cum_b[nt - 1], side="right")
                if t >= nt:
                    t = nt - 1
                ok, px, py = hull_candidate(hull_v, hull_o, t, txy, tr, rho, periodic, rng)
                if ok and not _overlaps(px, py, rho, pos, rad, ncell, offset, head, nxt,
                                        periodic):
                    pos[k, 0] = px
                    pos[k, 1] = py
                    _grid_insert(k, px, py, level_of[k], ncell, offset, head, nxt)
                    info[7] += 1
                    hits += 1
                    done = True
                    break
                misses += 1
        if done:
            k += 1
            continue
        if not built:
            cell, ctri, alive, pcum, nstat, cum = _root_cells(txy, tr, neg_g, rho_min, periodic,
                                                              dead)
            nlive = np.zeros(max(1, np.searchsorted(neg_g, -rho_min, side="right")), np.int64)
            for c in range(nstat):
                nlive[ctri[c]] = 1
            ncells = made = nstat
            neg_u = -cell[:nstat, _U].copy()
            built = True
            info[10] += 1
            info[11] += nstat
        fails = 0
        next_compact = max(COMPACT_FAILS, nstat // 8)
        while True:
            npend = ncells - nstat
            if ndead + npend > nstat // 4 + 256 or fails >= next_compact:
                cell, ctri, alive, nstat, cum = _compact(cell, ctri, alive, nstat, ncells)
                info[3] += 1
                info[9] += ncells
                ncells = nstat
                neg_u = -cell[:nstat, _U].copy()
                pcum_total = 0.0
                ndead = 0
                npend = 0
                if fails >= next_compact:
                    next_compact *= 2
            nc = np.searchsorted(neg_u[:nstat], -rho, side="right")
            s_tot = cum[nc - 1] if nc > 0 else 0.0
            total = s_tot + pcum_total
            if total <= 0.0:
                # no cell of the last compaction with u >= rho and none made since: every
                # live cell is proven to hold no admissible centre of this disk
                return EMPTY, k, attempts, made
            if fails >= max_failures:
                return _STUCK, k, attempts, made
            attempts += 1
            fails += 1
            per_disk[k] += 1
            x = rng.random() * total
            if x < s_tot:
                i = np.searchsorted(cum[:nc], x, side="right")
                if i >= nc:
                    i = nc - 1
            else:
                i = nstat + np.searchsorted(pcum[:npend], x - s_tot, side="right")
                if i >= ncells:
                    i = ncells - 1
            if not alive[i]:
                info[0] += 1
                continue
            if cell[i, _U] < rho:
                info[1] += 1
                continue
            t = ctri[i]
            ok, px, py = _uniform_candidate(cell[i], t, txy, tr, rho, periodic, rng)
            if not ok:
                info[5] += 1
            if ok and _overlaps(px, py, rho, pos, rad, ncell, offset, head, nxt, periodic):
                ok = False
                info[6] += 1
            if ok:
                pos[k, 0] = px
                pos[k, 1] = py
                _grid_insert(k, px, py, level_of[k], ncell, offset, head, nxt)
                break
            # refine the cell: children that may hold an admissible point of the batch
            info[2] += 1
            w, hgt = cell[i, _W], cell[i, _H]
            if max(w, hgt) < MIN_CELL:
                continue
            alive[i] = False
            ndead += 1
            x0, y0 = cell[i, _X0], cell[i, _Y0]
            # the disks that may cover part of the cell for this disk (rho >= rho_min): they
            # prove pieces empty for the batch (u < rho_min) and tighten u for this disk
            m = _gather(x0, y0, x0 + w, y0 + hgt, t, txy, tr, pos, rad, ncell, offset, head,
                        nxt, level_r, top, rho, periodic, nb)
            info[8] += m
            nout = _refine(x0, y0, x0 + w, y0 + hgt, cell[i, _U], t, txy, nb, m, rho_min,
                           periodic, leaves, cs, cand, info)
            cell, ctri, alive, pcum = _grow(cell, ctri, alive, pcum, ncells + nout)
            for c in range(nout):
                cell[ncells] = leaves[c]
                ctri[ncells] = t
                alive[ncells] = True
                pcum_total += leaves[c, _W] * leaves[c, _H]
                pcum[ncells - nstat] = pcum_total
                ncells += 1
            made += nout
            nlive[t] += nout - 1
            if nlive[t] == 0:
                # every cell of t dropped: it is empty for rho_min; the proof for a smaller
                # radius spares it the runs down to that radius
                dead[t] = rho_min
                if _proven_empty(t, txy, tr, PROBE * rho_min, pos, rad, ncell, offset, head,
                                 nxt, level_r, top, periodic, nb, cs, cand, boxcand):
                    dead[t] = PROBE * rho_min
        k += 1
    return _DONE, k, attempts, made


def place_batch(pos, rad, level_of, start, stop, txy, tr, neg_g, ncell, offset, head, nxt,
                level_r, periodic, max_failures, rng, per_disk, info, dead):
    """Place disks start..stop-1 on one triangulation, in runs of radii within a factor
    SUB_RATIO (each run gets its own cells, from the free boxes for its smallest radius):
    (status, placed_until, candidates, cells made). ``dead`` (one a triangle): the radius
    at and above which each is proven to hold no admissible centre (inf: not proven),
    updated; it stays true while the triangle is (disks are only added)."""
    count = int(np.searchsorted(neg_g, -rad[stop - 1], side="right"))
    hull_v, hull_o, area = free_hulls(txy, tr, count, rad[stop - 1], not periodic)
    cum = np.cumsum(area)
    attempts = made = 0
    k = start
    while k < stop:
        # the run: disks k..end-1 with radius >= rad[k] / SUB_RATIO
        end = int(np.searchsorted(-rad, -rad[k] / SUB_RATIO, side="right"))
        end = min(stop, max(end, k + max(MIN_RUN, (stop - start) // MAX_RUNS)))
        status, k, a, m = place_cells(pos, rad, level_of, k, end, txy, tr, neg_g, hull_v,
                                      hull_o, cum, ncell, offset, head, nxt, level_r, periodic,
                                      max_failures, rng, per_disk, info, BOX_DRAWS,
                                      ROOT_COST, dead)
        attempts += a
        made += m
        if status != _DONE:
            return status, k, attempts, made
    return _DONE, k, attempts, made


def level_radii(R, ncell):
    """Largest radius of each level of ``dt.grid._grid``'s cell grid: R / 2^L."""
    return R / 2.0 ** np.arange(len(ncell))
