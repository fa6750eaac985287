"""The pores stages end to end: the CLI, a case summary (fracpack.stages.summarize_pores),
Table II."""

import numpy as np

from fracpack import pores


# --- files: CLI, case summary, Table II ---------------------------------------------------

def test_cli_summary_and_table_round_trip(packing, tmp_path):
    from fracpack import cli, stages, tables
    from fracpack.io.layouts import read_h5, write_packing
    from fracpack.packing import Packing

    pos, r = packing
    files = []
    for k in range(2):
        attrs = {"protocol": "dt", "bc": "periodic", "D": 1.5, "ratio": 14.1, "m": 2,
                 "seed": 1, "trial": k}
        kf = tmp_path / f"packing-{k}.h5"
        write_packing(kf, Packing(positions=(pos + 0.1 * k) % 1.0, radii=r, attrs=attrs))
        pf = tmp_path / f"pores-{k}.h5"
        assert cli.main(["pores", str(kf), "--pixels", "512", "--p-range", "0.2", "auto",
                         "--out", str(pf)]) == 0
        files.append((pf, kf))
    data, attrs = read_h5(files[0][0])
    assert data["centers"].shape == (attrs["K"], 2) and data["radii"].shape == (attrs["K"],)
    assert attrs["pixels"] == 512 and np.isclose(attrs["phi"], np.pi * np.sum(r**2))
    assert np.isclose(attrs["F_p"], np.pi * np.sum(data["radii"] ** 2) / (1 - attrs["phi"]))
    sdata, sattrs = stages.summarize_pores([f[0] for f in files], [f[1] for f in files])
    per_trial = [read_h5(f[0])[1]["S_pcov"] for f in files]
    assert np.isclose(sattrs["S_pcov"], np.mean(per_trial))
    assert np.isclose(sattrs["S_pcov_sem"], np.std(per_trial, ddof=1) / np.sqrt(2))
    assert sdata["Np"].shape == (2, pores.CURVE_POINTS)
    _, one = stages.summarize_pores([files[0][0]], [files[0][1]])      # one trial: no error (NaN)
    assert one["S_pcov"] == per_trial[0] and np.isnan(one["S_pcov_sem"])
    out = [tmp_path / f"t.{e}" for e in ("csv", "md", "tex")]
    tables.write_pore_table([("c1", sattrs)], *out, alpha={"c1": (1.49, 0.01)})
    import pandas as pd
    row = pd.read_csv(out[0]).iloc[0]
    assert np.isclose(row["S_pcov"], sattrs["S_pcov"], rtol=1e-5) and row["alpha"] == 1.49
    assert np.isclose(row["Np_d"], sattrs["Np_d"], rtol=1e-5)
    assert "| c1 |" in out[1].read_text() and r"\end{tabular}" in out[2].read_text()
