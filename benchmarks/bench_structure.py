"""Speed against error of the structure analysis (fracpack.structure).

S(q): exact Debye sum, pair histogram + J0, NUFFT on the exact polar grid at several
tolerances (zero BC); NUFFT on lattice shells, binned-density FFT and the direct lattice
sum (periodic BC), on real DT packings of the study's disk sets at N = 1e4 and 1.25e5.
M(r): the cell-list pair counter against all pairs and scipy's cKDTree at N = 125000 and
900000. Writes benchmarks/results/structure.md.

Errors are max |S/S_ref - 1| over the whole q grid and over the study's fit range
(q*R in [5, 300]). Times are wall seconds; "core s" multiplies by the threads used, so
that methods running on different numbers of cores compare fairly. At N = 1.25e5 the
exact Debye sum runs on a few q values only and its time is scaled to the full grid.

Usage: python benchmarks/bench_structure.py [--quick] [--out FILE]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange
from scipy.special import j0 as sj0

from fracpack.structure.mass_radius import mass_radius
from fracpack.structure.periodic import (shell_edges, shell_strides, shell_vectors,
                                         structure_factor_periodic)
from fracpack.structure.references import (mass_radius_exact, structure_factor_debye,
                                           structure_factor_direct)
from fracpack.structure.zero_bc import structure_factor_zero
from fracpack.disks import power_law_disks, trial_rng
from fracpack.dt import highest

FIT_QR = (5.0, 300.0)
NOTES: list[str] = []


def packing(D, N, m, bc, phi, seed=1):
    disks = power_law_disks(D, N, phi, m=m)
    p = highest.pack_power_law(disks, bc, lambda: trial_rng(seed, 0), progress=False,
                          policy="highest", phi_step=0.005,
                          attrs=dict(disks.attrs(), seed=seed, trial=0))
    NOTES.append(f"{'DT'} D = {D}, N = {N}, m = {m}, R/a = {disks.ratio:.0f}, {bc} BC: "
                 f"phi = {p.phi:.4f}, R = {p.radii.max():.4f} box")
    return p.positions, p.radii


def timed(f, *a, **k):
    t = time.perf_counter()
    out = f(*a, **k)
    return out, time.perf_counter() - t


@njit(cache=True, parallel=True)
def _pair_hist(pos, h, nbins, nblocks):
    n = pos.shape[0]
    hist = np.zeros((nblocks, nbins), dtype=np.int64)
    for b in prange(nblocks):
        for i in range(b, n, nblocks):
            for j in range(i + 1, n):
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                k = int(np.sqrt(dx * dx + dy * dy) / h)
                if k < nbins:
                    hist[b, k] += 1
    return hist.sum(axis=0)


def pair_hist_S(pos, q, h=1e-5):
    """S from a histogram of pair distances (bin h, box units) and J0 at bin centres."""
    nb = int(np.ceil(np.sqrt(2.0) / h)) + 1
    hist = _pair_hist(pos, h, nb, 4 * numba.get_num_threads())
    nz = np.nonzero(hist)[0]
    rc = (nz + 0.5) * h
    S = np.empty(q.size)
    for k in range(q.size):
        S[k] = 1 + 2 * np.dot(hist[nz], sj0(q[k] * rc)) / len(pos)
    return S


def fft_periodic_S(pos, q, grid, max_vectors):
    """Shell means of |rho|^2/N from a cloud-in-cell density on grid^2 cells, deconvolved."""
    g = grid
    x = pos * g
    i0 = np.floor(x - 0.5).astype(np.int64)
    f = x - 0.5 - i0
    rho = np.zeros((g, g))
    for dx in (0, 1):
        for dy in (0, 1):
            w = (f[:, 0] if dx else 1 - f[:, 0]) * (f[:, 1] if dy else 1 - f[:, 1])
            np.add.at(rho, ((i0[:, 0] + dx) % g, (i0[:, 1] + dy) % g), w)
    F = np.fft.fft2(rho)
    edges = shell_edges(q)
    S = np.full(q.size, np.nan)
    nmax = g // 2
    strides = shell_strides(edges, max_vectors)
    for k in range(q.size):
        qx, qy = shell_vectors(edges[k], edges[k + 1], strides[k])
        nx = np.rint(qx / (2 * np.pi)).astype(np.int64)
        ny = np.rint(qy / (2 * np.pi)).astype(np.int64)
        ok = (np.abs(nx) < nmax) & (np.abs(ny) < nmax)
        if not ok.any() or not ok.all():
            continue
        win = (np.sinc(nx / g) * np.sinc(ny / g)) ** 2
        val = np.abs(F[nx % g, ny % g]) ** 2 / win**2
        S[k] = val.mean() / len(pos)
    return S


def relerr(S, ref, qR, lo=None, hi=None):
    sel = np.isfinite(S) & np.isfinite(ref)
    if lo is not None:
        sel &= (qR >= lo) & (qR <= hi)
    if not sel.any():
        return np.nan
    return float(np.max(np.abs(S[sel] / ref[sel] - 1)))


def fmt(v, spec=".2e"):
    return "n/a" if v is None or not np.isfinite(v) else format(v, spec)


def _scene(N, m, bc, nq):
    """A D = 1.5 DT packing at phi 0.95 and the S(q) grid of the benchmark:
    (positions, R, qR, q, numba threads)."""
    pos, radii = packing(1.5, N, m, bc, 0.95)
    R = radii.max()
    qR = np.geomspace(0.1, 3000, nq)
    return pos, R, qR, qR / R, numba.get_num_threads()


def bench_S_zero(rows, N, m, nq, n_exact_sub, log):
    pos, R, qR, q, nthr = _scene(N, m, "zero", nq)
    log(f"S zero N={N}: R={R:.4f}, q_max={q[-1]:.3g}")
    structure_factor_debye(pos[:50], q[:2])  # compile
    if n_exact_sub is None:
        ref, t_ex = timed(structure_factor_debye, pos, q)
        t_ex_full, note = t_ex, ""
        sub = np.arange(nq)
    else:
        sub = np.unique(np.concatenate([
            np.searchsorted(qR, np.geomspace(FIT_QR[0], FIT_QR[1], n_exact_sub - 2)),
            [nq // 10, nq - 1]]))
        refs, t_ex = timed(structure_factor_debye, pos, q[sub])
        ref = np.full(nq, np.nan)
        ref[sub] = refs
        t_ex_full, note = t_ex * nq / sub.size, f" (from {sub.size} q, scaled)"
    rows.append(["zero", N, "exact Debye (numba)", nthr, fmt(t_ex_full, ".1f") + note,
                 fmt(t_ex_full * nthr, ".1f"), "0 (reference)", "0 (reference)", "1"])
    for eps in (1e-4, 1e-6, 1e-9):
        (S, nang), t = timed(structure_factor_zero, pos, q, eps=eps, nthreads=1)
        rows.append(["zero", N, f"NUFFT polar, eps {eps:g}", 1, fmt(t, ".2f"), fmt(t, ".2f"),
                     fmt(relerr(S, ref, qR)), fmt(relerr(S, ref, qR, *FIT_QR)),
                     fmt(t_ex_full * nthr / t, ".0f")])
        log(f"  NUFFT eps {eps:g}: {t:.2f} s, {nang.sum()} wavevectors")
    S, t = timed(pair_hist_S, pos, q)
    rows.append(["zero", N, "pair histogram (h=1e-5) + J0", nthr, fmt(t, ".1f"),
                 fmt(t * nthr, ".1f"), fmt(relerr(S, ref, qR)), fmt(relerr(S, ref, qR, *FIT_QR)),
                 fmt(t_ex_full * nthr / (t * nthr), ".0f")])
    log(f"  pair histogram {t:.1f} s")


def bench_S_periodic(rows, N, m, nq, n_direct_sub, log):
    pos, R, qR, q, nthr = _scene(N, m, "periodic", nq)
    mv = 20000
    log(f"S periodic N={N}: R={R:.4f}")
    edges = shell_edges(q)
    sub = np.unique(np.searchsorted(qR, np.geomspace(FIT_QR[0], 3000, n_direct_sub)).clip(0, nq - 1))
    structure_factor_direct(pos[:10], np.ones((2, 2)))
    ref = np.full(nq, np.nan)
    t_dir, nvec_sub = 0.0, 0
    strides = shell_strides(edges, mv)
    for k in sub:
        qx, qy = shell_vectors(edges[k], edges[k + 1], strides[k])
        if qx.size:
            v, t = timed(structure_factor_direct, pos, np.stack([qx, qy], 1))
            ref[k], t_dir, nvec_sub = v.mean(), t_dir + t, nvec_sub + qx.size
    (S12, nvec), _ = timed(structure_factor_periodic, pos, q, eps=1e-12,
                           max_vectors=mv, nthreads=1)
    t_dir_full = t_dir * nvec.sum() / max(nvec_sub, 1)
    rows.append(["periodic", N, "direct lattice sum (numba)", nthr,
                 fmt(t_dir_full, ".1f") + f" (from {sub.size} shells, scaled)",
                 fmt(t_dir_full * nthr, ".1f"), "0 (reference)", "0 (reference)", "1"])
    for eps in (1e-4, 1e-6, 1e-9):
        (S, _), t = timed(structure_factor_periodic, pos, q, eps=eps, max_vectors=mv,
                          nthreads=1)
        rows.append(["periodic", N, f"folded type-1 NUFFT, eps {eps:g} "
                     f"(all q vs eps 1e-12: {relerr(S, S12, qR):.1e})", 1, fmt(t, ".2f"),
                     fmt(t, ".2f"), fmt(relerr(S, ref, qR)), fmt(relerr(S, ref, qR, *FIT_QR)),
                     fmt(t_dir_full * nthr / t, ".0f")])
        log(f"  NUFFT eps {eps:g}: {t:.2f} s, {nvec.sum()} vectors; "
            f"vs eps 1e-12 everywhere: {relerr(S, S12, qR):.2e}")
    for g in (1024, 4096):
        S, t = timed(fft_periodic_S, pos, q, g, mv)
        cover = np.isfinite(S)
        rows.append(["periodic", N, f"CIC FFT {g}^2 (qR <= {qR[cover].max():.0f})", 1,
                     fmt(t, ".2f"), fmt(t, ".2f"), fmt(relerr(S, S12, qR)),
                     fmt(relerr(S, S12, qR, *FIT_QR)), fmt(t_dir_full * nthr / t, ".0f")])
        log(f"  FFT {g}: {t:.2f} s")


def bench_S_freud(rows, N, nq, log):
    """freud's StaticStructureFactorDebye (J0 in 2-d) as a peer, on its linear k grid."""
    try:
        import freud
    except ImportError:
        log("  freud not installed: no peer row")
        return
    pos, radii = packing(1.5, N, 2, "zero", 0.9)
    R = radii.max()
    sf = freud.diffraction.StaticStructureFactorDebye(num_k_values=nq, k_max=3000.0 / R,
                                                      k_min=0.1 / R)
    # a box twice the set: the minimum image is then the plain distance (a finite set)
    box = freud.box.Box(Lx=2.0, Ly=2.0, is2D=True)
    pts = np.c_[pos - 0.5, np.zeros(len(pos))]
    _, t = timed(sf.compute, (box, pts))
    k = np.asarray(sf.k_values, dtype=np.float64)
    qR = k * R
    ref, t_ex = timed(structure_factor_debye, pos, k)
    (S, _), t_nu = timed(structure_factor_zero, pos, k, eps=1e-6)
    nthr = numba.get_num_threads()
    for name, val, tt, thr in ((f"freud {freud.__version__} StaticStructureFactorDebye",
                                np.asarray(sf.S_k, dtype=np.float64), t, nthr),
                               ("exact Debye (numba)", ref, t_ex, nthr),
                               ("NUFFT polar, eps 1e-06", S, t_nu, 1)):
        rows.append(["zero", N, name + f" ({nq} linear k)", thr, fmt(tt, ".2f"),
                     fmt(tt * thr, ".2f"), fmt(relerr(val, ref, qR)) if val is not ref else "0",
                     fmt(relerr(val, ref, qR, *FIT_QR)) if val is not ref else "0",
                     fmt(t_ex * nthr / (tt * thr), ".2g")])
    log(f"  freud N={N}: {t:.1f} s, exact {t_ex:.2f} s, NUFFT {t_nu:.2f} s")


def bench_M(rows, label, pos, R, bc, rmax_R, exact, log):
    from scipy.spatial import cKDTree

    r = np.geomspace(1e-4, rmax_R, 300) * R
    nthr = numba.get_num_threads()
    mass_radius(pos[:100], r[:5], bc)
    M, t = timed(mass_radius, pos, r, bc)
    row = [label, len(pos), bc, f"{rmax_R:g}", nthr, fmt(t, ".2f")]
    if exact:
        Me, te = timed(mass_radius_exact, pos, r, bc)
        row += [fmt(te, ".1f"), "yes" if np.array_equal(M, Me) else "NO"]
        if bc == "zero":
            tree = cKDTree(pos)
            c, tk = timed(tree.count_neighbors, tree, r)
            row += [fmt(tk, ".1f"), "yes" if np.array_equal(1 + (c - len(pos)) / len(pos), M)
                    else "NO"]
        else:
            row += ["n/a", "n/a"]
    else:
        row += ["n/a", "n/a", "n/a", "n/a"]
    rows.append(row)
    log(f"M {label} N={len(pos)} {bc} r<={rmax_R}R: {t:.2f} s")


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (a smoke run)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "structure.md"))
    ap.add_argument("--skip-large", action="store_true", help="no N = 1.25e5 S(q), no 9e5 M(r)")
    ap.add_argument("--only-M", action="store_true", help="the M(r) table only")
    args = ap.parse_args()

    def log(msg):
        print(msg, flush=True)

    nq = 60 if args.quick else 300
    srows, mrows = [], []
    t0 = time.time()
    if args.only_M:
        pass
    elif args.quick:
        bench_S_zero(srows, 2000, 2, nq, None, log)
        bench_S_periodic(srows, 2000, 2, nq, 6, log)
    else:
        bench_S_zero(srows, 10000, 2, nq, None, log)
        bench_S_periodic(srows, 10000, 2, nq, 10, log)
        bench_S_freud(srows, 500, nq, log)
        if not args.skip_large:
            bench_S_zero(srows, 125000, 25, nq, 4, log)
            bench_S_periodic(srows, 125000, 25, nq, 5, log)
    nM = 12500 if args.quick else 125000
    pos, radii = packing(1.5, nM, 25, "periodic", 0.955)
    for rmax in (1.0, 3.0):
        bench_M(mrows, NOTES[-1].split(":")[0], pos, radii.max(), "periodic", rmax, rmax == 1.0,
                log)
    pos, radii = packing(1.5, nM, 2, "zero", 0.95)
    bench_M(mrows, NOTES[-1].split(":")[0], pos, radii.max(), "zero", 1.0, True, log)
    if not args.quick and not args.skip_large:
        pos, radii = packing(1.9, 900000, 1, "zero", 0.90)
        # r up to a few R is a large part of the box at R/a = 1361 (R ~ 0.17): 3 R means
        # ~1/3 of all 4e11 pairs, out of reach of exact counting on a small machine
        for rmax in (1.0,):
            bench_M(mrows, NOTES[-1].split(":")[0], pos, radii.max(), "zero", rmax, False, log)

    load = os.getloadavg()
    head = ["BC", "N", "method", "threads", "wall s", "core s", "max rel err (all q)",
            f"max rel err (qR {FIT_QR[0]:g}-{FIT_QR[1]:g})", "reference core s / method core s"]
    mhead = ["packing", "N", "BC", "r_max/R", "threads", "cell list s", "all pairs s",
             "equal", "cKDTree s", "equal"]
    text = [
        "# Structure benchmark",
        "",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs ({platform.processor() or 'cpu'}), "
        f"numba threads {numba.get_num_threads()}; load average at the end "
        f"{load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}. Generated by "
        f"`python benchmarks/bench_structure.py{' --quick' if args.quick else ''}` on "
        f"{time.strftime('%Y-%m-%d')} in {time.time() - t0:.0f} s.",
        "",
        "Packings used (made here by fracpack.dt, phi the highest reached):",
        "",
        *[f"- {n}" for n in NOTES],
        "",
        "## S(q): time against error",
        "",
        f"{nq} log-spaced q with q*R from 0.1 to 3000 on the DT packings above. "
        "Zero BC: reference the "
        "exact Debye sum. Periodic BC: reference the direct sum over the same lattice vectors "
        "(on a subset of shells); the FFT rows are compared with the NUFFT at eps 1e-12 "
        "(itself equal to the direct sums to ~1e-9) and cover only the q their grid resolves. "
        "NUFFT rows run on one core. Where the reference covers a subset of q (N = 1.25e5: "
        "Debye on 4 q, direct sums on 5 shells), the error columns are over that subset.",
        "",
        table(head, srows),
        "",
        "## M(r): exact pair counts, 300 log-spaced r from 1e-4 R to r_max",
        "",
        "The periodic cKDTree column is n/a: it has no minimum image for this layout.",
        "",
        table(mhead, mrows),
        "",
    ]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
