import subprocess
import sys

import gsd.hoomd
import numpy as np
import pytest

from fracpack.cli import main
from fracpack.io.layouts import read_packing

BASE = ["pack", "dt", "--D", "1.5", "--N", "1000", "--ratio", "100", "--bc", "zero",
        "--phi", "0.8", "--seed", "7", "--no-progress"]


def _with(args, **changes):
    args = list(args)
    for key, value in changes.items():
        flag = "--" + key.replace("_", "-")
        if flag in args:
            args[args.index(flag) + 1] = value
        else:
            args += [flag, value]
    return args


def test_pack_dt_writes_the_contract_layout(tmp_path, valid_packing):
    out = tmp_path / "p.h5"
    assert main(BASE + ["--out", str(out), "--trial", "2"]) == 0
    p = read_packing(out)
    for key in ("protocol", "bc", "phi", "D", "ratio", "N", "m", "seed", "trial",
                "fracpack_version", "triangulation", "placement", "phi_target"):
        assert key in p.attrs
    assert (p.attrs["protocol"], p.attrs["bc"], p.attrs["seed"], p.attrs["trial"]) == \
        ("dt", "zero", 7, 2)
    assert p.positions.shape == (1000, 2) and p.positions.dtype == np.float64
    assert p.attrs["N"] == 1000 and p.attrs["m"] == 1
    assert p.attrs["phi"] == pytest.approx(0.8)
    valid_packing(p.positions, p.radii, "zero")
    with gsd.hoomd.open(str(out.with_suffix(".gsd")), "r") as traj:
        frame = traj[0]
        np.testing.assert_allclose(frame.particles.diameter, 2 * p.radii, rtol=1e-6)
        np.testing.assert_allclose(frame.particles.position[:, :2], p.positions - 0.5, atol=1e-6)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.gsd", "p.h5"]  # no temporaries


def test_same_seed_same_bytes_m_equals_ratio(tmp_path):
    a, b, c = (tmp_path / n for n in ("a.h5", "b.h5", "c.h5"))
    main(BASE + ["--out", str(a), "--no-gsd"])
    main(BASE + ["--out", str(b), "--no-gsd"])
    main(_with(BASE, trial="1") + ["--out", str(c), "--no-gsd"])
    assert a.read_bytes() == b.read_bytes()
    assert read_packing(a).positions.tobytes() != read_packing(c).positions.tobytes()
    # --m 1 is the same disk set as --ratio 100 at N = 1000
    m_args = [x for x in BASE if x not in ("--ratio", "100")] + ["--m", "1"]
    d = tmp_path / "d.h5"
    main(m_args + ["--out", str(d), "--no-gsd"])
    np.testing.assert_array_equal(read_packing(a).positions, read_packing(d).positions)


def test_placement_option_reaches_the_packing(tmp_path, valid_packing):
    out = tmp_path / "p.h5"
    assert main(_with(BASE, placement="contact") + ["--out", str(out), "--no-gsd"]) == 0
    p = read_packing(out)
    assert p.attrs["placement"] == "contact"
    valid_packing(p.positions, p.radii, "zero")
    default = tmp_path / "d.h5"
    main(BASE + ["--out", str(default), "--no-gsd"])
    assert read_packing(default).attrs["placement"] == "uniform"
    assert p.positions.tobytes() != read_packing(default).positions.tobytes()


def test_sampler_option_reaches_the_packing(tmp_path, valid_packing):
    out = {s: tmp_path / f"{s}.h5" for s in ("boxes", "cells")}
    for sampler, path in out.items():
        assert main(_with(BASE, sampler=sampler) + ["--out", str(path), "--no-gsd"]) == 0
    got = {s: read_packing(path) for s, path in out.items()}
    for sampler, p in got.items():
        assert p.attrs["sampler"] == sampler
        valid_packing(p.positions, p.radii, "zero")
    assert got["boxes"].positions.tobytes() != got["cells"].positions.tobytes()


@pytest.mark.parametrize("changes,field", [
    (dict(D="2.2"), "D"), (dict(phi="1.5"), "phi"), (dict(bc="open"), "bc"),
    (dict(ratio="45"), "ratio"), (dict(seed="-1"), "seed"), (dict(trial="-2"), "trial"),
    (dict(rebuild_fraction="0"), "rebuild_fraction"), (dict(trim="1.5"), "trim"),
    (dict(placement="tangent"), "placement"), (dict(sampler="darts"), "sampler"),
])
def test_bad_arguments_fail_before_packing_naming_the_field(tmp_path, capsys, changes, field):
    out = tmp_path / "p.h5"
    with pytest.raises(SystemExit) as err:
        main(_with(BASE, **changes) + ["--out", str(out)])
    assert err.value.code == 2
    assert field in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_unreachable_target_exits_with_a_report(tmp_path):
    out = tmp_path / "p.h5"
    args = _with(BASE, phi="0.97", ratio="10", N="1000") + ["--max-failures", "2000"]
    args[args.index("--ratio"):args.index("--ratio") + 2] = ["--m", "25"]
    proc = subprocess.run([sys.executable, "-m", "fracpack.cli", *args, "--out", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 1
    assert "not reachable" in proc.stderr and "disks left" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_trim_command(tmp_path, capsys):
    src, out = tmp_path / "p.h5", tmp_path / "t.h5"
    main(BASE + ["--out", str(src), "--no-gsd"])
    assert main(["trim", str(src), "--trim", "0.92", "--out", str(out), "--no-gsd"]) == 0
    t = read_packing(out)
    assert t.attrs["trim"] == 0.92 and t.N < 1000
    assert 0 < t.attrs["phi_square"] < t.attrs["phi"]
    logged = capsys.readouterr().err
    assert f"phi = {t.phi:.6f} (disks counted whole)" in logged
    assert f"phi_square = {t.attrs['phi_square']:.6f}" in logged
    with pytest.raises(SystemExit):
        main(["trim", str(tmp_path / "missing.h5"), "--out", str(out)])


def test_structure_smoothing_width_follows_the_protocol(tmp_path):
    from fracpack.io.layouts import read_h5

    dt_p, gap_p = tmp_path / "dt.h5", tmp_path / "gap.h5"
    main(BASE + ["--out", str(dt_p), "--no-gsd"])
    main(["pack", "gap", "--ratio", "20", "--out", str(gap_p), "--no-gsd"])
    grid = ["--nq", "20", "--nr", "20", "--no-progress"]
    widths = {}
    for name, packing in (("dt", dt_p), ("gap", gap_p)):
        out = tmp_path / f"{name}-curves.h5"
        assert main(["structure", str(packing), "--out", str(out), *grid]) == 0
        widths[name] = read_h5(out)[1]["sigma_r"]
    assert widths == {"dt": 0.2, "gap": 0.25}
    out = tmp_path / "given.h5"
    main(["structure", str(gap_p), "--out", str(out), "--sigma-r", "0.3", *grid])
    assert read_h5(out)[1]["sigma_r"] == 0.3


def test_abbreviated_options_are_refused(tmp_path):
    args = [a if a != "--ratio" else "--rat" for a in BASE]
    with pytest.raises(SystemExit):
        main(args + ["--out", str(tmp_path / "p.h5")])
    assert not (tmp_path / "p.h5").exists()


def test_pores_range_must_be_numbers(tmp_path, capsys):
    src = tmp_path / "p.h5"
    main(BASE + ["--out", str(src), "--no-gsd"])
    with pytest.raises(SystemExit):
        main(["pores", str(src), "--p-range", "x", "auto", "--out", str(tmp_path / "o.h5")])
    assert "p_range = x auto" in capsys.readouterr().err
