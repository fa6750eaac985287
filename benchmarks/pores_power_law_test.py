"""The power-law test of D_p and D_c (docs/methods.md section 6) against what it must tell apart.

A fit is reported only when the local slopes over the range's thirds spread by at most
MAX_SLOPE_SPREAD times the slope (fracpack.pores.exponent_fit). This measures the spread
(i) of N_p for pore radii drawn from a power law, the default range from a to the 10th
largest pore, at spans r_top/a of 4, 8 and 25 (the counting noise the test must pass), and
(ii) of plateau-and-cutoff shapes N_p = 1000 exp(-(r/4a)^k) + 1 (what it must reject).

    python benchmarks/pores_power_law_test.py     # -> benchmarks/results/pores-power-law-test.md
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fracpack.pores import MAX_SLOPE_SPREAD, cumulative_count, exponent_fit

HERE = Path(__file__).resolve().parent
A = 1e-3
SAMPLES = 200


def spread_of(values, distribution, hi):
    return exponent_fit(values, distribution, A, hi, "N_p").spread


def main() -> None:
    rng = np.random.default_rng(1)
    lines = ["# The power-law test of D_p and D_c", "",
             f"`python benchmarks/pores_power_law_test.py`; MAX_SLOPE_SPREAD = "
             f"{MAX_SLOPE_SPREAD:g}. Spread: (max - min) / |slope| of the local slopes over "
             "the fit range's thirds.", "",
             "## Pore radii drawn from a power law (must pass)", "",
             f"{SAMPLES} samples each; the number of pores above a is Poisson with mean "
             "10 (span)^D, so the 10th largest sits near span a.", "",
             "| span | D | median | 90% | 99% | rejected |", "|---|---|---|---|---|---|"]
    for span in (4, 8, 25):
        for D in (1.2, 1.5):
            spreads = []
            for _ in range(SAMPLES):
                rp = A * (1 - rng.random(rng.poisson(10 * span**D))) ** (-1 / D)
                if rp.size < 10:
                    continue
                top = np.sort(rp)[-10]
                s = spread_of(rp, lambda r, rp=rp: cumulative_count(rp, r), top)
                if np.isfinite(s):      # a range too short (span < 4 by chance) is not tested
                    spreads.append(s)
            q = np.percentile(spreads, [50, 90, 99])
            rejected = np.mean(np.array(spreads) > MAX_SLOPE_SPREAD)
            lines.append(f"| {span} | {D} | {q[0]:.2f} | {q[1]:.2f} | {q[2]:.2f} | "
                         f"{rejected:.1%} |")
    lines += ["", "## A plateau and a cutoff (must fail)", "",
              "N_p = 1000 exp(-(r/4a)^k) + 1 at 40 radii from a to 6 a.", "",
              "| k | spread |", "|---|---|"]
    r = A * np.geomspace(1, 6, 40)
    for k in (2, 4, 8):
        y = 1000 * np.exp(-(r / (4 * A)) ** k) + 1
        lines.append(f"| {k} | {spread_of(r, lambda x, k=k: np.interp(x, r, y), r[-1]):.2f} |")
    out = HERE / "results" / "pores-power-law-test.md"
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    main()
