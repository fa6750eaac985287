"""No command destroys data through its output paths (issue 17): collisions, devices,
directories, outputs written as a set, leftover temporary files, the results directory."""

import hashlib
import os
import signal
import stat
import subprocess
import sys

import numpy as np
import pytest

from fracpack import stages
from fracpack.cli import main
from fracpack.errors import ConfigError, UnsafeOutput
from fracpack.io import atomic
from fracpack.io.atomic import check_outputs
from fracpack.scene import read_scene
from fracpack.settings import DTSettings

DT = ["pack", "dt", "--D", "1.5", "--N", "300", "--m", "1", "--bc", "zero", "--phi", "0.7",
      "--seed", "3", "--no-progress"]


def sha(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def refused(argv, capsys) -> str:
    """Run the CLI, assert it exits 2 (a refusal, not a traceback); its message."""
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    assert exc.value.code == 2
    return capsys.readouterr().err


@pytest.fixture(scope="module")
def packings(tmp_path_factory):
    """A zero-BC and a periodic packing file."""
    d = tmp_path_factory.mktemp("inputs")
    for bc in ("zero", "periodic"):
        stages.pack_dt(DTSettings(D=1.5, N=300, m=1, bc=bc, phi=0.7, seed=1), d / f"{bc}.h5",
                       gsd=None)
    return d


@pytest.fixture
def zero(packings, tmp_path):
    """A fresh copy of the zero-BC packing (the test may try to destroy it)."""
    p = tmp_path / "z.h5"
    p.write_bytes((packings / "zero.h5").read_bytes())
    return p


@pytest.mark.parametrize("argv, option", [
    (["trim", "{p}", "--trim", "0.8", "--out", "{p}"], "--out"),
    (["trim", "{p}", "--trim", "0.8", "--out", "{d}/t.h5", "--gsd", "{p}"], "--gsd"),
    (["structure", "{p}", "--out", "{p}"], "--out"),
    (["pores", "{p}", "--pixels", "64", "--out", "{p}"], "--out"),
    (["plot", "packing", "{p}", "--out", "{d}/a.png", "--out", "{p}"], "--out"),
])
def test_an_output_that_is_the_input_is_refused_and_the_input_kept(zero, capsys, argv, option):
    before = sha(zero)
    err = refused([a.format(p=zero, d=zero.parent) for a in argv], capsys)
    assert option in err and str(zero) in err and "same file as the input" in err
    assert sha(zero) == before
    assert sorted(f.name for f in zero.parent.iterdir()) == ["z.h5"]


def test_a_hard_link_or_symbolic_link_to_the_input_is_the_input(zero, capsys):
    before = sha(zero)
    os.link(zero, zero.parent / "hard.h5")
    os.symlink(zero, zero.parent / "soft.h5")
    for name in ("hard.h5", "soft.h5"):
        err = refused(["structure", zero, "--out", zero.parent / name], capsys)
        assert f"--out {zero.parent / name}" in err and "same file as the input" in err
    assert sha(zero) == before


def test_pack_cp_out_equal_to_its_start_is_refused_before_lammps(packings, tmp_path, capsys,
                                                               monkeypatch):
    start = tmp_path / "start.h5"
    start.write_bytes((packings / "periodic.h5").read_bytes())
    marker = tmp_path / "lammps-ran"
    fake = tmp_path / "lmp"
    fake.write_text(f"#!/bin/sh\ntouch {marker}\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("FRACPACK_LMP", str(fake))
    before = sha(start)
    err = refused(["pack", "cp", "--from", start, "--out", start, "--no-progress"], capsys)
    assert f"--out {start}" in err and "the input --from" in err
    assert sha(start) == before and not marker.exists()
    assert not (tmp_path / "start.lammps").exists()


@pytest.mark.parametrize("outs", [["--out", "{d}/p.gsd"],                      # default GSD
                                  ["--out", "{d}/p.h5", "--gsd", "{d}/p.h5"]])
def test_the_gsd_copy_and_the_packing_must_be_two_files(tmp_path, capsys, outs):
    err = refused(DT + [a.format(d=tmp_path) for a in outs], capsys)
    assert "--gsd" in err and "same file as the output --out" in err
    assert list(tmp_path.iterdir()) == []


def test_trim_gsd_onto_its_input_is_refused(zero, capsys):
    before = sha(zero)
    err = refused(["trim", zero, "--trim", "0.8", "--out", zero.parent / "t.h5", "--gsd", zero],
                  capsys)
    assert "--gsd" in err and str(zero) in err
    assert sha(zero) == before


def test_a_directory_a_pipe_or_an_empty_path_is_refused_before_any_work(tmp_path, capsys):
    (tmp_path / "dir.h5").mkdir()
    os.mkfifo(tmp_path / "pipe.h5")
    for out, what in ((tmp_path / "dir.h5", f"--out {tmp_path / 'dir.h5'} is a directory"),
                      (tmp_path / "pipe.h5", f"--out {tmp_path / 'pipe.h5'} is a named pipe"),
                      ("", "--out: an empty path")):
        err = refused(DT + ["--out", out, "--no-gsd"], capsys)
        assert what in err
        assert "placed" not in err          # no packing was made
    assert stat.S_ISFIFO(os.stat(tmp_path / "pipe.h5").st_mode)
    # a file where a directory of the path must be
    (tmp_path / "file").write_text("x")
    err = refused(DT + ["--out", tmp_path / "file/p.h5", "--no-gsd"], capsys)
    assert "not a directory" in err and (tmp_path / "file").read_text() == "x"


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root")
def test_a_device_is_never_replaced(tmp_path, capsys):
    null = tmp_path / "null"
    os.mknod(null, stat.S_IFCHR | 0o666, os.makedev(1, 3))       # the device of /dev/null
    for argv in (DT + ["--out", null], DT + ["--out", tmp_path / "p.h5", "--gsd", null],
                 DT + ["--out", "/dev/null"]):
        err = refused(argv, capsys)
        assert "a character device" in err
    assert stat.S_ISCHR(os.stat(null).st_mode) and stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert not os.path.exists("/dev/null.gsd") and sorted(os.listdir(tmp_path)) == ["null"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any directory")
def test_an_unwritable_directory_is_refused_before_any_work(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        err = refused(DT + ["--out", ro / "p.h5"], capsys)
        assert "not writable" in err and "placed" not in err
    finally:
        ro.chmod(0o755)


def test_figure_and_table_outputs_must_differ(zero, tmp_path, capsys):
    err = refused(["plot", "packing", zero, "--out", tmp_path / "a.png", "--out",
                   tmp_path / "a.png"], capsys)
    assert "same file as the output --out" in err


def test_a_gsd_that_cannot_be_written_leaves_neither_file(tmp_path, monkeypatch, capsys):
    import gsd.hoomd

    def broken(*args, **kwargs):
        raise OSError("no space left on device")

    monkeypatch.setattr(gsd.hoomd, "open", broken)
    with pytest.raises(SystemExit) as exc:          # a sentence and exit 1, no traceback
        main(DT + ["--out", str(tmp_path / "p.h5")])
    assert exc.value.code == 1 and "no space left on device" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []            # no .h5, no temporary files


def test_a_rewrite_that_fails_keeps_the_old_pair(tmp_path, monkeypatch):
    out = tmp_path / "p.h5"
    assert main(DT + ["--out", str(out)]) == 0
    before = sha(out), sha(tmp_path / "p.gsd")
    import gsd.hoomd

    monkeypatch.setattr(gsd.hoomd, "open", lambda *a, **k: (_ for _ in ()).throw(OSError("io")))
    with pytest.raises(SystemExit):
        main(_seed(DT, "4") + ["--out", str(out)])
    assert (sha(out), sha(tmp_path / "p.gsd")) == before
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.gsd", "p.h5"]


def _seed(argv, seed):
    argv = list(argv)
    argv[argv.index("--seed") + 1] = seed
    return argv


def _dead_pid() -> int:
    """The PID of a process that has ended."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_leftover_temporary_files_are_removed_by_the_next_write(tmp_path):
    host, dead = atomic._host(), _dead_pid()
    leftovers = [f".p.h5.{dead}@{host}.k3j_9x2a.h5", f".p.gsd.{dead}@{host}.0abc1234.gsd",
                 f".p.h5.{dead}@{host}.zzzzzzzz.tmp"]
    # not temporaries of p, or those of a live process (this one)
    kept = [".p.h5.notmine", f"p.h5.{dead}@{host}.abcdefgh.h5", f".q.h5.{dead}@{host}.abcdefgh.h5",
            f".p.h5.{os.getpid()}@{host}.abcdefgh.h5"]
    for name in leftovers + kept:
        (tmp_path / name).write_text("partial")
    assert main(DT + ["--out", str(tmp_path / "p.h5")]) == 0
    assert sorted(f.name for f in tmp_path.iterdir()) == sorted(["p.gsd", "p.h5"] + kept)


KILLED_WRITE = """
import os, signal, sys
import gsd.hoomd
from fracpack.cli import main

real = gsd.hoomd.open
def open_and_die(name, mode="r"):
    f = real(name=name, mode=mode)
    os.kill(os.getpid(), signal.SIGKILL)      # killed in the middle of the GSD write
gsd.hoomd.open = open_and_die
main(sys.argv[1:])
"""


def test_a_write_killed_midway_leaves_no_output_and_its_temporaries_go_next_time(tmp_path):
    out = tmp_path / "p.h5"
    proc = subprocess.run([sys.executable, "-c", KILLED_WRITE] + DT + ["--out", str(out)],
                          capture_output=True, env=dict(os.environ))
    assert proc.returncode == -signal.SIGKILL
    left = sorted(f.name for f in tmp_path.iterdir())
    assert "p.h5" not in left and "p.gsd" not in left and left      # only temporaries
    assert main(DT + ["--out", str(out)]) == 0
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.gsd", "p.h5"]


SLOW_WRITE = """
import sys
from fracpack.io.atomic import output_set
with output_set([sys.argv[1]]) as (tmp,):
    open(tmp, "w").write("first scene")
    print("writing", flush=True)
    sys.stdin.readline()                # the other scene writes the same output meanwhile
"""


def test_a_live_write_keeps_its_temporary_when_another_writes_the_same_output(tmp_path):
    """Issue 27.6: two scenes sharing results:, the second's clean-up deleted the first's
    live temporary file (both failed). Only temporaries of dead processes are removed."""
    out = tmp_path / "p.h5"
    first = subprocess.Popen([sys.executable, "-c", SLOW_WRITE, str(out)], text=True,
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE)
    assert first.stdout.readline() == "writing\n"
    live = [f.name for f in tmp_path.iterdir()]
    assert main(DT + ["--out", str(out), "--no-gsd"]) == 0     # the second scene's write
    assert set(live) <= {f.name for f in tmp_path.iterdir()}   # its temporary is still there
    _, err = first.communicate("\n", timeout=60)
    assert first.returncode == 0, err
    assert out.read_text() == "first scene"        # the later rename wins, whole
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.h5"]


def test_check_outputs_allows_a_new_file_in_a_new_directory(tmp_path):
    check_outputs({"packing": tmp_path / "in.h5"},
                     {"--out": tmp_path / "new/dir/out.h5", "--gsd": tmp_path / "new/out.gsd"})
    with pytest.raises(UnsafeOutput, match="--gsd .* same file as the output --out"):
        check_outputs({}, {"--out": tmp_path / "a.h5", "--gsd": tmp_path / "x/../a.h5"})


# ---------------------------------------------------------------- the results directory


CASE = {"id": "c", "protocol": "dt", "D": 1.5, "N": 300, "m": 1, "bc": "zero", "phi": 0.7,
        "fit": {"q": [2.0, 30.0], "r": [0.05, 0.5]}}


@pytest.mark.parametrize("results", ["", "  ", "..", "../../x", "a/../../x", None, 3])
def test_results_must_be_a_path_inside_the_project(results):
    with pytest.raises(ConfigError, match="config: results = "):
        read_scene({"results": results, "cases": [CASE]})


@pytest.mark.parametrize("results, path", [("results/", "results"), ("out/./x", "out/x"),
                                           ("/abs/elsewhere", "/abs/elsewhere"),
                                           ("a/../b", "b")])
def test_results_inside_the_project_or_absolute_is_kept(results, path):
    assert read_scene({"results": results, "cases": [CASE]}).results == path



def test_the_log_file_is_none_of_the_commands_files(zero, tmp_path, capsys):
    before = sha(zero)
    err = refused(["structure", zero, "--out", tmp_path / "c.h5", "--log", zero], capsys)
    assert f"--log {zero} is the same file as the input packing" in err
    err = refused(DT + ["--out", tmp_path / "p.h5", "--log", tmp_path / "p.gsd"], capsys)
    assert "--log" in err and "the output --gsd" in err
    assert sha(zero) == before and sorted(p.name for p in tmp_path.iterdir()) == ["z.h5"]
