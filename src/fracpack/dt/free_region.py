"""Exact geometry of the free region of a triangle, for the cell sampler (issue 28).

The free region of triangle t for radius rho: its points at distance >= r_j + rho from
the centre of each disk j considered. Two shapes that hold it, each exact for its disks:

- :func:`free_bbox`, the bounding box of the part of a rectangle in the free region for any
  disks (a cell's, to cut it down or prove it empty);
- :func:`free_hull`, a convex polygon holding the free region for the triangle's three
  vertex disks, sampled by :func:`hull_candidate` (uniform over the polygon): a tighter
  proposal than the bounding box of :func:`fracpack.dt.place._free_box` (about twice the
  acceptance on a thin or tilted gap).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .place import (_axis_extremes, _circle_crossings, _corner_crossings, _in_free_region,
                    _in_triangle_clear, _line_circle)

#: most vertices of a free region's polygon (18 corners, 4 more from the walls)
HULL = 24


@njit(cache=True)
def _admissible(x, y, x0, y0, x1, y1, tol, frame, cs, mc):
    """Is (x, y) in the rectangle and the triangle (both widened by rounding slack) and not
    strictly inside any circle cs[:mc] (x, y, radius; each shrunk by rounding slack)?
    ``frame``: the triangle's first corner and the inverse of its edge matrix (6 numbers)."""
    if x < x0 - tol or x > x1 + tol or y < y0 - tol or y > y1 + tol:
        return False
    qx, qy = x - frame[0], y - frame[1]
    u = qx * frame[2] + qy * frame[3]
    v = qx * frame[4] + qy * frame[5]
    if u < -1e-9 or v < -1e-9 or u + v > 1.0 + 1e-9:
        return False
    for j in range(mc):
        dx, dy = x - cs[j, 0], y - cs[j, 1]
        s = cs[j, 2] * (1.0 - 1e-9)
        if dx * dx + dy * dy < s * s:
            return False
    return True


@njit(cache=True)
def free_bbox(x0, y0, x1, y1, t, txy, nb, m, rho, lo, hi, cs, cand):
    """The bounding box of the admissible part of a rectangle, exactly: its points in
    [lo, hi]^2 and in triangle t at distance >= r_j + rho from each disk j of nb[:m]
    (x, y, r). Returns (found, x0, y0, x1, y1); not found: that part is empty.

    The part's boundary is made of the rectangle's edges, the triangle's and the circles
    |p - c_j| = r_j + rho that meet the rectangle. Where the part is not empty, its
    lowest, highest, leftmost and rightmost points (lexicographic ties) lie at a corner or
    a crossing of two of those curves or at a circle's axis extreme, so the box of those
    candidate points that lie in the closed part is the part's box, and none lying there
    proves it empty. At most ``cs``'s length circles are used (nb's first: the triangle's
    vertex disks): any subset gives a box that holds the part. ``cs`` (k, 3) and ``cand``
    (19 + 18 k + k (k - 1), 2) are scratch."""
    x0, y0, x1, y1 = max(x0, lo), max(y0, lo), min(x1, hi), min(y1, hi)
    ax, ay = txy[t, 2] - txy[t, 0], txy[t, 3] - txy[t, 1]
    bx, by = txy[t, 4] - txy[t, 0], txy[t, 5] - txy[t, 1]
    det = ax * by - ay * bx
    if x1 <= x0 or y1 <= y0 or det == 0.0:
        return False, x0, y0, x1, y1
    # barycentric coordinates (u, v) = frame[2:] applied to p - corner 0
    frame = (txy[t, 0], txy[t, 1], by / det, -bx / det, -ay / det, ax / det)
    mc = 0
    for j in range(m):
        cx, cy, s = nb[j, 0], nb[j, 1], nb[j, 2] + rho
        dx = max(x0 - cx, max(0.0, cx - x1))
        dy = max(y0 - cy, max(0.0, cy - y1))
        if dx * dx + dy * dy >= s * s:
            continue  # misses the rectangle's interior
        fx = max(abs(x0 - cx), abs(x1 - cx))
        fy = max(abs(y0 - cy), abs(y1 - cy))
        sin = s * (1.0 - 1e-9)
        if fx * fx + fy * fy < sin * sin:
            return False, x0, y0, x1, y1  # the whole rectangle lies inside this circle
        if mc < cs.shape[0]:
            cs[mc, 0], cs[mc, 1], cs[mc, 2] = cx, cy, s
            mc += 1
    nc = 0
    for i in range(4):
        cand[nc, 0] = x0 if i % 2 == 0 else x1
        cand[nc, 1] = y0 if i < 2 else y1
        nc += 1
    for e in range(3):
        px, py = txy[t, 2 * e], txy[t, 2 * e + 1]
        f = (e + 1) % 3
        ex, ey = txy[t, 2 * f] - px, txy[t, 2 * f + 1] - py
        cand[nc, 0], cand[nc, 1] = px, py
        nc += 1
        # the triangle's edges across the rectangle's edge lines
        for side in range(4):
            along = ex if side < 2 else ey
            if along == 0.0:
                continue
            line = (x0, x1, y0, y1)[side]
            lam = (line - (px if side < 2 else py)) / along
            if 0.0 <= lam <= 1.0:
                cand[nc, 0] = line if side < 2 else px + lam * ex
                cand[nc, 1] = py + lam * ey if side < 2 else line
                nc += 1
        # ... and across the circles
        for j in range(mc):
            found, lam0, lam1 = _line_circle(px, py, ex, ey, cs[j, 0], cs[j, 1], cs[j, 2])
            if found:
                for lam in (lam0, lam1):
                    lam = min(1.0, max(0.0, lam))
                    cand[nc, 0], cand[nc, 1] = px + lam * ex, py + lam * ey
                    nc += 1
    for j in range(mc):
        cx, cy, s = cs[j, 0], cs[j, 1], cs[j, 2]
        nc = _axis_extremes(cand, nc, cx, cy, s)
        # crossings with the rectangle's edge lines
        for side in range(4):
            line = (x0, x1, y0, y1)[side]
            off = line - (cx if side < 2 else cy)
            h2 = s * s - off * off
            if h2 < 0.0:
                continue
            h = np.sqrt(h2)
            for sign in (-1.0, 1.0):
                cand[nc, 0] = line if side < 2 else cx + sign * h
                cand[nc, 1] = cy + sign * h if side < 2 else line
                nc += 1
        # crossings with the other circles
        for i in range(j + 1, mc):
            found, ax, ay, bx, by = _circle_crossings(cx, cy, s, cs[i, 0], cs[i, 1], cs[i, 2])
            if found:
                cand[nc, 0], cand[nc, 1] = ax, ay
                cand[nc + 1, 0], cand[nc + 1, 1] = bx, by
                nc += 2
    tol = 1e-12 * ((x1 - x0) + (y1 - y0)) + 1e-15
    bx0, by0, bx1, by1 = np.inf, np.inf, -np.inf, -np.inf
    for c in range(nc):
        x, y = cand[c, 0], cand[c, 1]
        if x >= bx0 and x <= bx1 and y >= by0 and y <= by1:
            continue  # cannot widen the box
        if _admissible(x, y, x0, y0, x1, y1, tol, frame, cs, mc):
            bx0, bx1 = min(bx0, x), max(bx1, x)
            by0, by1 = min(by0, y), max(by1, y)
    if bx1 < bx0:
        return False, x0, y0, x1, y1
    pad = 1e-9 * max(bx1 - bx0, by1 - by0) + 1e-15
    return (True, max(x0, bx0 - pad), max(y0, by0 - pad), min(x1, bx1 + pad),
            min(y1, by1 + pad))


@njit(cache=True)
def _clip(poly, k, out, axis, level, keep_above):
    """Sutherland-Hodgman: the convex polygon poly[:k] cut by the half-plane
    coordinate ``axis`` >= level (keep_above) or <= level, into out; returns its size."""
    n = 0
    for i in range(k):
        j = (i + 1) % k
        a, b = poly[i, axis], poly[j, axis]
        ina = a >= level if keep_above else a <= level
        inb = b >= level if keep_above else b <= level
        if ina:
            out[n, 0], out[n, 1] = poly[i, 0], poly[i, 1]
            n += 1
        if ina != inb:
            f = (level - a) / (b - a)
            out[n, axis] = level
            out[n, 1 - axis] = poly[i, 1 - axis] + f * (poly[j, 1 - axis] - poly[i, 1 - axis])
            n += 1
    return n


@njit(cache=True)
def free_hull(txy, tr, t, rho, lo, hi, poly, tmp):
    """A convex polygon holding triangle t's free region for radius rho (its vertex disks
    only) within [lo, hi]^2: its vertices, counter-clockwise, into poly (2 HULL, 2). Returns
    (vertices, area); 0 vertices: the region is empty (or of zero area).

    The region is bounded by t's edges and by arcs of the circles |p - c_i| = r_i + rho
    about t's corners, each of less than a half turn (t's angle there) and bulging into
    the region, so the region lies in the convex hull of its corners: the crossings of
    the circles with the edges and with each other that lie in it. The hull is widened
    about its centroid by rounding slack. ``tmp`` (2 HULL, 2) is scratch."""
    m = 0
    for c in range(_corner_crossings(txy, tr, t, rho, tmp)):
        if m < HULL and _in_free_region(tmp[c, 0], tmp[c, 1], txy, tr, t, rho):
            tmp[m, 0], tmp[m, 1] = tmp[c, 0], tmp[c, 1]
            m += 1
    if m < 3:
        return 0, 0.0
    # convex hull (monotone chain) of tmp[:m], sorted by x then y
    for i in range(1, m):
        x, y = tmp[i, 0], tmp[i, 1]
        j = i - 1
        while j >= 0 and (tmp[j, 0] > x or (tmp[j, 0] == x and tmp[j, 1] > y)):
            tmp[j + 1, 0], tmp[j + 1, 1] = tmp[j, 0], tmp[j, 1]
            j -= 1
        tmp[j + 1, 0], tmp[j + 1, 1] = x, y
    k = 0
    for rnd in range(2):
        base = k
        for c in range(m):
            i = c if rnd == 0 else m - 1 - c
            while k >= base + 2 and (
                    (poly[k - 1, 0] - poly[k - 2, 0]) * (tmp[i, 1] - poly[k - 2, 1])
                    - (poly[k - 1, 1] - poly[k - 2, 1]) * (tmp[i, 0] - poly[k - 2, 0])) <= 0.0:
                k -= 1
            poly[k, 0], poly[k, 1] = tmp[i, 0], tmp[i, 1]
            k += 1
        k -= 1  # the last point of each chain starts the other
    if k < 3:
        return 0, 0.0
    # within the walls (the polygon may gain one vertex a side)
    for side in range(4):
        beyond = False
        for i in range(k):
            v = poly[i, side // 2]
            beyond = beyond or (v < lo if side % 2 == 0 else v > hi)
        if not beyond:
            continue
        if side % 2 == 0:
            k = _clip(poly, k, tmp, side // 2, lo, True)
        else:
            k = _clip(poly, k, tmp, side // 2, hi, False)
        for i in range(k):
            poly[i, 0], poly[i, 1] = tmp[i, 0], tmp[i, 1]
        if k < 3:
            return 0, 0.0
    gx, gy = 0.0, 0.0
    for i in range(k):
        gx += poly[i, 0] / k
        gy += poly[i, 1] / k
    area = 0.0
    for i in range(k):
        poly[i, 0] += (poly[i, 0] - gx) * 1e-9 + (1e-15 if poly[i, 0] > gx else -1e-15)
        poly[i, 1] += (poly[i, 1] - gy) * 1e-9 + (1e-15 if poly[i, 1] > gy else -1e-15)
    for i in range(k):
        j = (i + 1) % k
        area += poly[i, 0] * poly[j, 1] - poly[j, 0] * poly[i, 1]
    return k, 0.5 * area


@njit(cache=True)
def free_hulls(txy, tr, count, rho, zero_bc):
    """:func:`free_hull` of triangles 0..count-1: (vertices (v, 2), offsets (count + 1,),
    areas (count,)); triangle t's polygon is vertices[offsets[t]:offsets[t + 1]]."""
    lo, hi = (rho, 1.0 - rho) if zero_bc else (0.0, 1.0)
    poly = np.empty((2 * HULL, 2))
    tmp = np.empty((2 * HULL, 2))
    verts = np.empty((max(16, 6 * count), 2))
    offsets = np.zeros(count + 1, dtype=np.int64)
    areas = np.zeros(count)
    n = 0
    for t in range(count):
        k, area = free_hull(txy, tr, t, rho, lo, hi, poly, tmp)
        if n + k > verts.shape[0]:
            grown = np.empty((2 * verts.shape[0] + k, 2))
            grown[:n] = verts[:n]
            verts = grown
        verts[n:n + k] = poly[:k]
        n += k
        offsets[t + 1] = n
        areas[t] = area
    return verts[:n], offsets, areas


@njit(cache=True)
def hull_candidate(verts, offsets, t, txy, tr, rho, periodic, rng):
    """A uniform point of triangle t's polygon (:func:`free_hulls`; a fan triangle by area,
    then a uniform point of it); (ok, x, y), ok when it lies in triangle t, inside the
    walls and clear of the three vertex disks."""
    a, k = offsets[t], offsets[t + 1] - offsets[t]
    ax, ay = verts[a, 0], verts[a, 1]
    total = 0.0
    for i in range(1, k - 1):
        total += ((verts[a + i, 0] - ax) * (verts[a + i + 1, 1] - ay)
                  - (verts[a + i, 1] - ay) * (verts[a + i + 1, 0] - ax))
    pick = rng.random() * total
    i = 1
    while i < k - 2:
        part = ((verts[a + i, 0] - ax) * (verts[a + i + 1, 1] - ay)
                - (verts[a + i, 1] - ay) * (verts[a + i + 1, 0] - ax))
        if pick < part:
            break
        pick -= part
        i += 1
    u, v = rng.random(), rng.random()
    if u + v > 1.0:
        u, v = 1.0 - u, 1.0 - v
    bx, by = verts[a + i, 0] - ax, verts[a + i, 1] - ay
    cx, cy = verts[a + i + 1, 0] - ax, verts[a + i + 1, 1] - ay
    x, y = ax + u * bx + v * cx, ay + u * by + v * cy
    if periodic:
        if x < 0.0 or x >= 1.0 or y < 0.0 or y >= 1.0:
            return False, x, y
    elif x < rho or x > 1.0 - rho or y < rho or y > 1.0 - rho:
        return False, x, y
    return _in_triangle_clear(x, y, rho, t, txy, tr), x, y
