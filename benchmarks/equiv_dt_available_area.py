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
placed disk through DT's own grid, which is exact and needs no triangulation at all.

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
    ap.add_argument("--samplers", default="boxes,cells",
                    help="comma-separated, the first the reference of the z: boxes, brute, "
                         + ", ".join(VARIANTS))
    args = ap.parse_args()
    ds = power_law_disks(1.5, args.N, args.phi, ratio=args.ratio)
    a = ds.radii[-1]
    periodic = args.bc == "periodic"
    names = args.samplers.split(",")
    res, cost = {}, {}
    for name in names:
        if name in VARIANTS:
            cell_sampler.BOX_DRAWS, cell_sampler.ROOT_COST = VARIANTS[name]
        c0 = time.process_time()
        rows = []
        for t in range(args.trials):
            if name == "brute":
                positions, _ = brute_rsa(ds.radii, periodic, args.seed * 100_003 + t)
            else:
                positions = dt.pack(ds.radii, args.bc, trial_rng(args.seed, t),
                                    sampler="boxes" if name == "boxes" else "cells")[0].positions
            x = np.random.default_rng(t).random((args.points, 2))
            c = clearance(positions, ds.radii, x, RHOS.max() * a, periodic)
            rows.append([np.mean(c >= rho * a) for rho in RHOS])
        res[name], cost[name] = np.array(rows), time.process_time() - c0
    ref, others = names[0], names[1:]
    print(f"D = 1.5, N = {args.N}, R/a = {ds.ratio:.0f}, {args.bc}, phi = {args.phi}, "
          f"{args.trials} trials each (trial_rng({args.seed}, t)), {args.points} points a "
          "trial; CPU s: " + ", ".join(f"{n} {cost[n]:.1f}" for n in names), "",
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
