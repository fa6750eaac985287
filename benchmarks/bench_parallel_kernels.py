"""One thread against two for each parallel kernel, idle and beside a competing process.

    nice -n 10 python benchmarks/bench_parallel_kernels.py [--N 20000] [--repeats 3]
                                                          [--out benchmarks/results/parallel-kernels.md]

The kernels of one default-scene job each (config.yaml's dt-100 cases: D = 1.5,
N = 20000, R/a = 100, phi = 0.95, both BCs; structure's default grids; pores at the
scene's 8192 pixels): the zero-BC and the periodic S(q), M(r), the pixel pores with
their parameters, and the DT placement. Each runs in this process with numba (and the
zero-BC NUFFT's pool) on 1 and on 2 threads, alternating 1, 2, 1, 2, ... so that the
machine's drifting load hits both alike, first with nothing of ours beside it ("idle":
the machine's other load, reported), then beside one CPU-bound process of the same
niceness (``python -c 'while 1: pass'``, started before and killed after the group).
numba's cache is warmed by a first, untimed call of each kernel, so the times are
compute, not compile.

Reported per kernel and condition: the median wall seconds and the median CPU seconds
(user + sys of this process, all its threads) of each thread count, and the ratio
wall(2 threads) / wall(1 thread): below 1 the second thread pays. The workflow's
``threads:`` follow this table (workflow/rules/structure.smk, pores.smk, dt.smk).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np

from fracpack.disks import power_law_disks, trial_rng
from fracpack.dt import highest
from fracpack.pores import find_pores, pore_parameters
from fracpack.structure.grids import log_grid
from fracpack.structure.mass_radius import mass_radius
from fracpack.structure.periodic import structure_factor_periodic
from fracpack.structure.zero_bc import structure_factor_zero

HERE = Path(__file__).resolve().parent
SCENE = {"D": 1.5, "ratio": 100.0, "phi": 0.95}
PIXELS = 8192


def cpu_seconds() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def pack(bc, N, seed):
    disks = power_law_disks(SCENE["D"], N, SCENE["phi"], ratio=SCENE["ratio"])
    return highest.pack_power_law(disks, bc, lambda: trial_rng(seed, 0), progress=False,
                                  attrs=dict(disks.attrs(), seed=seed, trial=0))


def scene_q(R, sigma_r=0.2):
    """The q grid `fracpack structure` computes (1/box): structure's defaults, padded."""
    q = log_grid(0.1, 3000.0, 300) / R
    s = math.sqrt(math.log1p(sigma_r**2))
    dl = math.log(q[-1] / q[0]) / (q.size - 1)
    k = np.arange(1, int(math.ceil(4 * s / dl)) + 1)
    return np.concatenate([q[0] * np.exp(-dl * k[::-1]), q])


def kernels(N):
    """name -> (callable of the thread count, what it is)."""
    zero, periodic = pack("zero", N, 2), pack("periodic", N, 1)
    out = {}
    for bc, p in (("zero", zero), ("periodic", periodic)):
        R = float(p.radii.max())
        q, r = scene_q(R), log_grid(1e-4, 1.0, 300) * R
        if bc == "zero":
            out["S(q) zero BC"] = (lambda t, p=p, q=q: structure_factor_zero(p.positions, q,
                                                                              nthreads=t),
                                   f"{q.size} q, NUFFT calls on a pool of t threads")
        else:
            out["S(q) periodic"] = (lambda t, p=p, q=q: structure_factor_periodic(p.positions, q),
                                    f"{q.size} q, one thread always (t ignored)")
        out[f"M(r) {bc} BC"] = (lambda t, p=p, r=r, bc=bc: mass_radius(p.positions, r, bc),
                                "300 r up to R, numba prange")
        out[f"pores {bc} BC"] = (lambda t, p=p, bc=bc: pore_parameters(
            find_pores(p.positions, p.radii, bc, PIXELS, 8, "pixels"), p.radii),
            f"{PIXELS} pixels and the parameters, numba prange")
    out["DT zero BC"] = (lambda t: pack("zero", N, 2), "placement, no parallel loop")
    return out


def measure(f, t):
    numba.set_num_threads(t)
    c0, w0 = cpu_seconds(), time.perf_counter()
    f(t)
    return time.perf_counter() - w0, cpu_seconds() - c0


def run_group(ks, repeats, competitor):
    proc = None
    if competitor:
        proc = subprocess.Popen([sys.executable, "-c", "while 1: pass"])
        time.sleep(1.0)
    rows = []
    try:
        for name, (f, what) in ks.items():
            load0 = os.getloadavg()[0]
            got = {1: [], 2: []}
            for _ in range(repeats):
                for t in (1, 2):
                    got[t].append(measure(f, t))
            wall = {t: statistics.median(w for w, _ in got[t]) for t in got}
            cpu = {t: statistics.median(c for _, c in got[t]) for t in got}
            rows.append((name, what, wall, cpu, 0.5 * (load0 + os.getloadavg()[0])))
            print(f"{'competitor' if competitor else 'idle':10s} {name:16s} "
                  f"wall {wall[1]:.2f} / {wall[2]:.2f} s, cpu {cpu[1]:.2f} / {cpu[2]:.2f} s, "
                  f"ratio {wall[2] / wall[1]:.2f}", flush=True)
    finally:
        if proc is not None:
            proc.kill()
            proc.wait()
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", type=Path, default=HERE / "results" / "parallel-kernels.md")
    args = ap.parse_args()
    if numba.config.NUMBA_NUM_THREADS < 2:
        sys.exit("numba has fewer than 2 threads here (NUMBA_NUM_THREADS)")
    ks = kernels(args.N)
    for f, _ in ks.values():           # warm numba's cache and the pool
        measure(f, 2)
    groups = {"idle": run_group(ks, args.repeats, False),
              "one competitor": run_group(ks, args.repeats, True)}
    lines = ["# One thread against two: the parallel kernels of a default-scene job", "",
             f"`benchmarks/bench_parallel_kernels.py --N {args.N} --repeats {args.repeats}`, "
             f"{time.strftime('%Y-%m-%d %H:%M')}, {platform.processor() or platform.machine()}, "
             f"{os.cpu_count()} cores, numba {numba.__version__} "
             f"(threading layer {numba.threading_layer()}), python {platform.python_version()}, "
             f"nice {os.nice(0)}. Scene packings: D = {SCENE['D']}, N = {args.N}, "
             f"R/a = {SCENE['ratio']:g}, phi = {SCENE['phi']}; medians of {args.repeats} "
             "runs per thread count, alternating. \"one competitor\": a `while 1: pass` "
             "process of the same niceness beside it. Load: the 1-minute load average "
             "during the kernel's runs (the machine is shared).", "",
             "| kernel | what | condition | load | wall s, 1 thread | wall s, 2 threads "
             "| CPU s, 1 | CPU s, 2 | wall ratio 2/1 |", "|---|---|---|---|---|---|---|---|---|"]
    for cond, rows in groups.items():
        for name, what, wall, cpu, load in rows:
            lines.append(f"| {name} | {what} | {cond} | {load:.1f} | {wall[1]:.2f} | "
                         f"{wall[2]:.2f} | {cpu[1]:.2f} | {cpu[2]:.2f} | "
                         f"{wall[2] / wall[1]:.2f} |")
    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
