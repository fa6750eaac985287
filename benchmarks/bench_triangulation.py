"""The incremental power triangulation (fracpack.dt.triangulation) against one scipy Delaunay.

N non-overlapping disks (a jittered square lattice, radii spanning two decades below the
gaps), in one process: scipy's Delaunay of the centres and the four far points, the lifted
convex hull that ``dt.triangulation._triangulate`` builds (qhull), and
:class:`PowerTriangulation` fed the same disks one at a time, in spatial order
(:func:`spatial_order`, as the DT packing inserts a batch) and, at the smaller N, in random
order (every walk from the last point crosses about sqrt(N) triangles). CPU seconds (user +
sys of the process) beside wall.

    python benchmarks/bench_triangulation.py   # -> benchmarks/results/dt-triangulation.md
"""

from __future__ import annotations

import os
import platform
import resource
import time
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull, Delaunay

from fracpack.dt.triangulation import FAR, PowerTriangulation, spatial_order

HERE = Path(__file__).resolve().parent
#: (N, whether to time the random order too)
CASES = [(125_000, True), (1_000_000, False)]


def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(f):
    c, t = cpu(), time.perf_counter()
    out = f()
    return out, cpu() - c, time.perf_counter() - t


def disks(n, rng):
    m = int(np.sqrt(n))
    g = (np.stack(np.meshgrid(np.arange(m), np.arange(m)), -1).reshape(-1, 2) + 0.5) / m
    xy = g + rng.uniform(-0.2, 0.2, g.shape) / m
    r = 0.3 / m * 10.0 ** rng.uniform(-2, 0, len(xy))
    order = rng.permutation(len(xy))
    return xy[order], r[order]


def main():
    PowerTriangulation().insert(np.array([[0.5, 0.5]]), np.zeros(1))  # compile
    rng = np.random.default_rng(1)
    head = ("N", "scipy Delaunay CPU s (wall)", "lifted hull (qhull) CPU s", "insertion order",
            "incremental CPU s (wall)", "incremental / Delaunay (CPU)", "load")
    rows = []
    for n, random_too in CASES:
        xy, r = disks(n, rng)
        pts = np.concatenate([xy, FAR])
        _, d_cpu, d_wall = timed(lambda: Delaunay(pts))
        w = np.concatenate([r**2, np.zeros(4)])
        _, h_cpu, _ = timed(lambda: ConvexHull(np.column_stack([pts, (pts**2).sum(1) - w])))
        orders = [("spatial", None)] + ([("random", np.arange(len(xy)))] if random_too else [])
        for label, order in orders:
            def build(order=order):
                o = spatial_order(xy) if order is None else order
                PowerTriangulation(len(xy) + 8).insert(xy[o], r[o] ** 2)
            _, i_cpu, i_wall = timed(build)
            rows.append((len(xy), f"{d_cpu:.2f} ({d_wall:.2f})", f"{h_cpu:.2f}", label,
                         f"{i_cpu:.2f} ({i_wall:.2f})", f"{i_cpu / d_cpu:.2f}",
                         f"{os.getloadavg()[0]:.1f}"))
            print(" | ".join(map(str, rows[-1])), flush=True)
    text = ["# The incremental power triangulation against one scipy Delaunay (issue 28)", "",
            f"`python benchmarks/bench_triangulation.py`, {time.strftime('%Y-%m-%d %H:%M')}, "
            f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores shared "
            f"with other work (load average after each row). One process; the incremental "
            f"time includes the spatial sort.", "",
            "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    text += ["| " + " | ".join(map(str, row)) + " |" for row in rows]
    out = HERE / "results" / "dt-triangulation.md"
    out.write_text("\n".join(text) + "\n")
    print("wrote", out)


if __name__ == "__main__":
    main()
