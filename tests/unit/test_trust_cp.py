"""Trust, second round (issue 27), the CP run and packing files: no work directory, process
or file makes fracpack destroy data or accept a wrong result."""

import dataclasses
import logging
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from test_cp import rsa_start
from test_output_paths import refused, sha

from fracpack import stages
from fracpack.cli import main
from fracpack.cp import render, restart, workdir
from fracpack.errors import CPError, InvalidFile, UnsafeOutput
from fracpack.io import layouts
from fracpack.packing import SOFT_BOUND_LIMITS
from fracpack.settings import CPParams

FAST = CPParams(ke_threshold=1e-8, restart_every=1000)


def raw_packing(path, positions, radii, **attrs):
    """A packing file written without fracpack's checks (the writer would refuse it)."""
    with h5py.File(path, "w") as f:
        f.create_dataset("positions", data=np.asarray(positions, float))
        f.create_dataset("radii", data=np.asarray(radii, float))
        for k, v in {"bc": "periodic", "protocol": "cp", **attrs}.items():
            f.attrs[k] = v
    return path


# ---------------------------------------------------------------- 8: a file's own tolerance


@pytest.mark.parametrize("recorded", [
    {"cp_max_overlap": np.nan}, {"cp_max_overlap": 1e9}, {"cp_max_overlap": np.inf},
    {"cp_max_overlap": 0.05, "cp_max_overlap_load": np.nan, "cp_pressure": np.nan},
])
def test_a_file_does_not_set_its_own_overlap_tolerance(tmp_path, recorded):
    # a = 1e-4 (a small disk far away) and two disks of 0.02 = 200 a overlapping by
    # 0.0199 = 199 a: beyond the loosest bound any CP run can have, max(1 a, 0.5 * 200 a)
    positions = [[0.3, 0.5], [0.3 + 0.04 - 0.0199, 0.5], [0.8, 0.8]]
    path = raw_packing(tmp_path / "p.h5", positions, [0.02, 0.02, 1e-4], **recorded)
    # (1 a without a recorded load: the files from before the relative bound)
    with pytest.raises(InvalidFile, match=r"overlap by 199 a .* tolerance is (1|100) a "):
        layouts.read_packing(path)


def test_a_recorded_tolerance_still_tightens(tmp_path):
    # two equal disks of 1 a overlapping by 0.03 a: within fracpack's limit, beyond 0.01 a
    positions = [[0.3, 0.5], [0.3 + 0.02 - 0.0003, 0.5]]
    path = raw_packing(tmp_path / "p.h5", positions, [0.01, 0.01], cp_max_overlap=0.01)
    with pytest.raises(InvalidFile, match="tolerance is 0.01 a"):
        layouts.read_packing(path)
    layouts.read_packing(raw_packing(tmp_path / "q.h5", positions, [0.01, 0.01],
                                     cp_max_overlap=0.05))


def test_the_soft_bound_limits_are_the_settings_limits():
    fields = {f.name: f.metadata for f in CPParams.__dataclass_fields__.values()}
    for key, limit in SOFT_BOUND_LIMITS.items():
        assert fields[key[len("cp_"):]]["high"] == limit, key


# ---------------------------------------------------------------- a fake LAMMPS

#: a stand-in for LAMMPS (``FRACPACK_LMP``), run in the work directory; FAKE_LMP picks what
#: it does, FAKE_LOG (a path outside the work directory) gets its pid, its parent's, and
#: the restart file it was asked to resume from
FAKE = r'''
import math, os, sys, time
mode = os.environ.get("FAKE_LMP", "fail")
note = open(os.environ["FAKE_LOG"], "a")
note.write(f"pid {os.getpid()} {os.getppid()}\n")
note.flush()
text = open("in.lammps").read()
resume = next((l.split()[1] for l in text.splitlines() if l.startswith("read_restart")), None)
MAGIC = b"LammpS RestartT"


def fail():
    open("log.lammps", "a").write("ERROR: the fake LAMMPS stops here\n")
    sys.exit(1)


if resume:
    note.write(f"resumed {resume}\n")
    fail()
if mode == "sleep":
    time.sleep(120)
    fail()
if mode == "restarts":
    # three restart files and the thermo rows before them, then a crash
    rows = "".join(f"{s} 0.66 1e-6 1e-3 1e-3 10 300\n" for s in range(0, 3001, 1000))
    open("thermo.txt", "w").write("# step phi P KE KE_contact n_contact L\n" + rows)
    for step in (1000, 2000, 3000):
        open(f"restart.{step}", "wb").write(MAGIC + os.urandom(2000) + MAGIC + b"\0")
    time.sleep(1.5)      # fracpack records their checksums meanwhile
    fail()
if mode == "start-state":
    # a converged-looking last row and, as the final state, the uncompressed start
    lines = open("start.data").read().splitlines()
    box = float(next(l for l in lines if l.endswith("xlo xhi")).split()[1])
    atoms = [l.split() for l in lines[lines.index("Atoms # sphere") + 2:] if l.strip()]
    area = sum(math.pi * (float(a[2]) / 2) ** 2 for a in atoms)
    phi = area / box**2
    open("thermo.txt", "w").write(
        "# step phi P KE KE_contact n_contact L\n"
        f"0 {phi:.12g} 0 0 0 0 {box:.15g}\n"
        f"1000 {phi:.12g} 0.0001 1e-12 1e-12 {len(atoms)} {box:.15g}\n")
    rows = "".join(f"{a[0]} {float(a[2]) / 2!r} {math.pi * (float(a[2]) / 2) ** 2!r} {a[4]} "
                   f"{a[5]} 0 0\n" for a in atoms)
    open("final.dump", "w").write(
        f"ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ATOMS\n{len(atoms)}\n"
        f"ITEM: BOX BOUNDS pp pp pp\n0 {box!r}\n0 {box!r}\n-1 1\n"
        "ITEM: ATOMS id radius mass x y vx vy\n" + rows)
    sys.exit(0)
fail()
'''


@pytest.fixture
def fake_lammps(tmp_path, monkeypatch):
    """Point FRACPACK_LMP at the fake; returns (set its mode, read its notes)."""
    exe = tmp_path / "fake-lammps"
    exe.write_text(f"#!{sys.executable}\n" + FAKE)
    exe.chmod(0o755)
    notes = tmp_path / "fake.notes"
    monkeypatch.setenv("FRACPACK_LMP", str(exe))
    monkeypatch.setenv("FAKE_LOG", str(notes))

    def mode(name):
        monkeypatch.setenv("FAKE_LMP", name)

    def read():
        return notes.read_text() if notes.exists() else ""
    mode.notes = read
    mode.exe = exe
    return mode


@pytest.fixture
def start_file(tmp_path):
    path = tmp_path / "start.h5"
    layouts.write_packing(path, rsa_start(n=60, m=3, phi=0.5))
    return path


def tree(root) -> dict:
    """Every file under ``root``: its content's hash (symbolic links: their target)."""
    return {str(p.relative_to(root)): (os.readlink(p) if p.is_symlink() else sha(p))
            for p in sorted(root.rglob("*")) if p.is_symlink() or p.is_file()}


# ---------------------------------------------------------------- 2: the work directory


def test_a_workdir_fracpack_did_not_make_is_refused_and_kept(tmp_path, start_file, fake_lammps,
                                                            capsys):
    fake_lammps("fail")
    here = tmp_path / "here"
    here.mkdir()
    layouts.write_packing(here / "restart.h5", rsa_start(n=60, m=3, phi=0.5))
    for name in ("restart.notes", "log.lammps", "start.data", "in.lammps", "thermo.txt"):
        (here / name).write_text(f"the user's {name}\n")
    before = tree(here)
    # `--workdir .` where the start is: the input inside the work directory
    err = refused(["pack", "cp", "--from", here / "restart.h5", "--out", tmp_path / "p.h5",
                   "--workdir", here, "--no-progress"], capsys)
    assert f"--workdir {here} holds --from {here / 'restart.h5'}" in err
    # the same directory with the start elsewhere: not fracpack's
    err = refused(["pack", "cp", "--from", start_file, "--out", tmp_path / "p.h5",
                   "--workdir", here, "--no-progress"], capsys)
    assert f"--workdir {here} holds 6 files that fracpack did not put there" in err
    assert tree(here) == before and fake_lammps.notes() == ""


def test_symlinked_run_files_and_log_never_overwrite_their_targets(tmp_path, start_file,
                                                                  fake_lammps):
    fake_lammps("fail")
    work = tmp_path / "run"
    argv = ["pack", "cp", "--from", start_file, "--out", tmp_path / "p.h5", "--workdir", work,
            "--no-progress", "--no-gsd"]
    assert main([str(a) for a in argv]) == 1         # the fake fails: a work directory of ours
    victims = {}
    for name in (render.INPUT_NAME, render.LOG_NAME, render.THERMO_NAME, render.DATA_NAME):
        victims[name] = tmp_path / f"victim-{name}"
        victims[name].write_text("unrelated\n")
        (work / name).unlink(missing_ok=True)
        (work / name).symlink_to(victims[name])
    (tmp_path / "log-victim").write_text("unrelated\n")
    (tmp_path / "link.log").symlink_to(tmp_path / "log-victim")
    assert main([str(a) for a in argv + ["--log", tmp_path / "link.log"]]) == 1
    for name, victim in victims.items():
        assert victim.read_text() == "unrelated\n", name
        assert not (work / name).is_symlink()
    assert (tmp_path / "log-victim").read_text() == "unrelated\n"
    assert "the fake LAMMPS stops here" in (tmp_path / "link.log").read_text()


def test_only_run_files_are_removed_from_a_workdir(tmp_path, start_file, fake_lammps):
    fake_lammps("fail")
    work = tmp_path / "run"
    with pytest.raises(CPError):
        stages.pack_cp(start_file, tmp_path / "p.h5", FAST, workdir=work)
    # files that only look like fracpack's, put into its directory later
    for name in ("restart.h5", "restart.notes", "restart.1000.bak", "thermo.txt.orig"):
        (work / name).write_text("keep\n")
    with pytest.raises(CPError):
        stages.pack_cp(start_file, tmp_path / "p.h5", dataclasses.replace(FAST, pressure=2e-4),
                       workdir=work)
    for name in ("restart.h5", "restart.notes", "restart.1000.bak", "thermo.txt.orig"):
        assert (work / name).read_text() == "keep\n"


# ---------------------------------------------------------------- 3: workdir against outputs


@pytest.mark.parametrize("argv, what", [
    (["--out", "{d}/g/foo.lammps"], "is --out {d}/g/foo.lammps"),              # the default
    (["--out", "{d}/p.h5", "--workdir", "{d}/p.h5"], "is --out {d}/p.h5"),
    (["--out", "{d}/baz.h5", "--workdir", "{d}/baz.gsd"], "is --gsd"),
    (["--out", "{d}/w/p.h5", "--workdir", "{d}/w"], "holds --out {d}/w/p.h5"),
    (["--out", "{d}/p.h5", "--workdir", "{d}/start.h5/w"], "lies under --from"),
])
def test_a_workdir_colliding_with_a_file_is_refused_before_any_work(tmp_path, start_file,
                                                                   fake_lammps, capsys, argv,
                                                                   what):
    fake_lammps("fail")
    (tmp_path / "g").mkdir()
    before = tree(tmp_path)
    err = refused(["pack", "cp", "--from", start_file, "--no-progress",
                   *[a.format(d=tmp_path) for a in argv]], capsys)
    assert what.format(d=tmp_path) in err and "must be apart" in err
    assert fake_lammps.notes() == "" and tree(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["g", "start.h5", "fake-lammps"])


def test_log_inside_the_workdir_is_refused(tmp_path, start_file, fake_lammps, capsys):
    fake_lammps("fail")
    err = refused(["pack", "cp", "--from", start_file, "--out", tmp_path / "p.h5", "--workdir",
                   tmp_path / "w", "--log", tmp_path / "w/log.lammps", "--no-progress"], capsys)
    assert f"holds --log {tmp_path / 'w/log.lammps'}" in err and fake_lammps.notes() == ""


# ---------------------------------------------------------------- 4: a wrong result


def test_a_final_state_that_fails_fracpacks_own_check_is_not_accepted(tmp_path, start_file,
                                                                     fake_lammps):
    fake_lammps("start-state")
    out = tmp_path / "p.h5"
    with pytest.raises(CPError, match=r"fracpack's own check of the final state disagrees: "
                                      r"P/p_a = 0 from its contacts"):
        stages.pack_cp(start_file, out, FAST)
    assert not out.exists() and not out.with_suffix(".gsd").exists()


# ---------------------------------------------------------------- 5, 7, 26: processes


def test_a_workdir_in_use_is_refused_naming_its_run(tmp_path, start_file, fake_lammps):
    fake_lammps("fail")
    work = tmp_path / "p.lammps"
    with workdir.claimed(work):          # a live run holds it (here: this process)
        with pytest.raises(UnsafeOutput, match=rf"--workdir {work} is in use by another CP "
                                               rf"run \(pid {os.getpid()}: "):
            stages.pack_cp(start_file, tmp_path / "p.h5", FAST)
    assert fake_lammps.notes() == ""
    with pytest.raises(CPError):         # released: the next run goes on
        stages.pack_cp(start_file, tmp_path / "p.h5", FAST)


def _pids(notes_text) -> tuple[int, int]:
    """(fake LAMMPS pid, its parent's) from the fake's notes."""
    _, pid, parent = next(l for l in notes_text.splitlines() if l.startswith("pid")).split()
    return int(pid), int(parent)


def _alive(pid) -> bool:
    try:
        state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in "ZX"


def _wait_gone(pids, seconds=10.0) -> bool:
    deadline = time.time() + seconds
    while any(_alive(p) for p in pids) and time.time() < deadline:
        time.sleep(0.05)
    return not any(_alive(p) for p in pids)


def _cp_argv(start_file, tmp_path, *extra):
    return [sys.executable, "-m", "fracpack.cli", "pack", "cp", "--from", str(start_file),
            "--out", str(tmp_path / "p.h5"), "--no-gsd", "--no-progress", *map(str, extra)]


def _wait_for_fake(fake_lammps, proc, seconds=60.0):
    deadline = time.time() + seconds
    while "pid" not in fake_lammps.notes():
        assert proc.poll() is None and time.time() < deadline, "the fake LAMMPS did not start"
        time.sleep(0.05)
    return _pids(fake_lammps.notes())


def test_a_launcher_that_does_not_exec_dies_with_fracpack(tmp_path, start_file, fake_lammps,
                                                          monkeypatch):
    fake_lammps("sleep")
    wrapper = tmp_path / "wrapper"
    wrapper.write_text(f'#!/bin/sh\n"{fake_lammps.exe}" "$@"\necho wrapper done\n')   # no exec
    wrapper.chmod(0o755)
    monkeypatch.setenv("FRACPACK_LMP", str(wrapper))
    proc = subprocess.Popen(_cp_argv(start_file, tmp_path), stderr=subprocess.DEVNULL)
    try:
        lammps, shell = _wait_for_fake(fake_lammps, proc)
        assert shell != proc.pid             # a grandchild of fracpack
        proc.kill()
        proc.wait()
        assert _wait_gone([lammps, shell]), "the launched LAMMPS outlived fracpack"
    finally:
        for pid in _pids(fake_lammps.notes()) if "pid" in fake_lammps.notes() else ():
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def test_a_cp_job_dies_with_the_workflow_that_started_it(tmp_path, start_file, fake_lammps):
    fake_lammps("sleep")
    # a workflow's job: a shell in a process group of its own, fracpack under it (as
    # Snakemake runs `bash -c "set -euo pipefail; fracpack pack cp ..."`), then the
    # workflow killed with -9 and not its job
    job = " ".join(map(str, _cp_argv(start_file, tmp_path))) + "; echo the job went on"
    workflow = subprocess.Popen(["bash", "-c", job], start_new_session=True,
                                stderr=subprocess.PIPE, text=True,
                                preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_DFL))
    try:
        lammps, fracpack = _wait_for_fake(fake_lammps, workflow)
        workflow.kill()
        workflow.wait()
        assert _wait_gone([fracpack, lammps]), "the CP job outlived its workflow"
    finally:
        for pid in _pids(fake_lammps.notes()):
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def test_nohup_detaches_a_run_from_its_workflow(monkeypatch):
    from fracpack.cp import process

    monkeypatch.setattr(process, "_stat_fields", lambda pid: ["S", "1", str(os.getpgid(0))]
                        + ["0"] * 17)
    assert process.workflow_processes()          # the parent, in this process group
    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        assert process.workflow_processes() == []
    finally:
        signal.signal(signal.SIGHUP, old)


def test_ctrl_c_ends_a_cp_job_like_sigterm(tmp_path, start_file, fake_lammps):
    fake_lammps("sleep")
    log = tmp_path / "job.log"
    proc = subprocess.Popen(_cp_argv(start_file, tmp_path, "--log", log),
                            stderr=subprocess.PIPE, text=True)
    lammps, _ = _wait_for_fake(fake_lammps, proc)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    sentence = "CP interrupted by SIGINT; LAMMPS stopped. Run the same command again to resume"
    assert sentence in err and sentence in log.read_text()
    assert _wait_gone([lammps])


# ---------------------------------------------------------------- 15: a read-only or full place


def _read_only_mount_works(where) -> bool:
    """Whether this process may mount a read-only tmpfs in a mount namespace of its own
    (root, or CAP_SYS_ADMIN): read-only permissions alone do not stop root."""
    probe = subprocess.run(["unshare", "-m", "mount", "-t", "tmpfs", "-o", "ro", "tmpfs",
                            str(where)], capture_output=True)
    return probe.returncode == 0


@pytest.mark.parametrize("inside", ["", "sub/run"])
def test_a_read_only_workdir_is_a_sentence_and_writes_nothing(tmp_path, start_file,
                                                             fake_lammps, inside):
    """`--workdir D` with D read-only (an empty read-only mount, or a directory to be made
    in one) was a traceback; a read-only file system stops root too, unlike permissions."""
    fake_lammps("fail")
    ro = tmp_path / "ro"
    ro.mkdir()
    if shutil.which("unshare") is None or not _read_only_mount_works(ro):
        pytest.skip("needs `unshare -m` and a tmpfs mount (root or CAP_SYS_ADMIN)")
    work, out = ro / inside if inside else ro, tmp_path / "out" / "p.h5"
    argv = [sys.executable, "-m", "fracpack.cli", "pack", "cp", "--from", str(start_file),
            "--out", str(out), "--workdir", str(work), "--no-progress"]
    proc = subprocess.run(["unshare", "-m", "sh", "-c",
                           'mount -t tmpfs -o ro tmpfs "$0" && exec "$@"', str(ro), *argv],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith(f"fracpack: error: --workdir {work}"), last
    assert "Read-only file system" in last and "give " in last
    assert fake_lammps.notes() == "" and not out.parent.exists()


def test_a_run_file_the_disk_refuses_is_a_sentence_and_not_half_written(tmp_path, start_file,
                                                                       fake_lammps):
    """A full disk under the CP stage (here a file-size limit, EFBIG: no root or tmpfs
    needed) was `[Errno 27] File too large` naming no file, and left the LAMMPS data file
    cut at the limit."""
    from test_trust_config import FILE_SIZE_LIMIT

    fake_lammps("fail")
    out = tmp_path / "p.h5"
    work = tmp_path / "p.lammps"
    limit = FILE_SIZE_LIMIT.replace("(20000, 20000)", "(2000, 2000)")   # under the data file
    proc = subprocess.run([sys.executable, "-c", limit, "pack", "cp", "--from", str(start_file),
                           "--out", str(out), "--no-progress"], capture_output=True, text=True)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr[-2000:]
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith(f"fracpack: error: cannot write {work / render.DATA_NAME}"), last
    assert "File too large" in last
    assert fake_lammps.notes() == "" and not out.exists()
    assert not [p.name for p in work.iterdir() if p.name.startswith(render.DATA_NAME)]


# ---------------------------------------------------------------- 14: damaged run files


@pytest.fixture
def crashed_run(tmp_path, start_file, fake_lammps):
    """A run that crashed after three restart files (fake LAMMPS): its work directory."""
    fake_lammps("restarts")
    with pytest.raises(CPError, match="the fake LAMMPS stops here"):
        stages.pack_cp(start_file, tmp_path / "p.h5", FAST)
    work = tmp_path / "p.lammps"
    assert [s for s, _ in restart.restart_files(work)][:2] == [3000, 2000]
    return work


def _rerun(start_file, tmp_path, caplog) -> str:
    """Run the same command again (the fake fails again); the log."""
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="fracpack.cp"):
        with pytest.raises(CPError, match="the fake LAMMPS stops here"):
            stages.pack_cp(start_file, tmp_path / "p.h5", FAST)
    return caplog.text


def test_a_thermo_table_cut_in_a_line_resumes(crashed_run, tmp_path, start_file, fake_lammps,
                                              caplog):
    with open(crashed_run / render.THERMO_NAME, "a") as f:
        f.write("17")                                    # a kill in the middle of a row
    text = _rerun(start_file, tmp_path, caplog)
    assert "resuming from" in text and "restart.3000" in fake_lammps.notes()
    assert "17" not in (crashed_run / render.THERMO_NAME).read_text().splitlines()


@pytest.mark.parametrize("damage", [b"garbage line\n", b"\xff\xfe\x00\x81 random\n",
                                    b"4000 0.66 1e-6 1e-3\n"])
def test_a_damaged_thermo_table_is_set_aside(crashed_run, tmp_path, start_file, fake_lammps,
                                             caplog, damage):
    table = crashed_run / render.THERMO_NAME
    data = table.read_bytes()
    table.write_bytes(data[:60] + damage + data[60:])
    text = _rerun(start_file, tmp_path, caplog)
    assert "the thermo table is damaged" in text and "starts again from step 0" in text
    assert (crashed_run / (render.THERMO_NAME + ".unreadable")).read_bytes().count(damage) == 1
    assert "resumed" not in fake_lammps.notes()


def test_a_damaged_fingerprint_is_set_aside(crashed_run, tmp_path, start_file, fake_lammps,
                                            caplog):
    (crashed_run / render.FINGERPRINT_NAME).write_bytes(os.urandom(64))
    text = _rerun(start_file, tmp_path, caplog)
    assert "run.sha256 is damaged (not a SHA-256); set aside" in text
    assert "resumed" not in fake_lammps.notes()


def test_a_restart_file_with_flipped_bytes_is_not_resumed(crashed_run, tmp_path, start_file,
                                                          fake_lammps, caplog):
    assert [s for s, _ in restart.checked_restarts(crashed_run)] == [3000, 2000]
    path = crashed_run / "restart.3000"
    data = bytearray(path.read_bytes())
    data[500] ^= 0xFF
    data[1500] ^= 0x01                                   # two bytes; the magic ends intact
    path.write_bytes(bytes(data))
    text = _rerun(start_file, tmp_path, caplog)
    assert "restart.3000 differs from its checksum (damaged); set aside" in text
    assert "resumed restart.2000" in fake_lammps.notes()
    assert "resumed restart.3000" not in fake_lammps.notes()


# ---------------------------------------------------------------- 18: a finished CP job


@pytest.mark.lammps
def test_a_finished_run_is_taken_again_when_its_outputs_are_lost(tmp_path, monkeypatch):
    from fracpack.cp import run

    start = tmp_path / "start.h5"
    layouts.write_packing(start, rsa_start(n=120, m=3, phi=0.6))
    out, gsd = tmp_path / "p.h5", tmp_path / "p.gsd"
    stages.pack_cp(start, out, FAST, gsd=gsd)
    first = (sha(out), sha(gsd))
    # Snakemake removes the outputs of a job it was running when it was interrupted
    out.unlink()
    gsd.unlink()

    def no_lammps(*args, **kwargs):
        raise AssertionError("LAMMPS ran again for a finished run")
    monkeypatch.setattr(run, "run_lammps", no_lammps)
    stages.pack_cp(start, out, FAST, gsd=gsd)
    assert (sha(out), sha(gsd)) == first
    # a changed setting is another run: LAMMPS runs
    with pytest.raises(AssertionError, match="LAMMPS ran again"):
        stages.pack_cp(start, out, dataclasses.replace(FAST, pressure=2e-4), gsd=gsd)
