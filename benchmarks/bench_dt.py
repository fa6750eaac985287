"""DT protocol: time and peak memory against N and R/a, with yardsticks.

Each configuration runs in its own child process pinned to one core, so that
its peak resident memory (ru_maxrss) is its own. Yardsticks measured in the
same child: one scipy Delaunay triangulation of N uniform points, and, where
it finishes within its time limit, brute-force O(N^2) random sequential
addition (uniform proposals over the box, every candidate tested against
every placed disk) on the same disk set.

    python benchmarks/bench_dt.py            # all tables -> benchmarks/results/dt.md
    python benchmarks/bench_dt.py --quick    # small sizes only
    python benchmarks/bench_dt.py --samplers # only the box and cell samplers (same child):
                                             # its section of benchmarks/results/dt.md
    python benchmarks/bench_dt.py --samplers --before /tmp/main-src
        # and, in the same run, a child with the cell sampler of another source tree (e.g.
        # `git archive main src | tar -x -C /tmp/main-src`): a before/after section
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

HERE = Path(__file__).resolve().parent


@njit(cache=True)
def _brute_force_rsa(radii, periodic, seed, time_limit_attempts):
    np.random.seed(seed)
    n = radii.shape[0]
    pos = np.empty((n, 2))
    attempts = 0
    for k in range(n):
        rho = radii[k]
        while True:
            attempts += 1
            if attempts > time_limit_attempts:
                return pos, k, attempts
            if periodic:
                x, y = np.random.random(), np.random.random()
            else:
                x = rho + (1 - 2 * rho) * np.random.random()
                y = rho + (1 - 2 * rho) * np.random.random()
            ok = True
            for j in range(k):
                dx = x - pos[j, 0]
                dy = y - pos[j, 1]
                if periodic:
                    dx -= np.floor(dx + 0.5)
                    dy -= np.floor(dy + 0.5)
                s = rho + radii[j]
                if dx * dx + dy * dy < s * s:
                    ok = False
                    break
            if ok:
                pos[k, 0] = x
                pos[k, 1] = y
                break
    return pos, n, attempts


def run_one(spec: dict) -> dict:
    """Run one configuration in this process (a child)."""
    from scipy.spatial import Delaunay

    from fracpack.disks import power_law_disks
    from fracpack.dt import place
    from fracpack.errors import PackingFailed

    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    except (AttributeError, OSError):
        pass
    ds = power_law_disks(spec["D"], spec["N"], spec["phi"], ratio=spec.get("ratio"),
                         m=spec.get("m"))
    out = dict(spec, R_over_a=round(ds.ratio, 1), m=ds.m)
    # warm the numba cache outside the timing
    small = power_law_disks(1.5, 500, 0.7, m=1)
    place.pack(small.radii, spec["bc"], np.random.default_rng(0))
    pts = np.random.default_rng(1).random((spec["N"], 2))
    t0 = time.perf_counter()
    Delaunay(pts)
    out["delaunay_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    try:
        packing, stats = place.pack(ds.radii, spec["bc"], np.random.default_rng(spec.get("seed", 1)),
                                 triangulation=spec.get("triangulation", "power"),
                                 placement=spec.get("placement", "uniform"))
        out.update(dt_s=time.perf_counter() - t0, phi=packing.phi, placed=ds.N,
                   triangulations=stats.triangulations, tri_s=stats.triangulation_seconds,
                   candidates_per_disk=stats.attempts / ds.N)
    except PackingFailed as err:
        out.update(dt_s=time.perf_counter() - t0, phi=float("nan"), placed=err.placed)
    if spec.get("brute_force"):
        _brute_force_rsa(small.radii[:10], spec["bc"] == "periodic", 0, 10)
        t0 = time.perf_counter()
        _, placed, _ = _brute_force_rsa(ds.radii, spec["bc"] == "periodic", 1,
                                        int(spec["brute_force"]))
        out["brute_s"] = time.perf_counter() - t0 if placed == ds.N else None
        out["brute_placed"] = int(placed)
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def run_samplers(spec: dict) -> dict:
    """The box sampler and the cell sampler (issue 28) on one disk set, in this process
    (a child), each with its wall and CPU seconds, against one scipy Delaunay of N points."""
    from scipy.spatial import Delaunay

    from fracpack.dt import place as dt
    from fracpack.disks import power_law_disks

    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    except (AttributeError, OSError):
        pass
    ds = power_law_disks(spec["D"], spec["N"], spec["phi"], ratio=spec.get("ratio"),
                         m=spec.get("m"))
    out = dict(spec, R_over_a=round(ds.ratio, 1), m=ds.m, load_start=os.getloadavg()[0])
    small = power_law_disks(1.5, 500, 0.7, m=1)
    for sampler in ("boxes", "cells"):
        dt.pack(small.radii, spec["bc"], np.random.default_rng(0), sampler=sampler)
    pts = np.random.default_rng(1).random((spec["N"], 2))
    t0, c0 = time.perf_counter(), time.process_time()
    Delaunay(pts)
    out["delaunay_s"], out["delaunay_cpu"] = time.perf_counter() - t0, time.process_time() - c0
    for sampler in spec.get("samplers", ("boxes", "cells")):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            packing, st = dt.pack(ds.radii, spec["bc"], np.random.default_rng(spec.get("seed", 1)),
                                  sampler=sampler)
            placed = ds.N
        except dt.PackingFailed as err:
            st, placed = err.stats, err.placed
        out[sampler] = dict(s=time.perf_counter() - t0, cpu=time.process_time() - c0,
                            placed=placed, triangulations=st.triangulations,
                            tri_s=st.triangulation_seconds,
                            candidates_per_disk=st.attempts / max(placed, 1))
    out["load_end"] = os.getloadavg()[0]
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


SAMPLER_CASES = [
    dict(D=1.5, N=125000, ratio=292, bc="periodic", phi=0.955),
    dict(D=1.5, N=125000, ratio=100, bc="zero", phi=0.95),
    dict(D=1.5, N=125000, ratio=292, bc="periodic", phi=0.97),
]


def sampler_table(rows):
    head = ("D", "N", "R/a", "BC", "phi", "Delaunay s (CPU s)", "sampler", "placed", "DT s",
            "DT CPU s", "DT CPU / Delaunay CPU", "triangulations", "triangulation s",
            "candidates/disk", "load start / end")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        for sampler in r.get("samplers", ("boxes", "cells")):
            x = r[sampler]
            lines.append("| " + " | ".join([
                f"{r['D']:g}", str(r["N"]), f"{r['R_over_a']:.0f}", r["bc"], f"{r['phi']:g}",
                f"{r['delaunay_s']:.3f} ({r['delaunay_cpu']:.3f})",
                sampler + (f" ({r['tree']})" if r.get("tree") else ""),
                str(x["placed"]), f"{x['s']:.2f}", f"{x['cpu']:.2f}",
                f"{x['cpu'] / r['delaunay_cpu']:.1f}", str(x["triangulations"]),
                f"{x['tri_s']:.2f}", f"{x['candidates_per_disk']:.1f}",
                f"{r['load_start']:.1f} / {r['load_end']:.1f}"]) + " |")
    return "\n".join(lines)


SAMPLER_HEAD = ("## Samplers after issue 28 step 1: a run makes its cells only once its box misses "
                "pay for them")
#: what a before/after section compares, by default (``--change``)
CHANGE = "the incremental triangulation"


def before_head(before, change=CHANGE):
    """The heading of a before/after section: one section per "before" tree and change."""
    return (f"## The cell sampler before and after {change} (issue 28), same run "
            f"(before: {before})")


def sampler_section(cases, flags, before=None, change=CHANGE):
    """The samplers' table; ``before``: a source tree whose cell sampler runs too, in a child
    of its own just before each case's (the rows marked "before"), and then the cell sampler
    only."""
    rows = []
    for spec in cases:
        if before:  # the box sampler is the same in both trees: the cell sampler only
            spec = dict(spec, samplers=["cells"])
            rows.append(dict(run_child(dict(spec, samplers=["cells"]), "--two", before),
                             tree="before"))
            print(sampler_table(rows[-1:]).splitlines()[-1], flush=True)
        rows.append(run_child(spec, "--two"))
        print(sampler_table(rows[-1:]).splitlines()[-1], flush=True)
    return "\n".join([
        before_head(before, change) if before else SAMPLER_HEAD, "",
        f"`python benchmarks/bench_dt.py{flags}`, {time.strftime('%Y-%m-%d %H:%M')}, "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores shared with "
        f"other work (load average at the start and end of each row: the wall times are "
        f"noisy, CPU seconds less so). One child process a row, pinned to one core: one "
        f"scipy Delaunay of N uniform points, then the same disk set and seed with "
        f"`dt.pack(sampler=\"boxes\")` and `sampler=\"cells\"`"
        + (f"; the rows marked before: the cell sampler of the tree {before} (its own child, "
           f"run first)" if before else "") + ".", "",
        sampler_table(rows), ""])


def run_child(spec: dict, what="--one", src=None) -> dict:
    """Run one configuration in a child process; ``src``: the fracpack source tree it imports
    (default: the one this process imports)."""
    env = dict(os.environ, PYTHONPATH=src) if src else None
    proc = subprocess.run([sys.executable, __file__, what, json.dumps(spec)],
                          capture_output=True, text=True, env=env)
    if proc.returncode:
        raise RuntimeError(proc.stderr[-2000:])
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _fmt(x, nd=2):
    if x is None:
        return "-"
    if isinstance(x, float):
        return "nan" if np.isnan(x) else f"{x:.{nd}f}"
    return str(x)


def table(rows, cols):
    head = "| " + " | ".join(c for c, _ in cols) + " |"
    sep = "|" + "---|" * len(cols)
    body = ["| " + " | ".join(f(r) for _, f in cols) + " |" for r in rows]
    return "\n".join([head, sep, *body])


COLS = [
    ("D", lambda r: _fmt(r["D"])), ("N", lambda r: str(r["N"])),
    ("R/a", lambda r: _fmt(r["R_over_a"], 0)), ("m", lambda r: str(r["m"])),
    ("BC", lambda r: r["bc"]), ("phi", lambda r: _fmt(r["phi"], 3)),
    ("DT s", lambda r: _fmt(r["dt_s"])), ("Delaunay s", lambda r: _fmt(r["delaunay_s"], 3)),
    ("DT / Delaunay", lambda r: _fmt(r["dt_s"] / r["delaunay_s"], 1)),
    ("triangulations", lambda r: _fmt(r.get("triangulations"))),
    ("candidates/disk", lambda r: _fmt(r.get("candidates_per_disk"), 1)),
    ("peak RSS MB", lambda r: _fmt(r["peak_rss_mb"], 0)),
]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--one", help=argparse.SUPPRESS)
    parser.add_argument("--two", help=argparse.SUPPRESS)
    parser.add_argument("--samplers", action="store_true",
                        help="only the box and cell samplers: their section of --out")
    parser.add_argument("--big", action="store_true",
                        help="with --samplers: also N = 1e6, R/a = 100, zero BC, phi 0.95")
    parser.add_argument("--before", help="with --samplers: a source tree (its src/ folder) "
                        "whose cell sampler runs beside this one's")
    parser.add_argument("--change", default=CHANGE, help="with --before: what the "
                        "before/after section compares (its heading)")
    parser.add_argument("--quick", action="store_true", help="small sizes only")
    parser.add_argument("--out", default=str(HERE / "results" / "dt.md"))
    args = parser.parse_args()
    if args.one:
        print(json.dumps(run_one(json.loads(args.one))))
        return
    if args.two:
        print(json.dumps(run_samplers(json.loads(args.two))))
        return
    if args.samplers:
        cases = SAMPLER_CASES + ([dict(D=1.5, N=1000000, ratio=100, bc="zero", phi=0.95,
                                       samplers=["cells"])] if args.big else [])
        flags = (f" --samplers{' --big' if args.big else ''}"
                 f"{f' --before {args.before}' if args.before else ''}"
                 + (f" --change '{args.change}'" if args.change != CHANGE else ""))
        section = sampler_section(cases, flags, args.before, args.change)
        out = Path(args.out)
        old = out.read_text() if out.exists() else "# DT benchmark\n"
        old = old.split(before_head(args.before, args.change) if args.before else SAMPLER_HEAD)[0]
        old = old.rstrip("\n")
        out.write_text(old + "\n\n" + section)
        print("wrote", out)
        return
    sizes = [1000, 10000] if args.quick else [1000, 10000, 100000, 1000000]
    vs_n = [run_child(dict(D=1.5, N=n, ratio=100, bc="periodic", phi=0.9)) for n in sizes]
    bf_sizes = [1000, 4000] if args.quick else [1000, 4000, 16000]
    vs_bf = [run_child(dict(D=1.5, N=n, m=n // 1000, bc="zero", phi=phi, brute_force=200_000_000))
             for phi in (0.8, 0.9) for n in bf_sizes]
    study = [] if args.quick else [
        dict(D=1.5, N=125000, ratio=292, bc="periodic", phi=0.955),
        dict(D=1.5, N=125000, ratio=292, bc="periodic", phi=0.955, triangulation="delaunay"),
        dict(D=1.5, N=125000, ratio=292, bc="periodic", phi=0.955, placement="contact"),
        dict(D=1.5, N=125000, ratio=1575, bc="zero", phi=0.983),
        dict(D=1.5, N=125000, ratio=1575, bc="zero", phi=0.983, placement="contact"),
        dict(D=1.5, N=125000, ratio=2500, bc="periodic", phi=0.987),
        dict(D=1.5, N=125000, ratio=2500, bc="periodic", phi=0.987, placement="contact"),
        dict(D=1.7, N=483000, ratio=2205, bc="zero", phi=0.961),
        dict(D=1.9, N=900000, ratio=1361, bc="zero", phi=0.904),
    ]
    study_rows = [run_child(s) for s in study]
    load = os.getloadavg()
    lines = [
        "# DT benchmark", "",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"one core per run; load average at the end {load[0]:.2f} / {load[1]:.2f} / "
        f"{load[2]:.2f} (other work shared the machine: times are noisy). "
        f"Generated by `python benchmarks/bench_dt.py` on {time.strftime('%Y-%m-%d')}.", "",
        "## Against N at R/a = 100 (D = 1.5, periodic, phi = 0.9)", "",
        table(vs_n, COLS), "",
        "## Against brute-force O(N^2) RSA (D = 1.5, R/a = 100, zero BC; - : not done in 2e8 candidates)", "",
        table(vs_bf, COLS + [("brute-force s", lambda r: _fmt(r.get("brute_s"))),
                             ("brute / DT", lambda r: _fmt(r["brute_s"] / r["dt_s"], 1)
                              if r.get("brute_s") else "-")]), "",
    ]
    if study_rows:
        cols = COLS + [("triangulation", lambda r: r.get("triangulation", "power")),
                       ("placement", lambda r: r.get("placement", "uniform"))]
        lines += ["## The study's DT cases (docs/methods.md section 7), one trial each", "",
                  table(study_rows, cols), ""]
    if not args.quick:
        lines += [sampler_section(SAMPLER_CASES, "")]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
