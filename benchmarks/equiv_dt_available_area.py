"""The voids DT leaves, box sampler against cell sampler (issue 28): available area A(rho).

A(rho) is the fraction of the box where one more disk of radius rho would fit after the
packing (its centre at least r_j + rho from every centre c_j and, zero BC, rho from the
walls): the void structure that Table II's pores measure, which M(r) and the nearest
gaps barely see. Per trial, A at rho/a in RHOS from the exact clearance
min_j (|p - c_j| - r_j) at uniform points p (the same points for every sampler); z of
the trial means as in equiv_dt_samplers.py.

Variants of the cell sampler, to find which part of it moves A: ``cells`` (as packed),
``polygons`` (its box phase alone, on the grown triangulation: its cells never made) and
``cellsonly`` (every disk from its cells); and ``brute``, the reference: RSA by uniform
darts over the whole box (or, zero BC, over [rho, 1 - rho]^2), each tested against every
placed disk through DT's own grid, which is exact and needs no triangulation at all; and
``pixeldarts``, the same RSA with its darts restricted to the pixels that no placed disk's
exclusion circle (radius r_j + a) wholly covers, which holds every later admissible
centre: exact as well, and cheap near saturation.

    python benchmarks/equiv_dt_available_area.py --bc periodic --phi 0.945 --trials 40 \\
        --seed 41 --samplers brute,boxes,cells   # the table printed (dt-samplers-equiv.md)
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from fracpack.disks import power_law_disks, trial_rng
from fracpack.dt import cell_sampler
from fracpack.dt import place as dt
from fracpack.dt.grid import _grid, _grid_insert, _overlaps

#: probe radii of A, in units of a
RHOS = np.array([0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0])
#: the cell sampler's (BOX_DRAWS, ROOT_COST) of each variant
VARIANTS = {"cells": (cell_sampler.BOX_DRAWS, cell_sampler.ROOT_COST),
            "polygons": (cell_sampler.BOX_DRAWS, 10**12), "cellsonly": (0, 0)}


@njit(cache=True)
def _darts(rad, periodic, seed, pos, level_of, ncell, offset, head, nxt):
    np.random.seed(seed)
    darts = 0
    for k in range(len(rad)):
        lo = 0.0 if periodic else rad[k]
        while True:
            darts += 1
            x = lo + (1.0 - 2.0 * lo) * np.random.random()
            y = lo + (1.0 - 2.0 * lo) * np.random.random()
            if not _overlaps(x, y, rad[k], pos, rad, ncell, offset, head, nxt, periodic):
                pos[k, 0], pos[k, 1] = x, y
                _grid_insert(k, x, y, level_of[k], ncell, offset, head, nxt)
                break
    return darts


def brute_rsa(rad, periodic, seed):
    """Exact RSA by uniform darts over the box: (positions (N, 2), darts thrown)."""
    pos = np.full((len(rad), 2), np.nan)
    level_of, ncell, offset, head, nxt = _grid(rad)
    darts = _darts(rad, periodic, seed, pos, level_of, ncell, offset, head, nxt)
    return pos, darts


@njit(cache=True)
def _pixel_darts(rad, periodic, seed, P, max_darts, first, pos, level_of, ncell, offset, head,
                 nxt):
    np.random.seed(seed)
    h = 1.0 / P
    a = rad[-1]
    ids = np.arange(P * P).astype(np.int32)   # the uncovered pixels first, ...
    where = np.arange(P * P).astype(np.int32)  # ... and where each pixel is in ids
    live = P * P
    darts = 0
    for k in range(len(rad)):
        rho = rad[k]
        lo = 0.0 if periodic else rho
        tries = 0
        x, y = pos[k, 0], pos[k, 1]  # disks below ``first`` are given
        while k >= first:
            if live == 0 or tries >= max_darts:
                return -1
            darts += 1
            tries += 1
            p = ids[min(int(np.random.random() * live), live - 1)]
            x = (p % P + np.random.random()) * h
            y = (p // P + np.random.random()) * h
            if x < lo or x > 1.0 - lo or y < lo or y > 1.0 - lo:
                continue
            if not _overlaps(x, y, rho, pos, rad, ncell, offset, head, nxt, periodic):
                break
        pos[k, 0], pos[k, 1] = x, y
        _grid_insert(k, x, y, level_of[k], ncell, offset, head, nxt)
        # drop the pixels wholly inside |p - c_k| < r_k + a: no later centre (radius >= a)
        # can lie there
        s = rad[k] + a
        s2 = s * s * (1.0 - 1e-12)
        for jy in range(int(np.floor((y - s) * P)), int(np.floor((y + s) * P)) + 1):
            dy = max(abs(jy * h - y), abs((jy + 1) * h - y))
            if (not periodic and (jy < 0 or jy >= P)) or dy * dy >= s2:
                continue
            for jx in range(int(np.floor((x - s) * P)), int(np.floor((x + s) * P)) + 1):
                dx = max(abs(jx * h - x), abs((jx + 1) * h - x))
                if (not periodic and (jx < 0 or jx >= P)) or dx * dx + dy * dy >= s2:
                    continue
                q = (jy % P) * P + jx % P
                i = where[q]
                if i < live:
                    last = ids[live - 1]
                    ids[i], where[last] = last, i
                    ids[live - 1], where[q] = q, live - 1
                    live -= 1
    return darts


def pixel_darts_rsa(rad, periodic, seed, pixels=4096, max_darts=10**9, placed=None):
    """Exact RSA by uniform darts over the pixels (``pixels`` x ``pixels``) that no disk's
    exclusion circle r_j + a wholly covers: the same distribution as :func:`brute_rsa`
    (those pixels hold every admissible centre of every later disk, and a dart is uniform
    over them), at a fraction of its darts near saturation. ``placed`` (j, 2): the centres
    of the first j disks, given. (positions (N, 2), darts); raises where a disk finds no
    place in ``max_darts`` darts."""
    pos = np.full((len(rad), 2), np.nan)
    first = 0 if placed is None else len(placed)
    if first:
        pos[:first] = placed
    level_of, ncell, offset, head, nxt = _grid(rad)
    darts = _pixel_darts(rad, periodic, seed, pixels, max_darts, first, pos, level_of, ncell,
                         offset, head, nxt)
    if darts < 0:
        raise RuntimeError(f"pixel darts: a disk found no place in {max_darts} darts")
    return pos, darts


def pack_positions(name, rad, bc, seed, trial, placed=None):
    """Trial ``trial`` of seed ``seed`` packed by sampler ``name``: ``boxes``, ``cells``
    (with its module constants as they stand), ``brute`` or ``pixeldarts`` (the exact RSA
    references, seeded seed * 100003 + trial); ``placed`` (j, 2): the first j centres,
    given (not with brute). (centres (N, 2), dt.pack's DTStats or None)."""
    if name == "brute":
        assert placed is None
        return brute_rsa(rad, bc == "periodic", seed * 100_003 + trial)[0], None
    if name == "pixeldarts":
        return pixel_darts_rsa(rad, bc == "periodic", seed * 100_003 + trial,
                               placed=placed)[0], None
    packing, stats = dt.pack(rad, bc, trial_rng(seed, trial), placed_positions=placed,
                             sampler="boxes" if name == "boxes" else "cells")
    return packing.positions, stats


def clearance(pos, rad, x, reach, periodic):
    """min_j (|x - c_j| - r_j) (and the wall distance, zero BC) at the points x (n, 2),
    exact where below ``reach``: one tree per factor 2 of radii, each queried within reach
    plus its largest radius."""
    edges = [rad.max() * 1.0001]
    while edges[-1] > rad.min():
        edges.append(edges[-1] / 2)
    c = np.full(len(x), np.inf)
    for hi, lo in zip(edges[:-1], edges[1:]):
        sel = (rad <= hi) & (rad > lo)
        if not sel.any():
            continue
        r = rad[sel]
        d, j = cKDTree(pos[sel], boxsize=1.0 if periodic else None).query(
            x, k=16, distance_upper_bound=reach + r.max())
        assert np.all(np.isinf(d[:, -1])), "more than 16 disks of one class within reach"
        ok = np.isfinite(d)
        c = np.minimum(c, np.where(ok, d - r[np.where(ok, j, 0)], np.inf).min(axis=1))
    if not periodic:
        c = np.minimum(c, np.minimum(np.minimum(x[:, 0], 1 - x[:, 0]),
                                     np.minimum(x[:, 1], 1 - x[:, 1])))
    return c


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--N", type=int, default=5000)
    ap.add_argument("--ratio", type=float, default=100)
    ap.add_argument("--bc", default="periodic")
    ap.add_argument("--phi", type=float, default=0.945)
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--seed", type=int, default=41)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--keep", type=int, default=0,
                    help="disks fixed before each trial (exact RSA by pixeldarts)")
    ap.add_argument("--head-seed", type=int, default=50)
    ap.add_argument("--samplers", default="boxes,cells",
                    help="comma-separated, the first the reference of the z: boxes, brute, "
                         "pixeldarts, "
                         + ", ".join(VARIANTS))
    args = ap.parse_args()
    ds = power_law_disks(1.5, args.N, args.phi, ratio=args.ratio)
    a = ds.radii[-1]
    periodic = args.bc == "periodic"
    head = (pack_positions("pixeldarts", ds.radii, args.bc, args.head_seed, 0)[0][:args.keep]
            if args.keep else None)
    names = args.samplers.split(",")
    res, cost = {}, {}
    for name in names:
        if name in VARIANTS:
            cell_sampler.BOX_DRAWS, cell_sampler.ROOT_COST = VARIANTS[name]
        c0 = time.process_time()
        rows = []
        for t in range(args.trials):
            positions = pack_positions(name, ds.radii, args.bc, args.seed, t, placed=head)[0]
            x = np.random.default_rng(t).random((args.points, 2))
            c = clearance(positions, ds.radii, x, RHOS.max() * a, periodic)
            rows.append([np.mean(c >= rho * a) for rho in RHOS])
        res[name], cost[name] = np.array(rows), time.process_time() - c0
    ref, others = names[0], names[1:]
    print(f"D = 1.5, N = {args.N}, R/a = {ds.ratio:.0f}, {args.bc}, phi = {args.phi}, "
          f"{args.trials} trials each (trial_rng({args.seed}, t)), {args.points} points a "
          + (f"trial, disks 0-{args.keep - 1} fixed (pixeldarts, seed {args.head_seed})"
             if args.keep else "trial")
          + "; CPU s: " + ", ".join(f"{n} {cost[n]:.1f}" for n in names), "",
          "| rho/a | " + " | ".join(f"A {n}" for n in names) + " | "
          + " | ".join(f"z {n} - {ref}" for n in others) + " |",
          "|---|" + "---|" * (2 * len(names) - 1), sep="\n")
    for i, rho in enumerate(RHOS):
        mean = {n: res[n][:, i].mean() for n in names}
        se = {n: res[n][:, i].std(ddof=1) / np.sqrt(args.trials) for n in names}
        print(f"| {rho:.2f} | " + " | ".join(f"{mean[n]:.4e} ± {se[n]:.1e}" for n in names)
              + " | " + " | ".join(f"{(mean[n] - mean[ref]) / np.hypot(se[n], se[ref]):+.2f}"
                                   for n in others) + " |")

if __name__ == "__main__":
    main()
