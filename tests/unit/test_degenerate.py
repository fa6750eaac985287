"""Degenerate results that used to look valid: refused with a sentence, or warned about."""

import logging

import numpy as np
import pytest

from fracpack import stages
from fracpack.cli import main
from fracpack.errors import ConfigError
from fracpack.io.layouts import read_h5
from fracpack.scene import read_scene
from fracpack.settings import (DTSettings, FitSettings, GapSettings, PoreSettings,
                               StructureSettings, TrimSettings)
from fracpack.structure.grids import log_grid
from fracpack.structure.periodic import shell_edges, shell_vectors

ZERO = DTSettings(D=1.5, N=300, m=1, bc="zero", phi=0.7, seed=5)
PERIODIC = DTSettings(D=1.5, N=300, m=1, bc="periodic", phi=0.7, seed=5)
GRID = StructureSettings(nq=40, nr=24, qR_max=200.0, rR_max=0.4)


@pytest.fixture(scope="module")
def zero_packing(tmp_path_factory):
    out = tmp_path_factory.mktemp("zero") / "p.h5"
    return out, stages.pack_dt(ZERO, out, gsd=None)


@pytest.fixture(scope="module")
def periodic_case(tmp_path_factory):
    """Two periodic trials, their curves and the case file; (directory, R)."""
    d = tmp_path_factory.mktemp("periodic")
    for k in range(2):
        p = stages.pack_dt(PERIODIC.replace(trial=k), d / f"p{k}.h5", gsd=None)
        stages.structure(d / f"p{k}.h5", d / f"c{k}.h5", GRID)
    return d, float(p.radii.max())


def test_trim_to_no_disk_is_refused(zero_packing, tmp_path):
    path, packing = zero_packing
    # a square smaller than the distance of the centre nearest the middle keeps none
    nearest = float(np.abs(packing.positions - 0.5).max(axis=1).min())
    with pytest.raises(ConfigError, match="trim = .* keeps no disk"):
        stages.trim(path, tmp_path / "t.h5", TrimSettings(trim=1.8 * nearest))
    assert not (tmp_path / "t.h5").exists()


def _giant_in_the_middle(path):
    """A valid zero-BC packing: a disk of radius 0.15 at the centre and small ones around."""
    from fracpack.io.layouts import write_packing
    from fracpack.packing import Packing

    small = np.array([[0.1, 0.1], [0.9, 0.1], [0.1, 0.9], [0.9, 0.9], [0.5, 0.9]])
    pos = np.vstack([[0.5, 0.5], small])
    radii = np.array([0.15] + [0.02] * len(small))
    write_packing(path, Packing(pos, radii, {"protocol": "dt", "bc": "zero", "D": 1.5,
                                             "ratio": 7.5, "m": 1, "seed": 0, "trial": 0}))


def test_trim_to_overhanging_giants_is_refused(tmp_path, capsys):
    src = tmp_path / "p.h5"
    _giant_in_the_middle(src)
    # edge 0.2 keeps the centre disk only, rescaled to radius 0.75 box (phi 1.77)
    with pytest.raises(SystemExit) as ex:
        main(["trim", str(src), "--trim", "0.2", "--out", str(tmp_path / "t.h5"), "--no-gsd"])
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert "trim = 0.2 keeps 1 disks whose largest becomes 0.75 box" in err
    assert "trim must be above 2 R = 0.3" in err
    assert not (tmp_path / "t.h5").exists()


def test_trim_to_few_disks_warns(tmp_path, caplog):
    src = tmp_path / "p.h5"
    _giant_in_the_middle(src)
    with caplog.at_level(logging.WARNING):
        out = stages.trim(src, tmp_path / "t.h5", TrimSettings(trim=0.9))
    assert out.N == 6
    assert any("keeps only 6 of 6 disks" in r.getMessage() for r in caplog.records)


def test_a_gap_window_without_circles_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="holds no circle"):
        stages.pack_gap(GapSettings(ratio=20, window_side=1e-6), tmp_path / "g.h5")
    assert not (tmp_path / "g.h5").exists()


def test_pores_below_one_pixel_are_refused(zero_packing, tmp_path):
    path, packing = zero_packing
    a = float(packing.radii.min())
    pixels = int(0.5 / a)  # a at half a pixel
    with pytest.raises(ConfigError, match=rf"pores.pixels = {pixels} puts the smallest disk "
                                          rf"radius .* below one pixel: pores.pixels must be "
                                          rf"at least {int(np.ceil(1 / a))}"):
        stages.pores(path, tmp_path / "q.h5", PoreSettings(pixels=pixels))
    assert not (tmp_path / "q.h5").exists()


def test_pores_without_a_fit_range_warn(zero_packing, tmp_path, caplog):
    path, _ = zero_packing
    with caplog.at_level(logging.WARNING):
        attrs = stages.pores(path, tmp_path / "q.h5", PoreSettings(pixels=256, p_range=(50, 60)))
    assert np.isnan(attrs["D_p"])
    assert any("D_p is NaN" in r.getMessage() and r.levelno == logging.WARNING
               for r in caplog.records)


def _lattice_shell_empty(q):
    """Independent reference: enumerate the lattice vectors of each shell."""
    e = shell_edges(q)
    return np.array([shell_vectors(e[k], e[k + 1])[0].size == 0 for k in range(q.size)])


def test_periodic_curves_flag_the_undefined_q(periodic_case):
    d, R = periodic_case
    data, attrs = read_h5(d / "c0.h5")
    undefined = _lattice_shell_empty(data["q"])
    assert undefined.any() and not undefined.all()
    np.testing.assert_array_equal(data["S_defined"], ~undefined)
    assert np.all(np.isnan(data["S"][undefined])) and np.all(np.isfinite(data["S"][~undefined]))
    assert "no reciprocal-lattice vector" in attrs["S_undefined"]


def test_zero_bc_curves_are_defined_everywhere(zero_packing, tmp_path):
    path, _ = zero_packing
    stages.structure(path, tmp_path / "c.h5", GRID.replace(rR_max=1.0))
    data, attrs = read_h5(tmp_path / "c.h5")
    assert data["S_defined"].all() and "S_undefined" not in attrs


def test_fits_refuse_a_q_range_beyond_the_defined_s(periodic_case, tmp_path, caplog):
    d, R = periodic_case
    data, _ = read_h5(d / "c0.h5")
    qR, defined = data["qR"], data["S_defined"]
    first = qR[defined].min()
    low = FitSettings(q=(float(qR[0]), 100.0), r=(0.05, 0.3))
    stages.average([d / "c0.h5", d / "c1.h5"], tmp_path / "case.h5", low, case="p")
    case, cattrs = read_h5(tmp_path / "case.h5")
    np.testing.assert_array_equal(case["S_defined"], defined)
    assert "S_undefined" in cattrs
    with pytest.raises(ConfigError, match=rf"case p: fit.q = .* reaches q where S is undefined "
                                          rf".*S is defined from q\*R = {first:.4g}"):
        stages.exponents_table([tmp_path / "case.h5"], tmp_path / "e")
    # from the first defined q: the undefined ones inside are left out, with a warning
    inside = int(np.sum(~defined & (qR >= first) & (qR <= 100.0)))
    assert inside > 0, "the grid must have undefined q between lattice shells"
    ok = FitSettings(q=(float(first), 100.0), r=(0.05, 0.3))
    stages.average([d / "c0.h5", d / "c1.h5"], tmp_path / "case2.h5", ok, case="p")
    with caplog.at_level(logging.WARNING):
        rows = stages.exponents_table([tmp_path / "case2.h5"], tmp_path / "e2")
    assert np.isfinite(rows[0]["alpha"])
    assert any(f"{inside} q values where S is undefined are left out" in r.getMessage()
               for r in caplog.records)


def test_config_refuses_a_periodic_fit_range_with_undefined_q():
    from fracpack.disks import power_law_disks
    from fracpack.structure.periodic import shell_defined

    case = {"id": "p", "protocol": "dt", "D": 1.5, "N": 300, "m": 1, "bc": "periodic",
            "phi": 0.7, "structure": {"rR_max": 0.4}, "fit": {"q": [0.2, 30.0], "r": [0.05, 0.3]}}
    R = power_law_disks(1.5, 300, 0.7, m=1).R
    qR = log_grid(0.1, 3000.0, 300)
    assert not shell_defined(qR / R)[qR <= 0.2].any()
    with pytest.raises(ConfigError, match="case p: fit.q = \\[0.2, 30\\] reaches q where S "
                                          "is undefined"):
        read_scene({"cases": [case]})
    # from the first defined q on, the case reads
    first = float(qR[shell_defined(qR / R)].min())
    read_scene({"cases": [dict(case, fit={"q": [first, 30.0], "r": [0.05, 0.3]})]})


def test_trim_may_exceed_phi_1_by_overhang(tmp_path):
    """The trimmed construction counts overhanging disks whole (dt-1575 at 0.92: phi 1.013)."""
    from fracpack.io.layouts import write_packing
    from fracpack.packing import Packing

    src = tmp_path / "p.h5"
    pos = np.array([[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]])
    write_packing(src, Packing(pos, np.full(4, 0.24), {"protocol": "dt", "bc": "zero", "D": 1.5,
                                                        "ratio": 1.0, "m": 4, "seed": 0,
                                                        "trial": 0}))
    out = stages.trim(src, tmp_path / "t.h5", TrimSettings(trim=0.6))
    assert out.N == 4 and out.radii.max() == pytest.approx(0.4)
    assert out.phi == pytest.approx(4 * np.pi * 0.16) and out.phi > 1
