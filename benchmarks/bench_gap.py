"""Benchmark of fracpack.gap: generation time and peak memory, and the window rules.

Writes benchmarks/results/gap.md:
- time and peak traced memory to generate the strip (one period) and cut the
  study's window, at R/a = 1575 (bar: under 5 s) and 1e4, against the exact
  integer orbit of tests/unit/test_gap.py (pure Python, same process) as the
  reference method;
- N and phi of the window rules tried against the study's N = 52366,
  phi = 0.943 (docs/methods.md section 4).

Run: nice -n 10 python3 benchmarks/bench_gap.py
"""

from __future__ import annotations

import os
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

from fracpack import gap

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "unit"))
from test_gap import exact_strip  # noqa: E402  (the test's independent reference)

R = 0.25
STUDY_N, STUDY_PHI = 52366, 0.943
#: the pure-Python reference takes ~80 s at R/a = 1e4 on a loaded core: skipped there
EXACT_MAX_RATIO = 2000


def measured(fn, *args, **kw):
    tracemalloc.start()
    t = time.perf_counter()
    out = fn(*args, **kw)
    dt = time.perf_counter() - t
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return out, dt, peak


def timing_rows():
    rows = []
    gap.gap_packing(50)  # warm imports
    for ratio in (1575, 10_000):
        strip, t_strip, m_strip = measured(gap.generate_strip, R / ratio)
        pack, t_pack, m_pack = measured(gap.gap_packing, ratio)
        ref = "| - | - | - |"
        if ratio <= EXACT_MAX_RATIO:
            exact, t_exact, m_exact = measured(exact_strip, int(4 * ratio))
            n_fold = int(np.sum(strip.x <= strip.geometry.half_period + 1e-12))
            assert len(exact) == n_fold, (len(exact), n_fold)
            ref = f"| {t_exact:.2f} | {m_exact:.0f} | {t_exact / t_strip:.0f} |"
        rows.append(f"| {ratio} | {strip.N} | {pack.N} | {pack.phi:.4f} | {t_strip:.3f} | "
                    f"{m_strip:.0f} | {t_pack:.3f} | {m_pack:.0f} {ref}")
    return rows


def window_rows():
    s = gap.generate_strip(R / 1575)
    a_s = s.geometry.half_period
    rows = []

    def add(label, pos_r):
        r = pos_r[1]
        n, phi = len(r), np.pi * np.sum(r**2)
        rows.append(f"| {label} | {n} | {phi:.4f} | {n / STUDY_N - 1:+.1%} | "
                    f"{phi - STUDY_PHI:+.4f} |")

    rc = R / 1575
    add("side 1, centred on the C1-C2 axis, wholly inside (**used**)",
        gap.cut_window(s, gap.Window(), rc))
    add("same, centre inside", gap.cut_window(s, gap.Window(keep="centre"), rc))
    add("side 1, centred on the mirror x = a_s, wholly inside",
        gap.cut_window(s, gap.Window(x_centre=a_s), rc))
    add("side 1, left edge on x = 0, wholly inside",
        gap.cut_window(s, gap.Window(x_centre=0.5), rc))
    add("side 0.9, centred, wholly inside", gap.cut_window(s, gap.Window(side=0.9), rc))
    add("side 1, centred, wholly inside, cut-off R/1370 (N nearly matched)",
        gap.cut_window(s, gap.Window(), R / 1370))
    for lev in (4, 5):
        keep = s.level <= lev
        sub = gap.StripPacking(x=s.x[keep], y=s.y[keep], r=s.r[keep], level=s.level[keep],
                               geometry=s.geometry, r_min=s.r_min)
        add(f"side 1, centred, wholly inside, breadth-first levels <= {lev}",
            gap.cut_window(sub, gap.Window(), rc))
    # exhaustive placement scan: no window of side <= 1 matches both numbers
    x, y, r, _ = s.copies(-1.5, 1.5)
    best = None
    for side in np.linspace(0.8, 1.0, 21):
        for xc in np.linspace(0.0, a_s, 25):
            for yc in ([0.5] if side == 1.0 else np.linspace(side / 2, 1 - side / 2, 7)):
                x0, y0 = xc - side / 2, yc - side / 2
                m = (x - r >= x0) & (x + r <= x0 + side) & (y - r >= y0) & (y + r <= y0 + side)
                n, phi = int(m.sum()), float(np.pi * np.sum(r[m] ** 2) / side**2)
                score = abs(n / STUDY_N - 1) + 10 * abs(phi / STUDY_PHI - 1)
                if best is None or score < best[0]:
                    best = (score, side, xc, yc, n, phi)
    return rows, best


def main():
    load = os.getloadavg()
    trows = timing_rows()
    wrows, best = window_rows()
    lines = [
        "# gap benchmark",
        "",
        f"Load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (2 shared cores; "
        "timings are noisy). Peak memory is the tracemalloc peak (numpy buffers included).",
        "",
        "## Generation (strip units, R = 1/4)",
        "",
        "strip N: circles in one period; window: the default window (side 1, centred, wholly "
        "inside). Reference: the exact integer orbit (pure Python, folded domain), same process.",
        "",
        "| R/a | strip N | window N | window phi | strip s | strip MiB | window total s | "
        "window MiB | exact ref s | exact MiB | ref/strip |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *trows,
        "",
        "## Window rules at R/a = 1575 (study: N = 52366, phi = 0.943)",
        "",
        "| rule | N | phi | N vs study | phi - study |",
        "|---|---|---|---|---|",
        *wrows,
        "",
        f"Best of a scan of 21 sides (0.8-1) x 25 x-centres (0-a_s) x 7 y-centres, wholly "
        f"inside, cut-off R/1575: side {best[1]:.3f}, centre ({best[2]:.4f}, {best[3]:.3f}): "
        f"N = {best[4]}, phi = {best[5]:.4f}.",
        "",
    ]
    out = HERE / "results" / "gap.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
