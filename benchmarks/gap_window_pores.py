"""GAP's pixel pores under three window readings (docs/results.md section 7, "GAP's pores").

The used window keeps the bearing's circles wholly inside it (fracpack.gap.Window, keep
"inside"), so its walls leave holes where the circles they cut were. This measures the
erosion pores (fracpack.pores, 8-neighbour, count "pixels") of that window, and of the same
window with every circle that reaches into it drawn clipped by the walls (no holes), each
normalised by the kept circles (their phi and d, as the pores job does).

    python benchmarks/gap_window_pores.py [--ratio 1575] [--pixels 16384]
"""

import argparse

import numpy as np

from fracpack import gap, pores as pr


def window_circles(ratio: float):
    """Every circle of the default window's strip that reaches into the window (box units),
    and the mask of those wholly inside (the ones `fracpack pack gap` keeps)."""
    geo = gap.bearing_geometry(0, 0)
    r_cut = max(geo.r1, geo.r2) / ratio
    strip = gap.generate_strip(r_cut, 0, 0)
    w = gap.Window()
    x0, y0 = w.x_centre - w.side / 2, w.y_centre - w.side / 2
    x, y, r, _ = strip.copies(x0 - 0.5, x0 + w.side + 0.5)
    reach = ((x + r > x0) & (x - r < x0 + w.side) & (y + r > y0) & (y - r < y0 + w.side)
             & (r >= r_cut * (1 - 1e-9)))
    pos, rad = np.c_[x[reach] - x0, y[reach] - y0] / w.side, r[reach] / w.side
    whole = ((pos - rad[:, None] >= 0) & (pos + rad[:, None] <= 1)).all(axis=1)
    return pos, rad, whole


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--ratio", type=float, default=1575.0)
    p.add_argument("--pixels", type=int, default=16384)
    args = p.parse_args(argv)
    pos, rad, whole = window_circles(args.ratio)
    P = args.pixels
    print(f"R/a {args.ratio:g}: {len(rad)} circles reach into the window, {int(whole.sum())} "
          f"wholly inside; P = {P}")
    print("| window reading | pore fraction of the raster | pore disks | deepest (pixels) | "
          "S_pcov | F_p | d/a | N_p(d)/1e3 | <r>_p/d | S_d | D_c |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for label, sel in (("wholly inside (used)", whole),
                       ("every circle reaching in, clipped by the walls", slice(None))):
        # the raster clips disks at the walls (zero BC); pr.rasterize wants centres inside
        img = np.ones((P, P), dtype=np.uint8)
        pr.pixels._raster_kernel(img, np.ascontiguousarray(pos[sel]),
                                 np.ascontiguousarray(rad[sel]), False)
        y, x, n = pr.erosion_pores(img, 8, "zero", "pixels")
        fraction = float(img.mean())
        del img
        ps = pr.pore_set(np.column_stack([(x + 0.5) / P, (y + 0.5) / P]), n / P, rad[whole],
                         pixels=P, neighbourhood=8, bc="zero", reading="pixels")
        par = pr.pore_parameters(ps, rad[whole], p_range=(1, None), c_range=(1, None))
        print(f"| {label} | {fraction:.4f} | {len(n)} | {int(n.max())} | {par['S_pcov']:.4g} | "
              f"{par['F_p']:.4g} | {par['d_over_a']:.3f} | {par['Np_d'] / 1e3:.3g} | "
              f"{par['mean_rp_over_d']:.3g} | {par['S_d']:.3g} | {par['D_c']:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
