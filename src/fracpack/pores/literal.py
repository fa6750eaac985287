"""The spec's erosion performed literally, step by step: the test reference of :mod:`.pixels`.

:func:`erosion_pores_literal` erodes a raster one step at a time (every pore pixel with
a mass neighbour becomes mass) and records the pore disks of each step; the one-pass
:func:`fracpack.pores.pixels.erosion_pores` must give the same disks for every reading.
"""

from __future__ import annotations

import numpy as np

from ..disks import check_bc
from ..errors import ConfigError
from .pixels import _check_neighbourhood, _check_reading


def _neighbour_any(mask, eight, periodic, outside):
    """For each pixel: is any neighbour True (outside the image: ``outside``)."""
    P = mask.shape[0]
    if periodic:
        ext = np.pad(mask, 1, mode="wrap")
    else:
        ext = np.pad(mask, 1, mode="constant", constant_values=outside)
    out = np.zeros_like(mask)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if (dy == 0 and dx == 0) or (not eight and dy != 0 and dx != 0):
                continue
            out |= ext[1 + dy:1 + dy + P, 1 + dx:1 + dx + P]
    return out


def _label(mask, eight, periodic):
    """Connected components (scipy), joined across the seams when periodic."""
    from scipy import ndimage

    structure = np.ones((3, 3), bool) if eight else ndimage.generate_binary_structure(2, 1)
    lab, nl = ndimage.label(mask, structure=structure)
    if periodic and nl:
        parent = np.arange(nl + 1)

        def find(i):
            while parent[i] != i:
                i = parent[i]
            return i

        P = mask.shape[0]
        shifts = (-1, 0, 1) if eight else (0,)
        for k in range(P):
            for s in shifts:
                for a, b in ((lab[k, 0], lab[(k + s) % P, P - 1]),
                             (lab[0, k], lab[P - 1, (k + s) % P])):
                    if a and b:
                        ra, rb = find(a), find(b)
                        parent[max(ra, rb)] = min(ra, rb)
        lab = np.array([find(i) for i in range(nl + 1)])[lab]
    return lab


def erosion_pores_literal(image, neighbourhood: int = 8, bc: str = "periodic",
                          reading: str = "pixels", return_steps: bool = False):
    """The spec's erosion performed step by step (test reference; small images).

    Parameters
    ----------
    image, neighbourhood, bc, reading
        As in :func:`.pixels.erosion_pores`; islands are labelled at every step;
        "sequential" removes the step's pixels one at a time.
    return_steps : bool
        Also return the map of the step at which each pixel was removed.

    Returns
    -------
    y, x, n : ndarray, shape (K,)
        As :func:`.pixels.erosion_pores`.
    steps : ndarray, shape (P, P), int32, only if ``return_steps``
        0 on mass, n on pixels removed at step n.
    """
    eight = _check_neighbourhood(neighbourhood) == 8
    periodic = check_bc(bc) == "periodic"
    reading = _check_reading(reading)
    pore = np.asarray(image) != 0
    if pore.ndim != 2 or pore.shape[0] != pore.shape[1] or pore.shape[0] < 3:
        raise ConfigError(f"image must be a square 2-d array with edge >= 3, "
                          f"got shape {pore.shape}")
    if periodic and pore.all():
        raise ConfigError("the periodic image has no mass pixel: the erosion never ends")
    P = pore.shape[0]
    steps = np.zeros(pore.shape, dtype=np.int32)
    recorded = np.zeros(pore.shape, dtype=bool)
    found = []                                   # islands: (first pixel, y, x, n)
    n = 0
    while pore.any():
        n += 1
        touches_mass = _neighbour_any(~pore, eight, periodic, outside=True)
        removed = pore & touches_mass
        if reading == "islands":
            lab = _label(pore, eight, periodic)
            left = np.unique(lab[pore & ~removed])
            for lb in np.setdiff1d(np.unique(lab[pore]), left):
                iy, ix = np.nonzero(lab == lb)   # row-major: the first is the root
                dy, dx = iy - iy[0], ix - ix[0]
                if periodic:
                    dy = (dy + P // 2) % P - P // 2
                    dx = (dx + P // 2) % P - P // 2
                y, x = iy[0] + dy.mean(), ix[0] + dx.mean()
                if periodic:
                    y, x = y % P, x % P
                found.append((iy[0] * P + ix[0], y, x, n))
        if reading == "sequential":
            # the step's pixels leave one by one, in row-major order
            for iy, ix in zip(*np.nonzero(removed)):
                pore[iy, ix] = False
                one = np.zeros_like(pore)
                one[iy, ix] = True
                recorded[iy, ix] = not (_neighbour_any(one, eight, periodic, outside=False)
                                        & pore).any()
        else:
            pore = pore & ~removed
            recorded |= removed & ~_neighbour_any(pore, eight, periodic, outside=False)
        steps[removed] = n
    if reading == "islands":
        found.sort()
        arr = np.array(found, dtype=np.float64).reshape(-1, 4)
        res = (arr[:, 1], arr[:, 2], arr[:, 3].astype(np.int32))
    else:
        iy, ix = np.nonzero(recorded)
        res = (iy.astype(np.float64), ix.astype(np.float64), steps[iy, ix].astype(np.int32))
    return res + (steps,) if return_steps else res
