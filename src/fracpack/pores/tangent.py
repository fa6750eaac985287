"""Circles tangent to three generators (disks, or for zero BC the walls of the unit box).

The vertices of the additively weighted Voronoi diagram that :mod:`.exact` walks:
:func:`apollonius` solves for the circles externally tangent to three generators and
says which are local maxima of the clearance; :func:`wall_line` is a wall's tangency
condition.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def wall_line(w):
    # Wall w (index into WALLS) as the tangency condition n.p - rho = d, with n
    # its inward unit normal: rho is the distance of p from the wall line.
    if w == 0:
        return 1.0, 0.0, 0.0
    if w == 1:
        return -1.0, 0.0, -1.0
    if w == 2:
        return 0.0, 1.0, 0.0
    return 0.0, -1.0, -1.0


@njit(cache=True)
def apollonius(g, c, radii):
    # Circles externally tangent to three generators: g[v] < N is disk g[v]
    # with centre c[v] (all in one unwrapped frame), g[v] >= N wall g[v] - N.
    # Unknowns q = (x, y, rho), x and y relative to a reference disk (centre o,
    # radius r0). Each other disk minus the reference gives a linear equation
    # 2 c'.p' + 2 (r - r0) rho = |c'|^2 - r^2 + r0^2, each wall one
    # n.p' - rho = d - n.o; the two planes meet in the line q0 + t w, and the
    # reference's |p'|^2 = (rho + r0)^2 is a quadratic in t. Unlike solving for
    # p(rho), this has no singular case for collinear centres or for two disks
    # in line with a wall normal. Rows (x, y, rho, is_max), NaN where none;
    # is_max: the directions from the centre to the three tangency points
    # surround it (0 inside their triangle), so the clearance falls every way.
    N = radii.shape[0]
    out = np.full((2, 4), np.nan)
    # the smallest disk as the reference: about a large one the quadratic
    # loses digits (2e-13 on a circle of 1e-4 between disks of 0.06 and 2e-4)
    ref = -1
    for v in range(3):
        if g[v] < N and (ref < 0 or radii[g[v]] < radii[g[ref]]):
            ref = v
    if ref < 0:
        return out                  # three walls: the inscribed circle, see exact_pores
    ox, oy = c[ref, 0], c[ref, 1]
    r0 = radii[g[ref]]
    a = np.empty((2, 3))
    b = np.empty(2)
    m = 0
    for v in range(3):
        if v == ref:
            continue
        if g[v] < N:
            px, py, rv = c[v, 0] - ox, c[v, 1] - oy, radii[g[v]]
            a[m, 0], a[m, 1], a[m, 2] = 2.0 * px, 2.0 * py, 2.0 * (rv - r0)
            b[m] = px * px + py * py - rv * rv + r0 * r0
        else:
            nx, ny, d = wall_line(g[v] - N)
            a[m, 0], a[m, 1], a[m, 2] = nx, ny, -1.0
            b[m] = d - nx * ox - ny * oy
        m += 1
    wx = a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]
    wy = a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]
    wz = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    ww = wx * wx + wy * wy + wz * wz
    n0 = a[0, 0] ** 2 + a[0, 1] ** 2 + a[0, 2] ** 2
    n1 = a[1, 0] ** 2 + a[1, 1] ** 2 + a[1, 2] ** 2
    if ww <= 1e-28 * n0 * n1:                 # parallel planes: no line of solutions
        return out
    # q0 = (b0 (a1 x w) + b1 (w x a0)) / |w|^2 solves both planes
    q0x = (b[0] * (a[1, 1] * wz - a[1, 2] * wy) + b[1] * (wy * a[0, 2] - wz * a[0, 1])) / ww
    q0y = (b[0] * (a[1, 2] * wx - a[1, 0] * wz) + b[1] * (wz * a[0, 0] - wx * a[0, 2])) / ww
    q0z = (b[0] * (a[1, 0] * wy - a[1, 1] * wx) + b[1] * (wx * a[0, 1] - wy * a[0, 0])) / ww
    n = math.sqrt(ww)
    wx, wy, wz = wx / n, wy / n, wz / n
    sz = q0z + r0
    A = wx * wx + wy * wy - wz * wz
    B = 2.0 * (q0x * wx + q0y * wy - sz * wz)
    C = q0x * q0x + q0y * q0y - sz * sz
    roots = np.full(2, np.nan)
    if abs(A) < 1e-12:
        if B != 0.0:
            roots[0] = -C / B
    else:
        disc = B * B - 4.0 * A * C
        if disc >= 0.0:
            sq = math.sqrt(disc)
            q = -0.5 * (B + sq) if B >= 0.0 else -0.5 * (B - sq)
            roots[0] = q / A
            if q != 0.0:
                roots[1] = C / q
    ux = np.empty(3)
    uy = np.empty(3)
    for i in range(2):
        t = roots[i]
        rho = q0z + t * wz
        if not rho > 0.0:
            continue
        x, y = q0x + t * wx, q0y + t * wy
        for v in range(3):
            if g[v] < N:
                ux[v], uy[v] = c[v, 0] - ox - x, c[v, 1] - oy - y
            else:
                nx, ny, d = wall_line(g[v] - N)
                ux[v], uy[v] = -nx, -ny
        s0 = ux[0] * uy[1] - uy[0] * ux[1]
        s1 = ux[1] * uy[2] - uy[1] * ux[2]
        s2 = ux[2] * uy[0] - uy[2] * ux[0]
        out[i, 0] = ox + x
        out[i, 1] = oy + y
        out[i, 2] = rho
        out[i, 3] = 1.0 if (s0 > 0 and s1 > 0 and s2 > 0) or (s0 < 0 and s1 < 0 and s2 < 0) \
            else 0.0
    return out
