"""Two readings of "radii following N(r) ~ r^-D from a to R": what each moves (issue 24).

fracpack's disk set (:func:`fracpack.disks.power_law_disks`, docs/methods.md section 1) is
deterministic: the N0 quantiles r_k = k^(-1/D) (k = 1..N0), each repeated m times. The study
may have drawn the radii at random from the continuous power law on [a, R] instead
(density ~ r^(-D-1), R/a fixed). Quantities that depend on the disk set and phi alone can be
compared between the two readings without packing anything; the first is the pore scale
d = 2 (1 - phi) / L_tot, L_tot = 2 pi sum r (docs/methods.md section 6), in units of a.

Pure functions, arrays in and out. Both disk sets are made by
:func:`fracpack.disks.power_law_disks` (its ``reading``); the workflow applies one reading to
every case with the config's ``disks: {radii: ...}`` (:class:`fracpack.settings.DiskSettings`).
"""

from __future__ import annotations

import numpy as np

from .disks import power_law_disks


def quantile_radii(D: float, N: int, ratio: float, phi: float) -> np.ndarray:
    """fracpack's deterministic disk set (:func:`fracpack.disks.power_law_disks`)."""
    return power_law_disks(D, N, phi, ratio=ratio).radii


def random_radii(D: float, N: int, ratio: float, phi: float, rng) -> np.ndarray:
    """N radii drawn from the continuous law on [a, R] (the ``random`` reading of
    :func:`fracpack.disks.power_law_disks`), descending, scaled to ``phi``."""
    return power_law_disks(D, N, phi, ratio=ratio, reading="random", rng=rng).radii


def d_over_a(radii, phi: float) -> float:
    """The pore scale d/a = 2 (1 - phi) / (2 pi sum r) / min(r) of a disk set at ``phi``."""
    r = np.asarray(radii, dtype=np.float64)
    return float(2.0 * (1.0 - phi) / (2.0 * np.pi * r.sum()) / r.min())


def compare_d_over_a(D: float, N: int, ratio: float, phi: float, *, draws: int = 20,
                     seed: int = 0) -> dict:
    """d/a of both readings: the quantiles' value, the random draws' mean and spread, and
    their ratio (random / quantiles)."""
    q = d_over_a(quantile_radii(D, N, ratio, phi), phi)
    rng = np.random.default_rng(seed)
    vals = np.array([d_over_a(random_radii(D, N, ratio, phi, rng), phi) for _ in range(draws)])
    return {"d_over_a_quantiles": q, "d_over_a_random": float(vals.mean()),
            "d_over_a_random_sd": float(vals.std(ddof=1)) if draws > 1 else float("nan"),
            "random_over_quantiles": float(vals.mean() / q), "draws": int(draws)}


def study_d_over_a(table1, table2, *, draws: int = 20, seed: int = 0):
    """d/a of both readings for each DT and CP row of the study's Table II, at the study's
    D, N (Table I's), R/a and phi (1 - Table II's 1 - phi), beside the study's d/a.

    ``table1``, ``table2``: the study's tables (:func:`fracpack.reproduction.read_study`).
    GAP rows are left out (the construction fixes its radii). Returns a DataFrame.
    """
    import pandas as pd

    N = {r["id"]: int(float(r["N"])) for _, r in table1.iterrows()}
    rows = []
    for k, (_, r) in enumerate(table2.iterrows()):
        if r["protocol"].strip().upper() == "GAP":
            continue
        D, ratio, phi = float(r["D"]), float(r["ratio"]), 1.0 - float(r["one_minus_phi"])
        n = N.get(r["id"], int(round(float(r["N_thousands"]) * 1e3)))
        c = compare_d_over_a(D, n, ratio, phi, draws=draws, seed=seed + k)
        rows.append({"id": r["id"], "D": D, "N": n, "ratio": ratio, "phi": phi,
                     "study_d_over_a": float(r["d_over_a"]), **c,
                     "study_over_quantiles": float(r["d_over_a"]) / c["d_over_a_quantiles"]})
    return pd.DataFrame(rows)
