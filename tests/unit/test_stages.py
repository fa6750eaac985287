"""fracpack.stages called from Python, file to file, on a tiny case of two trials."""

import os
import stat

import gsd.hoomd
import numpy as np
import pandas as pd
import pytest

from fracpack import stages
from fracpack.errors import ConfigError
from fracpack.io.layouts import read_h5, read_packing, write_h5
from fracpack.settings import (DTSettings, ErosionSettings, FitSettings, PoreSettings,
                               StructureSettings, TrimSettings)

DT = DTSettings(D=1.5, N=300, m=1, bc="zero", phi=0.7, seed=5)
GRID = StructureSettings(nq=24, nr=24, qR_max=200.0)
FIT = FitSettings(q=(2.0, 30.0), r=(0.05, 0.5))
PORES = PoreSettings(pixels=256)


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    """Two trials of a tiny DT case through every stage; the directory."""
    d = tmp_path_factory.mktemp("case")
    for k in range(2):
        t = d / f"trial-{k}"
        stages.pack_dt(DT.replace(trial=k), t / "packing.h5", gsd=t / "packing.gsd")
        stages.structure(t / "packing.h5", t / "curves.h5", GRID)
        stages.pores(t / "packing.h5", t / "pores.h5", PORES)
    trials = [d / f"trial-{k}" for k in range(2)]
    stages.average([t / "curves.h5" for t in trials], d / "curves.h5", FIT, case="tiny")
    stages.exponents_table([d / "curves.h5"], d / "tables/exponents")
    stages.pores_summary([t / "pores.h5" for t in trials], [t / "packing.h5" for t in trials],
                         d / "pores-summary.h5", case="tiny")
    stages.pores_table([d / "pores-summary.h5"], d / "tables/exponents.csv", d / "tables/pores")
    return d


def test_pack_dt_writes_a_valid_packing_and_its_gsd(case, valid_packing):
    p = read_packing(case / "trial-1/packing.h5")
    valid_packing(p.positions, p.radii, "zero")
    assert (p.attrs["trial"], p.attrs["seed"], p.attrs["N"]) == (1, 5, 300)
    assert p.attrs["phi"] == pytest.approx(np.pi * np.sum(p.radii**2), rel=1e-12)
    with gsd.hoomd.open(str(case / "trial-1/packing.gsd"), "r") as traj:
        np.testing.assert_allclose(traj[0].particles.diameter, 2 * p.radii, rtol=1e-6)


def test_same_settings_same_bytes(case, tmp_path):
    stages.pack_dt(DT.replace(trial=1), tmp_path / "again.h5")
    assert (tmp_path / "again.h5").read_bytes() == (case / "trial-1/packing.h5").read_bytes()


def test_trim_keeps_the_centred_square(case, tmp_path):
    src = read_packing(case / "trial-0/packing.h5")
    stages.trim(case / "trial-0/packing.h5", tmp_path / "t.h5", TrimSettings(trim=0.8))
    t = read_packing(tmp_path / "t.h5")
    keep = np.all((src.positions >= 0.1) & (src.positions < 0.9), axis=1)
    np.testing.assert_allclose(t.positions, (src.positions[keep] - 0.1) / 0.8, rtol=1e-12)
    assert t.attrs["trim"] == 0.8 and t.attrs["N_untrimmed"] == 300


def test_structure_grids_are_in_units_of_the_largest_radius(case):
    data, attrs = read_h5(case / "trial-0/curves.h5")
    R = read_packing(case / "trial-0/packing.h5").radii.max()
    np.testing.assert_allclose(data["q"] * R, np.geomspace(0.1, 200.0, 24), rtol=1e-12)
    np.testing.assert_allclose(data["r"] / R, np.geomspace(1e-4, 1.0, 24), rtol=1e-12)
    assert attrs["sigma_r"] == 0.2 and attrs["packing"].endswith("trial-0/packing.h5")


def test_average_is_the_trial_mean_with_its_standard_error(case):
    trials = [read_h5(case / f"trial-{k}/curves.h5") for k in range(2)]
    data, attrs = read_h5(case / "curves.h5")
    M = np.array([d["M"] for d, _ in trials])
    np.testing.assert_allclose(data["M"], M.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(data["M_err"], M.std(axis=0, ddof=1) / np.sqrt(2), rtol=1e-10)
    assert attrs["phi"] == pytest.approx(np.mean([a["phi"] for _, a in trials]), rel=1e-12)
    assert attrs["case"] == "tiny" and attrs["trials"] == 2 and "seed" not in attrs
    assert list(attrs["fit_q"]) == [2.0, 30.0]


def test_tables_hold_the_case(case):
    t1 = pd.read_csv(case / "tables/exponents.csv")
    assert list(t1["case"]) == ["tiny"] and t1["trials"][0] == 2
    assert np.isfinite(t1["D_f"][0])
    t2 = pd.read_csv(case / "tables/pores.csv")
    assert "tiny" in t2.iloc[0].astype(str).tolist()
    for stem in ("exponents", "pores"):
        assert (case / f"tables/{stem}.md").read_text().startswith("|")
        assert "tabular" in (case / f"tables/{stem}.tex").read_text()


def test_pore_summary_is_the_trial_mean(case):
    per_trial = [read_h5(case / f"trial-{k}/pores.h5")[1] for k in range(2)]
    _, attrs = read_h5(case / "pores-summary.h5")
    for key in ("F_p", "S_pcov", "d"):
        assert attrs[key] == pytest.approx(np.mean([a[key] for a in per_trial]), rel=1e-12)
    assert attrs["case"] == "tiny" and attrs["pixels"] == 256


@pytest.mark.slow
def test_figures(case, tmp_path):
    outs = [tmp_path / "f.png", tmp_path / "f.pdf"]
    stages.figure_curves([case / "curves.h5"], "M", outs)
    stages.figure_packing(case / "trial-0/packing.h5", [tmp_path / "p.png"],
                          pores_path=case / "trial-0/pores.h5")
    stages.figure_pore_distributions([case / "pores-summary.h5"], [tmp_path / "d.png"])
    stages.figure_erosion(case / "trial-0/packing.h5", [tmp_path / "e.png"],
                          ErosionSettings(pixels=256, size=32))
    for name in ("f.png", "p.png", "d.png", "e.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "f.pdf").read_bytes()[:4] == b"%PDF"


def test_plot_curves_of_one_trial_draws_it_without_a_band(case, tmp_path, capsys):
    """A trial's curves file has no errors and no fit range: a bare curve, no traceback."""
    from fracpack import cli

    assert cli.main(["plot", "curves", str(case / "trial-0/curves.h5"), "--kind", "S",
                     "--out", str(tmp_path / "t.png"), "--no-progress"]) == 0
    assert (tmp_path / "t.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "one trial's curves" in capsys.readouterr().err
    from fracpack import plots

    data, attrs = read_h5(case / "trial-0/curves.h5")
    fig = plots.curves_figure([("one", data, attrs)], "M")
    ax = fig.axes[0]
    assert [ln.get_gid() for ln in ax.lines if ln.get_gid()] == ["curve:one"]   # no fit marks
    band = ax.collections[0].get_paths()[0].vertices[:, 1]
    x, y = ax.lines[0].get_data()
    gap = np.min(np.abs(band[:, None] - y[None, :]) / y[None, :], axis=1)
    assert gap.max() < 1e-12                            # the band has zero width: on the curve
    plots.pyplot().close(fig)


def test_bad_input_is_refused_before_any_work(case, tmp_path):
    with pytest.raises(ConfigError, match="trim applies to bc = zero only"):
        stages.pack_dt(DT.replace(bc="periodic"), tmp_path / "x.h5", trim=TrimSettings())
    with pytest.raises(ConfigError, match="packing file .*missing.h5 does not exist"):
        stages.structure(tmp_path / "missing.h5", tmp_path / "x.h5", GRID)
    periodic = tmp_path / "periodic.h5"
    stages.pack_dt(DT.replace(bc="periodic"), periodic)
    with pytest.raises(ConfigError, match="structure.rR_max = 20.0"):
        stages.structure(periodic, tmp_path / "x.h5", GRID.replace(rR_max=20.0))
    with pytest.raises(ConfigError, match="kind = 'Q'"):
        stages.figure_curves([case / "curves.h5"], "Q", [tmp_path / "x.png"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["periodic.h5"]


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_outputs_get_the_umask_mode_and_are_atomic(tmp_path, mask):
    old = os.umask(mask)
    try:
        write_h5(tmp_path / "a.h5", {"x": np.arange(3)}, {"k": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.h5").stat().st_mode) == 0o666 & ~mask
    assert [p.name for p in tmp_path.iterdir()] == ["a.h5"]   # no temporaries left
