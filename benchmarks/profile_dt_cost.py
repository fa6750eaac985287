"""Where a DT packing spends its work: candidates drawn per disk against the disk index.

The triangulation-box sampler (``dt.pack(..., sampler="boxes")``, the one before issue 28)
is driven here disk by disk through ``dt._place`` with the same batches and the same
random stream as ``dt.pack`` (so the same packing), which gives the candidates each disk
drew; the cell sampler (``sampler="cells"``) counts them itself. Output: an .npz with the
per-disk counts, printed summaries (by tenth of the disk index) and the rebuild log.

    python benchmarks/profile_dt_cost.py --N 20000 --ratio 100 --bc zero --phi 0.95
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time

import numpy as np

from fracpack.dt import grid
from fracpack.dt import place as dt
from fracpack.disks import power_law_disks
from fracpack.errors import PackingFailed


def boxes_per_disk(radii, bc, rng, rebuild_fraction=0.5, max_failures=200_000,
                   triangulation="power"):
    """dt.pack's loop (sampler boxes) one disk at a time: (placed, candidates per disk, log)."""
    rad = np.ascontiguousarray(radii, dtype=np.float64)
    n_total = len(rad)
    periodic = bc == "periodic"
    pos = np.zeros((n_total, 2))
    level_of, ncell, offset, head, nxt = grid._grid(rad)
    per_disk = np.zeros(n_total, dtype=np.int64)
    log = []
    placed = 0
    while placed < n_total:
        t0 = time.perf_counter()
        txy, tr = dt._triangulate(pos[:placed], rad[:placed], bc, triangulation)
        g = dt._triangle_bounds(txy, tr, not periodic)
        order = np.argsort(-g, kind="stable")
        order = order[np.isfinite(g[order])]
        txy, tr = txy[order], tr[order]
        neg_g = -g[order]
        stop = min(n_total, placed + max(64, int(rebuild_fraction * placed)))
        count = int(np.searchsorted(neg_g, -rad[stop - 1], side="right"))
        box = dt._free_boxes(txy, tr, count, rad[stop - 1], not periodic)
        cum_area = np.cumsum(box[:, 2] * box[:, 3])
        t1 = time.perf_counter()
        k = placed
        status = dt._BATCH_DONE
        while k < stop:
            status, new, attempts = dt._place(
                pos, rad, level_of, k, k + 1, txy, tr, neg_g, box, cum_area, ncell, offset,
                head, nxt, periodic, False, int(max_failures), rng)
            per_disk[k] += attempts
            if new == k:
                break
            k = new
        t2 = time.perf_counter()
        log.append((placed, k, int(per_disk[placed:k + 1].sum()), t1 - t0, t2 - t1))
        fresh = k == placed
        placed = k
        if status != dt._BATCH_DONE and fresh:
            break
    return placed, per_disk, log


def summary(per_disk, placed, parts=10):
    n = len(per_disk)
    rows = []
    for p in range(parts):
        lo, hi = p * n // parts, (p + 1) * n // parts
        hi_p = min(hi, placed)
        if hi_p <= lo:
            break
        c = per_disk[lo:hi_p]
        rows.append((lo, hi_p, float(c.mean()), float(np.percentile(c, 99)), int(c.max())))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--D", type=float, default=1.5)
    ap.add_argument("--N", type=int, default=20000)
    ap.add_argument("--ratio", type=float, default=100)
    ap.add_argument("--bc", default="zero")
    ap.add_argument("--phi", type=float, default=0.95)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sampler", default="boxes", choices=["boxes", "cells"])
    ap.add_argument("--out", default=None, help=".npz for the per-disk counts")
    args = ap.parse_args()
    ds = power_law_disks(args.D, args.N, args.phi, ratio=args.ratio)
    warm = power_law_disks(1.5, 500, 0.7, m=1)
    dt.pack(warm.radii, args.bc, np.random.default_rng(0))
    if args.sampler == "cells":
        dt.pack(warm.radii, args.bc, np.random.default_rng(0), sampler="cells")
    c0, t0 = time.process_time(), time.perf_counter()
    if args.sampler == "boxes":
        placed, per_disk, log = boxes_per_disk(ds.radii, args.bc,
                                               np.random.default_rng(args.seed))
        extra = {}
    else:
        try:
            _, st = dt.pack(ds.radii, args.bc, np.random.default_rng(args.seed),
                            sampler="cells")
            placed = ds.N
        except PackingFailed as err:
            st, placed = err.stats, err.placed
        per_disk = st.per_disk
        log = st.log
        extra = {"cells": st.cells}
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    out = dict(vars(args), R_over_a=round(ds.ratio, 1), placed=int(placed),
               wall_s=round(wall, 3), cpu_s=round(cpu, 3),
               candidates=int(per_disk.sum()), rebuilds=len(log),
               rebuild_s=round(sum(r[-2] for r in log), 3),
               place_s=round(sum(r[-1] for r in log), 3),
               load=os.getloadavg()[0],
               peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024, **extra)
    print(json.dumps(out))
    print("disk index range | mean candidates | p99 | max")
    for lo, hi, mean, p99, mx in summary(per_disk, placed):
        print(f"{lo}-{hi} | {mean:.1f} | {p99:.0f} | {mx}")
    if args.out:
        np.savez(args.out, per_disk=per_disk, radii=ds.radii, placed=placed,
                 log=np.array(log, dtype=float), meta=json.dumps(out))


if __name__ == "__main__":
    main()
