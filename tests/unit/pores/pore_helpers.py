"""Helpers the pores tests share: an independent brute-force packer, disk images."""

import numpy as np


def rsa(radii, rng, bc="periodic", tries=20000):
    """Brute-force random sequential addition (small N): an independent packer."""
    pos = np.empty((0, 2))
    placed = np.empty(0)
    for r in radii:
        for _ in range(tries):
            p = rng.random(2)
            if bc == "zero" and (np.any(p < r) or np.any(p > 1 - r)):
                continue
            d = pos - p
            if bc == "periodic":
                d -= np.round(d)
            if np.all(np.hypot(d[:, 0], d[:, 1]) >= placed + r):
                pos = np.vstack([pos, p])
                placed = np.append(placed, r)
                break
        else:
            raise RuntimeError("RSA jammed")
    return pos, placed


def disk_image(P, cy, cx, rho):
    """Mass everywhere except the pixels whose centres lie within rho of (cy, cx)."""
    iy, ix = np.mgrid[0:P, 0:P]
    return ((iy - cy) ** 2 + (ix - cx) ** 2 <= rho**2).astype(np.uint8)


def same(a, b):
    return len(a[0]) == len(b[0]) and all(np.allclose(x, y) for x, y in zip(a, b))
