"""Figure: candidates a disk against the disk index, box sampler against cell sampler.

Reads the .npz files of benchmarks/profile_dt_cost.py (one per sampler and case) and
draws the mean candidates per disk in 50 bins of the disk index.

    python benchmarks/plot_dt_cost.py OUT.png LABEL BOXES.npz CELLS.npz [LABEL B.npz C.npz ...]
"""

from __future__ import annotations

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def binned(path, bins=50):
    z = np.load(path)
    per = z["per_disk"].astype(float)
    placed = int(z["placed"])
    meta = json.loads(str(z["meta"]))
    edges = np.linspace(0, len(per), bins + 1).astype(int)
    x, y = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        hi = min(hi, placed)
        if hi > lo:
            x.append(0.5 * (lo + hi))
            y.append(per[lo:hi].mean())
    return np.array(x), np.array(y), meta


def main():
    out, rest = sys.argv[1], sys.argv[2:]
    cases = [rest[i:i + 3] for i in range(0, len(rest), 3)]
    fig, axes = plt.subplots(1, len(cases), figsize=(5 * len(cases), 4), squeeze=False)
    for ax, (label, boxes, cells) in zip(axes[0], cases):
        for path, name, style in ((boxes, "boxes (before)", "-"), (cells, "cells (after)", "--")):
            x, y, meta = binned(path)
            ax.plot(x, y, style, label=f"{name}: {meta['candidates'] / meta['N']:.0f} a disk "
                                       f"on average")
        ax.set_yscale("log")
        ax.set_xlabel("disk index (placed largest first)")
        ax.set_ylabel("candidates a disk (mean over 1/50 of them)")
        ax.set_title(label, fontsize=10)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()
