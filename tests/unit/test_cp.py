"""Tests of the CP protocol (fracpack.cp): a real tiny LAMMPS run plus checks of its pieces."""

import dataclasses
import math

import numpy as np
import pytest

from fracpack import stages
from fracpack.cp import checks, parse, process, render, restart
from fracpack.cp.run import run_cp
from fracpack.disks import power_law_disks
from fracpack.errors import ConfigError, CPError
from fracpack.io.gsd import gsd_beside
from fracpack.io.layouts import read_packing, write_packing
from fracpack.packing import Packing
from fracpack.settings import CPParams

# LAMMPS is a pinned dependency (envs/requirements.txt): a missing one fails these tests
# rather than skipping them.
N, M, PHI_START = 300, 3, 0.66
FAST = CPParams(ke_threshold=1e-8)


def rsa_start(n=N, m=M, phi=PHI_START, seed=0, bc="periodic"):
    """A random non-overlapping periodic packing by brute-force rejection, largest first."""
    ds = power_law_disks(1.5, n, phi, m=m)
    rng = np.random.default_rng(seed)
    r = ds.radii
    pos = np.zeros((n, 2))
    for k in range(n):
        for _ in range(100_000):
            p = rng.random(2)
            d = pos[:k] - p
            d -= np.round(d)
            if np.all(np.hypot(d[:, 0], d[:, 1]) > r[:k] + r[k]):
                pos[k] = p
                break
        else:
            raise RuntimeError("rejection sampler stuck")
    return Packing(pos, r.copy(), {"protocol": "rsa", "bc": bc, "D": 1.5, "ratio": ds.ratio,
                                   "m": ds.m, "seed": 7, "trial": 2})


def brute_overlap(pos, rad):
    """Largest overlap over all pairs by the O(N^2) minimum-image sum, box units."""
    d = pos[:, None, :] - pos[None, :, :]
    d -= np.round(d)
    dist = np.hypot(d[..., 0], d[..., 1])
    over = rad[:, None] + rad[None, :] - dist
    np.fill_diagonal(over, -np.inf)
    return max(0.0, over.max())


@pytest.fixture(scope="module")
def cp_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("cp")
    start = rsa_start()
    write_packing(root / "start.h5", start)
    # a coarser kinetic-energy threshold than the default keeps the test short: the
    # rattlers' slow decay below it does not move phi or P (benchmarks/results/cp.md)
    result = stages.pack_cp(root / "start.h5", root / "packing.h5", FAST,
                            gsd=gsd_beside(root / "packing.h5"), keep_state=True)
    return start, result, root


@pytest.mark.lammps
def test_tiny_run_reaches_the_target_pressure(cp_run):
    start, result, root = cp_run
    p = read_packing(root / "packing.h5")
    pa = CPParams().pressure
    # pressure recomputed in Python from the read-back state (independent of LAMMPS's)
    assert abs(p.attrs["cp_P_final"] / pa - 1.0) < 0.01
    # and LAMMPS's own value at the same step agrees with it, up to the damping force
    # evaluated with the end-of-step velocities (LAMMPS uses the half-step ones)
    assert p.attrs["cp_P_lammps"] == pytest.approx(p.attrs["cp_P_final"], rel=5e-4)
    assert p.phi > start.phi + 0.1
    assert p.attrs["cp_ke_per_disk"] < FAST.ke_threshold


@pytest.mark.lammps
def test_tiny_run_geometry(cp_run):
    start, result, root = cp_run
    p = read_packing(root / "packing.h5")
    a = p.radii.min()
    assert brute_overlap(p.positions, p.radii) / a < 0.05
    assert brute_overlap(p.positions, p.radii) / a == pytest.approx(p.attrs["cp_max_overlap_a"],
                                                                      rel=1e-9)
    assert np.all((p.positions >= 0.0) & (p.positions < 1.0))
    # radii are the start radii times one factor (the box shrank)
    np.testing.assert_allclose(p.radii / start.radii, p.radii[0] / start.radii[0], rtol=1e-12)
    assert p.phi == pytest.approx(math.pi * np.sum((start.radii / start.radii.min())**2)
                                  / p.attrs["cp_box_a"]**2, rel=1e-12)
    assert p.N == start.N


@pytest.mark.lammps
def test_masses_read_back_are_disk_masses(cp_run):
    _, result, _ = cp_run
    _, _, cols = parse.read_dump(result.workdir / render.DUMP_NAME)
    np.testing.assert_allclose(cols["mass"], np.pi * cols["radius"]**2, rtol=1e-12)
    assert cols["radius"].min() == pytest.approx(1.0, rel=1e-12)  # a = 1 in LAMMPS units


@pytest.mark.lammps
def test_attributes_and_files(cp_run):
    start, result, root = cp_run
    p = read_packing(root / "packing.h5")
    for k in ("D", "ratio", "m", "seed", "trial"):
        assert p.attrs[k] == start.attrs[k]
    assert p.attrs["protocol"] == "cp" and p.attrs["bc"] == "periodic"
    assert p.attrs["cp_pressure"] == CPParams().pressure
    assert p.attrs["phi_start"] == pytest.approx(PHI_START)
    assert (root / "packing.gsd").is_file()
    work = stages.cp_workdir(root / "packing.h5")
    assert work == result.workdir
    for name in (render.INPUT_NAME, render.LOG_NAME, render.THERMO_NAME):
        assert (work / name).is_file()
    assert (work / render.INPUT_NAME).read_text() == render.render_input(FAST, start.attrs["ratio"])
    thermo = parse.read_thermo(work / render.THERMO_NAME)
    assert thermo[-1, 0] == p.attrs["cp_steps"]
    # phi column against the box edge column
    area = math.pi * np.sum((start.radii / start.radii.min())**2)
    np.testing.assert_allclose(thermo[:, 1], area / thermo[:, 6]**2, rtol=1e-9)


def test_rendered_input_is_deterministic_and_complete():
    params = CPParams()
    a = render.render_input(params, 21.5)
    assert a == render.render_input(CPParams(), 21.5)
    assert "@" not in a
    for line in ("dimension       2", "atom_style      sphere", "boundary        p p p",
                 "set             type 1 density/disc 1.0", "fix             integrate all nve/sphere disc",
                 "pair_style      gran/hooke 1.0 0.0 0.5 0.0 0.0 0 limit_damping",
                 "fix             plane all enforce2d", "thermo_modify   norm no lost error flush yes",
                 "comm_modify     mode multi vel yes", "units           lj"):
        assert line in a
    assert f"timestep        {math.pi**1.5 / 25:.10g}" in a
    assert "press/berendsen iso 0.0001 0.0001 5 modulus 1" in a
    bounds = render.collection_bounds(21.5, 2.0)
    assert bounds[-1] > 43.0 and bounds[0] == 4.0 and len(bounds) == 5
    assert f"collection/interval 5 4 8 16 32 {bounds[-1]:.10g}" in a
    b = render.render_input(CPParams(pressure=2e-4, neighbor="bin"), 21.5)
    assert b != a and "neighbor        0.5 bin" in b and "collection/interval" not in b
    assert "comm_modify     mode single vel yes" in b


@pytest.mark.parametrize("bad, field", [
    (dict(pressure=0.0), "cp.pressure"), (dict(pressure=-1e-4), "cp.pressure"),
    (dict(dt_fraction=0.2), "cp.dt_fraction"), (dict(dt_fraction=0.0), "cp.dt_fraction"),
    (dict(pdamp=0.0), "cp.pdamp"), (dict(stop_on="some"), "cp.stop_on"),
    (dict(neighbor="nsq"), "cp.neighbor"), (dict(max_steps=0), "cp.max_steps"),
    (dict(pressure_tol=0.0), "cp.pressure_tol"),
])
def test_invalid_parameters_refused_before_lammps(bad, field, tmp_path, monkeypatch):
    def no_lammps(*args, **kwargs):
        raise AssertionError("LAMMPS must not start")
    monkeypatch.setattr(process.subprocess, "Popen", no_lammps)
    write_packing(tmp_path / "start.h5", rsa_start(n=60, m=3, phi=0.3))
    with pytest.raises(ConfigError, match=field):
        stages.pack_cp(tmp_path / "start.h5", tmp_path / "p.h5", CPParams(**bad))
    with pytest.raises(ConfigError, match=field):
        CPParams.from_dict(bad)
    assert not (tmp_path / "p.lammps").exists()


def test_bad_start_refused_before_lammps(tmp_path, monkeypatch):
    def no_lammps(*args, **kwargs):
        raise AssertionError("LAMMPS must not start")
    monkeypatch.setattr(process.subprocess, "Popen", no_lammps)
    with pytest.raises(ConfigError, match="does not exist"):
        stages.pack_cp(tmp_path / "missing.h5", tmp_path / "p.h5", CPParams())
    write_packing(tmp_path / "zero.h5", rsa_start(n=60, m=3, phi=0.3, bc="zero"))
    with pytest.raises(ConfigError, match="periodic"):
        stages.pack_cp(tmp_path / "zero.h5", tmp_path / "p.h5", CPParams())
    # m = 1 at D = 1.5: the largest disk would exceed a quarter of the box (minimum image)
    write_packing(tmp_path / "big.h5", rsa_start(n=30, m=1, phi=0.3))
    with pytest.raises(ConfigError, match="0.25 of the box"):
        stages.pack_cp(tmp_path / "big.h5", tmp_path / "p.h5", CPParams())
    with pytest.raises(ConfigError, match="unknown cp parameters"):
        CPParams.from_dict({"presure": 1e-4})
    with pytest.raises(ConfigError, match="protocol"):
        stages.pack_cp(tmp_path / "zero.h5", tmp_path / "p.h5", CPParams(), protocol="dtcp")


@pytest.mark.lammps
def test_lammps_failure_names_its_log(tmp_path, monkeypatch):
    broken = render._template().replace("pair_coeff      * *", "pair_coeff      * * nonsense")
    monkeypatch.setattr(render, "_template", lambda: broken)
    with pytest.raises(CPError, match=r"log\.lammps.*ERROR"):
        run_cp(rsa_start(n=60, m=3, phi=0.3), CPParams(), tmp_path / "w")


@pytest.mark.lammps
def test_step_cap_is_an_error(tmp_path):
    with pytest.raises(CPError, match="max_steps = 2000.*log.lammps"):
        run_cp(rsa_start(n=60, m=3, phi=0.3), CPParams(max_steps=2000), tmp_path / "w")


def _fake_dump(path, radius, mass, xy, box=10.0, ids=None):
    n = len(radius)
    ids = np.arange(1, n + 1) if ids is None else ids
    lines = ["ITEM: TIMESTEP", "5", "ITEM: NUMBER OF ATOMS", str(n),
             "ITEM: BOX BOUNDS pp pp pp", f"0 {box}", f"0 {box}", "-1 1",
             "ITEM: ATOMS id radius mass x y vx vy"]
    lines += [f"{i} {r} {m} {x} {y} 0 0" for i, r, m, (x, y) in zip(ids, radius, mass, xy)]
    path.write_text("\n".join(lines) + "\n")


def test_read_back_checks(tmp_path):
    r = np.array([1.0, 1.0, 1.0])
    m = np.pi * r**2
    log = tmp_path / "log.lammps"
    ok = np.array([[1.0, 1.0], [3.0, 1.0], [5.0, 5.0]])  # disks 1 and 2 just touch
    _fake_dump(tmp_path / "d", r, m, ok)
    packing, found = checks.read_final_state(tmp_path / "d", r, CPParams(), log)
    assert found["attrs"]["cp_max_overlap_a"] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(packing.positions, ok / 10.0)
    cases = {
        "overlap of 0.1 a": ok - np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.0]]),
        "NaN": np.where(ok == 5.0, np.nan, ok),
    }
    for message, xy in cases.items():
        _fake_dump(tmp_path / "d", r, m, xy)
        with pytest.raises(CPError, match=f"{message}.*log.lammps"):
            checks.read_final_state(tmp_path / "d", r, CPParams(), log)
    _fake_dump(tmp_path / "d", r[:2], m[:2], ok[:2])
    with pytest.raises(CPError,
                       match=r"2 disk rows for 3 disks: 1 ids missing \(lost atoms\).*log.lammps"):
        checks.read_final_state(tmp_path / "d", r, CPParams(), log)


def test_final_state_overlap_bound_is_relative_for_giants(tmp_path):
    # the state the absolute bound refused at R/a 292 (docs/results.md section 6): two
    # R = 292 a disks overlapping by 0.18 a, 6 p_a R / kn (p_a R / kn = 0.0292 a), beside
    # a small pair
    r = np.array([292.0, 292.0, 1.0, 1.0])
    m = np.pi * r**2
    log = tmp_path / "log.lammps"

    def state(giants, small):
        return np.array([[300.0, 300.0], [300.0 + 584.0 - giants, 300.0],
                         [1500.0, 1500.0], [1500.0 + 2.0 - small, 1500.0]])

    _fake_dump(tmp_path / "d", r, m, state(0.18, 0.0), box=2000.0)
    _, found = checks.read_final_state(tmp_path / "d", r, CPParams(), log)
    assert found["attrs"]["cp_max_overlap_a"] == pytest.approx(0.18, rel=1e-9)
    # the absolute bound alone (the rule before) refuses it
    with pytest.raises(CPError, match="0.18 a between disks of radii 292 a and 292 a"):
        checks.read_final_state(tmp_path / "d", r, CPParams(max_overlap_load=0.0), log)
    # small disks keep the absolute bound: 0.06 a > max(0.05 a, 100 p_a a / kn = 0.01 a)
    _fake_dump(tmp_path / "d", r, m, state(0.18, 0.06), box=2000.0)
    with pytest.raises(CPError, match="radii 1 a and 1 a.*1 pairs beyond it"):
        checks.read_final_state(tmp_path / "d", r, CPParams(), log)
    # giants beyond their relative bound (100 p_a R / kn = 2.92 a) are refused: 6.4 a is
    # what a stop at KE < 1e-6 left between them at R/a 292 (benchmarks/results/cp-tradeoff-first-runs.md)
    _fake_dump(tmp_path / "d", r, m, state(6.4, 0.0), box=2000.0)
    with pytest.raises(CPError, match="6.4 a between disks of radii 292 a and 292 a"):
        checks.read_final_state(tmp_path / "d", r, CPParams(), log)
    # a small disk against a giant: the giant's load (2.92 a), but at most half its own
    # radius (0.5 a)
    r = np.array([292.0, 1.0, 1.0])
    xy = np.array([[300.0, 300.0], [300.0 + 293.0 - 0.4, 300.0], [1500.0, 1500.0]])
    _fake_dump(tmp_path / "d", r, np.pi * r**2, xy, box=2000.0)
    checks.read_final_state(tmp_path / "d", r, CPParams(), log)
    xy[1, 0] -= 0.2
    _fake_dump(tmp_path / "d", r, np.pi * r**2, xy, box=2000.0)
    with pytest.raises(CPError, match="0.6 a between disks of radii 292 a and 1 a"):
        checks.read_final_state(tmp_path / "d", r, CPParams(), log)


def test_granular_pressure_two_disks():
    # two unit disks overlapping by delta along x in a periodic box of edge L,
    # one across the boundary (minimum image)
    L, delta = 10.0, 0.01
    pos = np.array([[0.5, 5.0], [10.0 - (1.5 - delta), 5.0]])
    r = np.array([1.0, 1.0])
    d = 2.0 - delta
    assert checks.granular_pressure(pos, r, L) == pytest.approx(d * delta / (2 * L * L), rel=1e-12)
    # approaching at relative normal speed u: F = kn delta + Meff gn u, plus 2 KE
    u = 1e-3
    v = np.array([[-u / 2, 0.0], [u / 2, 0.0]])
    meff = np.pi / 2
    force = delta + meff * 0.5 * u
    ke = np.pi * (u / 2) ** 2
    assert checks.granular_pressure(pos, r, L, v) == pytest.approx(
        (2 * ke + d * force) / (2 * L * L), rel=1e-12)
    # separating fast enough: the damped force is clipped at zero (limit_damping)
    assert checks.granular_pressure(pos, r, L, -100 * v) == pytest.approx(
        2 * np.pi * (50 * u) ** 2 / (2 * L * L), rel=1e-12)


@pytest.mark.lammps
def test_cli_pack_cp(tmp_path, monkeypatch):
    from fracpack import cli

    write_packing(tmp_path / "start.h5", rsa_start(n=120, m=3, phi=0.6))
    rc = cli.main(["pack", "cp", "--from", str(tmp_path / "start.h5"), "--out",
                   str(tmp_path / "p.h5"), "--protocol", "dt+cp", "--ke-threshold", "1e-8",
                   "--workdir", str(tmp_path / "run"), "--no-gsd", "--no-progress"])
    assert rc == 0
    p = read_packing(tmp_path / "p.h5")
    assert p.attrs["protocol"] == "dt+cp" and p.attrs["cp_ke_threshold"] == 1e-8
    assert abs(p.attrs["cp_P_final"] / 1e-4 - 1) < 0.01
    assert (tmp_path / "run" / render.LOG_NAME).is_file() and not (tmp_path / "p.gsd").exists()

    def no_lammps(*args, **kwargs):
        raise AssertionError("LAMMPS must not start")
    monkeypatch.setattr(process.subprocess, "Popen", no_lammps)
    for bad in (["--pressure", "-1"], ["--dt-fraction", "0.3"], ["--stop-on", "x"]):
        with pytest.raises(SystemExit) as exc:
            cli.main(["pack", "cp", "--from", str(tmp_path / "start.h5"), "--out",
                      str(tmp_path / "q.h5"), *bad])
        assert exc.value.code == 2


@pytest.mark.lammps
def test_same_start_same_bits(tmp_path):
    start = rsa_start(n=60, m=3, phi=0.5)
    runs = [run_cp(start, FAST, tmp_path / f"w{k}") for k in range(2)]
    np.testing.assert_array_equal(runs[0].packing.positions, runs[1].packing.positions)
    assert runs[0].packing.attrs["cp_steps"] == runs[1].packing.attrs["cp_steps"]


# ------------------------------------------------------------------ interrupted runs


def _lammps_in(workdir):
    """Live (not zombie) processes whose working directory is ``workdir``."""
    import os
    from pathlib import Path

    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            if Path(os.readlink(proc / "cwd")) == Path(workdir).resolve() and \
                    (proc / "stat").read_text().split(") ")[1][0] != "Z":
                found.append(int(proc.name))
        except OSError:
            pass
    return found


def _interrupted_run(tmp_path, kill_after_step, params, signum=9):
    """Start `fracpack pack cp` in a subprocess, send it ``signum`` once the thermo table
    passes ``kill_after_step``; return the start file, the output path and the workdir."""
    import signal
    import subprocess
    import sys
    import time

    start = tmp_path / "start.h5"
    write_packing(start, rsa_start())
    out, work = tmp_path / "p.h5", tmp_path / "p.lammps"
    argv = [sys.executable, "-m", "fracpack.cli", "pack", "cp", "--from", str(start), "--out",
            str(out), "--no-gsd", "--no-progress",
            "--ke-threshold", str(params.ke_threshold),
            "--restart-every", str(params.restart_every)]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline:
        rows = parse.read_thermo(work / render.THERMO_NAME) if work.exists() else np.zeros((0, 7))
        if len(rows) and rows[-1, 0] >= kill_after_step:
            break
        assert proc.poll() is None, "the run ended before it could be interrupted"
        time.sleep(0.02)
    proc.send_signal(signum)
    proc.wait(timeout=30)
    assert not out.exists()
    return start, out, work


def _no_lammps_left(work, seconds=5.0):
    import time

    deadline = time.time() + seconds
    while _lammps_in(work) and time.time() < deadline:
        time.sleep(0.1)
    return not _lammps_in(work)


RESUMABLE = CPParams(ke_threshold=1e-8, restart_every=5000)


@pytest.mark.lammps
@pytest.mark.parametrize("signum", [9, 15])
def test_killed_run_leaves_no_lammps_and_resumes(tmp_path, caplog, signum):
    rng = np.random.default_rng(signum)
    kill_at = int(rng.integers(20, 100)) * 1000
    start, out, work = _interrupted_run(tmp_path, kill_at, RESUMABLE, signum)
    assert _no_lammps_left(work), "LAMMPS outlived the killed fracpack"
    restarts = restart.restart_files(work)
    assert restarts and restarts[0][0] >= kill_at - RESUMABLE.restart_every
    # the resume takes the newest restart with its checksum (fracpack records them while
    # LAMMPS runs, so under load the newest one or two may have none yet: not a timing test)
    checked = restart.checked_restarts(work)
    assert checked and {s for s, _ in checked} <= {s for s, _ in restarts}
    newest = checked[0][0]
    with caplog.at_level("INFO", logger="fracpack.cp"):
        result = stages.pack_cp(start, out, RESUMABLE)
    assert f"resuming from {work / f'restart.{newest}'} (step {newest})" in caplog.text
    p = read_packing(out)
    assert p.attrs["cp_resumed_from_step"] == newest
    # the step counter and the thermo table run on across the resume: one row every
    # check_every steps from 0 to the last step, none missing or repeated
    steps = result.thermo[:, 0]
    np.testing.assert_array_equal(steps, np.arange(0, p.attrs["cp_steps"] + 1, 1000))
    # and the result passes the checks of an uninterrupted run
    assert abs(p.attrs["cp_P_final"] / RESUMABLE.pressure - 1) < RESUMABLE.pressure_tol * 1.01
    assert brute_overlap(p.positions, p.radii) / p.radii.min() < RESUMABLE.max_overlap
    assert p.phi > 0.85
    # a finished run keeps its result, not its restart files
    assert restart.restart_files(work) == [] and (work / render.FINISHED_NAME).is_file()


@pytest.mark.lammps
def test_corrupt_newest_restart_falls_back_to_the_previous(tmp_path, caplog):
    start, out, work = _interrupted_run(tmp_path, 60000, RESUMABLE)
    (newest, path), (previous, _) = restart.checked_restarts(work)[:2]
    # cut short, as by a kill while LAMMPS writes it
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    assert restart.checked_restarts(work)[0][0] == previous
    with caplog.at_level("INFO", logger="fracpack.cp"):
        stages.pack_cp(start, out, RESUMABLE)
    assert f"(step {previous})" in caplog.text and f"(step {newest})" not in caplog.text
    assert read_packing(out).attrs["cp_resumed_from_step"] == previous


@pytest.mark.lammps
def test_restart_with_a_garbled_body_is_skipped(tmp_path, caplog):
    start, out, work = _interrupted_run(tmp_path, 60000, RESUMABLE)
    (newest, path), (previous, _) = restart.checked_restarts(work)[:2]
    data = bytearray(path.read_bytes())
    data[24:400] = b"\xff" * 376      # complete (magic at both ends) but unreadable
    path.write_bytes(bytes(data))
    # with its checksum made to match (a file LAMMPS itself wrote wrong): LAMMPS fails on it
    path.with_name(path.name + render.CHECKSUM_SUFFIX).write_text(restart.file_sha256(path))
    with caplog.at_level("INFO", logger="fracpack.cp"):
        stages.pack_cp(start, out, RESUMABLE)
    assert "could not read restart." + str(newest) in caplog.text
    assert read_packing(out).attrs["cp_resumed_from_step"] == previous


@pytest.mark.lammps
def test_restarts_of_another_run_are_not_resumed(tmp_path, caplog):
    start, out, work = _interrupted_run(tmp_path, 30000, RESUMABLE)
    assert restart.restart_files(work)
    other = dataclasses.replace(RESUMABLE, pressure=2e-4)
    with caplog.at_level("INFO", logger="fracpack.cp"):
        stages.pack_cp(start, out, other)
    assert "resuming" not in caplog.text
    p = read_packing(out)
    assert p.attrs["cp_resumed_from_step"] == 0 and p.attrs["cp_pressure"] == 2e-4


def test_restart_every_must_divide_into_checks():
    with pytest.raises(ConfigError, match="cp.restart_every = 1500 must be 0 or a multiple"):
        CPParams(restart_every=1500)


@pytest.mark.lammps
def test_two_mpi_ranks_give_a_valid_packing(tmp_path):
    start = rsa_start()
    result = run_cp(start, dataclasses.replace(FAST, ranks=2), tmp_path / "w")
    p = result.packing
    assert "mpiexec" in process.lammps_command(dataclasses.replace(FAST, ranks=2))[0][0]
    assert "2 by 1 by 1 MPI processor grid" in (tmp_path / "w" / render.LOG_NAME).read_text()
    assert abs(p.attrs["cp_P_final"] / FAST.pressure - 1) < 0.01
    assert brute_overlap(p.positions, p.radii) / p.radii.min() < FAST.max_overlap
    assert p.N == start.N and p.phi > 0.85


# ------------------------------------------------------------------ failures in words


@pytest.mark.lammps
def test_barostat_blow_up_is_explained(tmp_path):
    with pytest.raises(CPError, match=r"barostat diverged after step 0.*raise cp.pdamp"):
        run_cp(rsa_start(n=60, m=3, phi=0.3), CPParams(pdamp=1e-5), tmp_path / "w")


def test_repeated_and_missing_ids_are_counted(tmp_path):
    r = np.ones(3)
    xy = np.array([[1.0, 1.0], [3.0, 1.0], [5.0, 5.0]])
    _fake_dump(tmp_path / "d", r, np.pi * r**2, xy, ids=np.array([1, 1, 3]))
    with pytest.raises(CPError, match="3 disk rows for 3 disks: 1 ids missing "
                                         r"\(lost atoms\), 1 repeated, 0 outside"):
        checks.read_final_state(tmp_path / "d", r, CPParams(), tmp_path / "log.lammps")


def test_cut_short_dump_is_an_error_not_a_traceback(tmp_path):
    r = np.ones(3)
    xy = np.array([[1.0, 1.0], [3.0, 1.0], [5.0, 5.0]])
    _fake_dump(tmp_path / "d", r, np.pi * r**2, xy)
    text = (tmp_path / "d").read_text()
    for cut in (len(text) - 12, text.index("ITEM: ATOMS"), 20):
        (tmp_path / "d").write_text(text[:cut])
        with pytest.raises(CPError, match="final dump .* is incomplete"):
            checks.read_final_state(tmp_path / "d", r, CPParams(), tmp_path / "log.lammps")


@pytest.mark.parametrize("env, launcher, message", [
    ("/nonexistent/lmp", "", "FRACPACK_LMP = '/nonexistent/lmp'.*not an executable"),
    ("'unbalanced", "", "FRACPACK_LMP = .*cannot be split"),
    (None, "mpiexec -n '2", "cp.launcher = .*cannot be split"),
    (None, "no-such-launcher -n 2", "cp.launcher = .*'no-such-launcher' is not an executable"),
    ("NOEXEC", "", "not an executable"),
])
def test_bad_lammps_command_refused_before_the_workdir(tmp_path, monkeypatch, env, launcher,
                                                        message):
    if env == "NOEXEC":
        env = str(tmp_path / "lmp")
        (tmp_path / "lmp").write_text("#!/bin/sh\n")     # not executable
    if env is None:
        monkeypatch.delenv("FRACPACK_LMP", raising=False)
    else:
        monkeypatch.setenv("FRACPACK_LMP", env)
    with pytest.raises(ConfigError, match=message):
        run_cp(rsa_start(n=60, m=3, phi=0.3), CPParams(launcher=launcher), tmp_path / "w")
    assert not (tmp_path / "w").exists()


@pytest.mark.lammps
@pytest.mark.parametrize("signum", [9, 15])
def test_killed_fracpack_leaves_no_lammps_in_a_long_run(tmp_path, signum):
    # a threshold no run reaches: LAMMPS would go on for minutes if it outlived fracpack
    endless = CPParams(ke_threshold=1e-30, restart_every=5000)
    _, _, work = _interrupted_run(tmp_path, 20000, endless, signum)
    assert _no_lammps_left(work, seconds=3.0), "LAMMPS outlived the killed fracpack"


def test_read_thermo_leaves_out_the_line_a_killed_run_was_writing(tmp_path):
    row = "1000 0.5 1e-9 0.91 1.0 2.0 3.0\n"
    path = tmp_path / "thermo.txt"
    path.write_text("# title\nstep ke press phi lx ly vol\n" + row * 2 + "2000 0.4 9.14652122215e-")
    assert parse.read_thermo(path).shape == (2, 7)
    path.write_text("# title\n" + row * 2)
    assert parse.read_thermo(path).tolist() == [[float(v) for v in row.split()]] * 2
