"""Statistical equivalence of DT's two uniform samplers (issue 28): boxes and cells.

The same disk set, the same trial streams (different bits: the samplers draw
differently), T trials each: M(r) on a log grid, D_f (slope of M over the fit range),
the nearest surface gap of each disk (in units of a) and the fraction of disks within
0.01 a of a neighbour. For each, the difference of the trial means in units of its
standard error (z); with the same distribution, |z| > 3 is rare.

    python benchmarks/equiv_dt_samplers.py          # -> benchmarks/results/dt-samplers-equiv.md
    python benchmarks/equiv_dt_samplers.py --before /tmp/main-src/src
        # the cell sampler of another tree against this one's: a section appended to it
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from fracpack.dt import place as dt
from fracpack.disks import power_law_disks, trial_rng
from fracpack.fit import power_law_fit
from fracpack.structure.mass_radius import mass_radius

HERE = Path(__file__).resolve().parent


def nearest_gaps(pos, rad, bc):
    """Per disk, the smallest surface gap to another disk (box units)."""
    tree = cKDTree(pos, boxsize=1.0 if bc == "periodic" else None)
    reach = 2.0 * rad.max()
    out = np.full(len(rad), np.inf)
    ij = tree.query_pairs(reach + 1e-12, output_type="ndarray")
    i, j = ij[:, 0], ij[:, 1]
    d = pos[i] - pos[j]
    if bc == "periodic":
        d -= np.round(d)
    g = np.hypot(d[:, 0], d[:, 1]) - rad[i] - rad[j]
    np.minimum.at(out, i, g)
    np.minimum.at(out, j, g)
    return out


def observables(packing, bc, r, fit):
    a = packing.radii.min()
    M = mass_radius(packing.positions, r, bc)
    Df = power_law_fit(r, M, *fit).slope
    gaps = nearest_gaps(packing.positions, packing.radii, bc) / a
    return M, Df, float(np.mean(np.minimum(gaps, 10.0))), float(np.mean(gaps < 0.01))


def trial_rows(ds, sampler, args, r, fit):
    """Per trial: (M(r), D_f, mean nearest gap / a, contact fraction), the fraction of disks
    placed from the cells (cells) and the CPU s of all trials."""
    rows, from_cells = [], []
    c0 = time.process_time()
    for t in range(args.trials):
        p, st = dt.pack(ds.radii, args.bc, trial_rng(args.seed, t), sampler=sampler)
        M, Df, gap, contact = observables(p, args.bc, r, fit)
        rows.append((M.tolist(), Df, gap, contact))
        if sampler == "cells":
            from_cells.append(1.0 - st.cell_info[7] / args.N)
    return rows, from_cells, time.process_time() - c0


def by_chance(Ms, zmax, nbig, draws=20000):
    """How often |z| > 2 turns up at the radii with no difference: z drawn normal with the
    trials' correlation between radii (Ms: per sampler, trials x radii, radii of nonzero
    spread). Returns the mean count of |z| > 2, the fraction of draws with at least nbig,
    the fraction whose largest |z| reaches zmax."""
    resid = np.vstack([m - m.mean(axis=0) for m in Ms])
    z = np.random.default_rng(0).multivariate_normal(
        np.zeros(resid.shape[1]), np.corrcoef(resid, rowvar=False), size=draws)
    count = np.sum(np.abs(z) > 2, axis=1)
    return count.mean(), np.mean(count >= nbig), np.mean(np.abs(z).max(axis=1) >= zmax)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--N", type=int, default=5000)
    ap.add_argument("--ratio", type=float, default=100)
    ap.add_argument("--bc", default="periodic")
    ap.add_argument("--phi", type=float, default=0.92)
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=28)
    ap.add_argument("--before", help="compare the cell sampler of this source tree (its src/ "
                    "folder, run in a child) with this tree's, instead of boxes with cells; "
                    "the result is a section appended to --out")
    ap.add_argument("--heading", help="boxes against cells: a section with this heading "
                    "appended to --out (without it, --out is rewritten)")
    ap.add_argument("--change", default="the incremental triangulation",
                    help="with --before: what the section compares (its heading)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", default=str(HERE / "results" / "dt-samplers-equiv.md"))
    args = ap.parse_args()
    ds = power_law_disks(1.5, args.N, args.phi, ratio=args.ratio)
    a = ds.radii[-1]
    r = np.geomspace(2 * a, 0.2, 24)
    fit = (4 * a, 0.1)
    if args.child:
        print(json.dumps(trial_rows(ds, "cells", args, r, fit)))
        return
    res, cost, from_cells = {}, {}, {}
    if args.before:
        names = ("cells before", "cells")
        argv = [sys.executable, __file__, "--child"] + [
            f"--{k}={getattr(args, k)}" for k in ("N", "ratio", "bc", "phi", "trials", "seed")]
        proc = subprocess.run(argv, capture_output=True, text=True, check=True,
                              env=dict(os.environ, PYTHONPATH=args.before))
        got = json.loads(proc.stdout.strip().splitlines()[-1])
        res[names[0]], from_cells[names[0]], cost[names[0]] = got
        res[names[1]], from_cells[names[1]], cost[names[1]] = trial_rows(ds, "cells", args, r,
                                                                          fit)
    else:
        names = ("boxes", "cells")
        for sampler in names:
            res[sampler], from_cells[sampler], cost[sampler] = trial_rows(ds, sampler, args, r,
                                                                          fit)
            print(sampler, "done", round(cost[sampler], 1), "CPU s", flush=True)
    fc = from_cells["cells"]

    def stat(sampler, k):
        v = np.array([row[k] for row in res[sampler]], dtype=float)
        return v.mean(axis=0), v.std(axis=0, ddof=1) / np.sqrt(len(v))

    x, y = names
    flags = " ".join(f"--{k} {getattr(args, k)}" for k in ("N", "bc", "phi", "trials", "seed"))
    if args.before:
        default = args.change == "the incremental triangulation"
        head = [f"## The cell sampler before and after {args.change} "
                f"({args.bc}, {args.trials} trials of trial_rng({args.seed}, t))", "",
                f"`python benchmarks/equiv_dt_samplers.py {flags} --before {args.before}"
                + ("" if default else f" --change '{args.change}'") + "`, "
                f"{time.strftime('%Y-%m-%d %H:%M')}: the cell sampler of the tree "
                f"{args.before}"
                + (" (before: the triangulation rebuilt by qhull at every batch)" if default
                   else "")
                + " against this tree's" + (" (grown incrementally)" if default else "")
                + ": the same disk set and streams, other bits."]
    elif args.heading:
        head = [f"## {args.heading}", "",
                f"`python benchmarks/equiv_dt_samplers.py {flags} --heading '{args.heading}'`, "
                f"{time.strftime('%Y-%m-%d %H:%M')}:"]
    else:
        head = ["# DT samplers, boxes against cells: the same distribution?", "",
                f"`python benchmarks/equiv_dt_samplers.py`, {time.strftime('%Y-%m-%d %H:%M')}:"]
    lines = head[:-1] + [
             head[-1] + f" D = 1.5, N = {args.N}, R/a = {ds.ratio:.0f}, {args.bc}, phi = "
             f"{args.phi}, {args.trials} trials each (trial_rng({args.seed}, t)), load average "
             f"{os.getloadavg()[0]:.1f}; CPU s for all trials of each (packing and "
             f"analysis): {x} {cost[x]:.1f}, {y} {cost[y]:.1f}; disks placed "
             f"from the cells (not the boxes) by the cell sampler: {np.mean(fc):.1%} "
             f"(trial range {min(fc):.1%}-{max(fc):.1%}). z: the "
             f"difference of the trial means over its standard error.", "",
             f"| observable | {x} | {y} | z |", "|---|---|---|---|"]
    for k, name in ((1, f"D_f (M(r) over r/a {fit[0] / a:.0f} to {fit[1] / a:.0f})"),
                    (2, "mean nearest surface gap / a (capped at 10)"),
                    (3, "fraction of disks within 0.01 a of a neighbour")):
        (mb, sb), (mc, sc) = stat(x, k), stat(y, k)
        z = (mc - mb) / np.hypot(sb, sc)
        lines.append(f"| {name} | {mb:.4f} ± {sb:.4f} | {mc:.4f} ± {sc:.4f} | {z:+.2f} |")
    (mb, sb), (mc, sc) = stat(x, 0), stat(y, 0)
    with np.errstate(invalid="ignore"):  # M(2 a) = 1 exactly in both: 0 / 0, no z
        z = (mc - mb) / np.hypot(sb, sc)
        big = np.abs(z) > 2
    spread = ~np.isnan(z)
    mean_big, p_big, p_max = by_chance(
        [np.array([row[0] for row in res[n]])[:, spread] for n in names],
        np.nanmax(np.abs(z)), int(np.sum(big)))
    lines += ["", f"M(r) at {len(r)} radii from 2 a to 0.2 box: largest |z| = "
              f"{np.nanmax(np.abs(z)):.2f} (at r/a = {r[np.nanargmax(np.abs(z))] / a:.1f}; "
              f"M(2 a) = 1 exactly in both, no z); "
              f"|z| > 2 at {int(np.sum(big))} of {len(r)} radii"
              + (f" (r/a {', '.join(f'{v / a:.1f}' for v in r[big])})" if big.any() else "")
              + " (neighbouring radii are correlated).",
              "By chance (no difference; normal z with the trials' correlation between radii, "
              f"20000 draws): |z| > 2 at {mean_big:.2f} radii on average"
              + (f", at {int(np.sum(big))} or more in {p_big:.0%} of draws" if big.any() else "")
              + f"; largest |z| >= {np.nanmax(np.abs(z)):.2f} in {p_max:.0%}; with the 3 "
              f"observables above (each P(|z| > 2) = 0.046) {mean_big + 3 * 0.0455:.2f} "
              "|z| > 2 a section on average.", "",
              f"| r/a | M {x} | M {y} | z |", "|---|---|---|---|"]
    for i in range(0, len(r), 3):
        lines.append(f"| {r[i] / a:.1f} | {mb[i]:.3f} ± {sb[i]:.3f} | {mc[i]:.3f} ± {sc[i]:.3f} "
                     f"| {'-' if np.isnan(z[i]) else f'{z[i]:+.2f}'} |")
    out = Path(args.out)
    if args.before or args.heading:
        old = out.read_text().rstrip("\n") + "\n\n" if out.exists() else ""
        out.write_text(old + "\n".join(lines) + "\n")
    else:
        out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
