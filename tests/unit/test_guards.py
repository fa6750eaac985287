"""Resource guards: requests that cannot fit or finish are refused before they allocate."""

import subprocess
import sys

import numpy as np
import pytest

from fracpack.disks import trial_rng
from fracpack.errors import ConfigError
from fracpack.scene import read_scene

FIT = {"q": [5.0, 30.0], "r": [0.05, 0.5]}
DT = {"id": "z", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "zero", "phi": 0.8,
      "fit": FIT}

#: a child that runs the fracpack command line under a 4 GiB address-space cap and
#: prints its exit status and its own peak resident memory (kB) last. The peak is VmHWM,
#: the high-water mark of the child's own address space: getrusage's ru_maxrss survives
#: the exec, so it would report the resident size of the forking test process (pytest
#: grows past 600 MB over the suite) rather than the child's.
CHILD = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
{prelude}
from fracpack.cli import main
try:
    rc = main(sys.argv[1:])
except SystemExit as e:
    rc = e.code
peak = next(int(line.split()[1]) for line in open("/proc/self/status")
            if line.startswith("VmHWM:"))
print("RESULT", rc, peak)
"""


def _cli(args, timeout=120, prelude=""):
    """(exit status, peak kB, stderr) of ``fracpack ARGS`` in a capped child process that
    first runs ``prelude``."""
    run = subprocess.run([sys.executable, "-c", CHILD.format(prelude=prelude), *args],
                         capture_output=True, text=True, timeout=timeout)
    last = [line for line in run.stdout.splitlines() if line.startswith("RESULT")]
    assert last, run.stderr[-2000:]
    _, rc, peak = last[-1].split()
    return int(rc), int(peak), run.stderr


def _packing(tmp_path, N=300, bc="zero"):
    out = tmp_path / "p.h5"
    from fracpack.cli import main
    assert main(["pack", "dt", "--D", "1.5", "--N", str(N), "--m", "1", "--bc", bc,
                 "--phi", "0.5", "--out", str(out), "--no-gsd", "--no-progress"]) == 0
    return out


PEAK_KB = 600_000  # the interpreter with numpy, numba and h5py is about 150-250 MB


@pytest.mark.slow
def test_a_packing_too_large_for_memory_is_refused_before_allocating(tmp_path):
    # N up to its cap (1e7, 16 GB at DT's 1600 B a disk) fits this 24 GiB machine, so the
    # child is told it has 1 GiB, as a smaller machine or a cgroup would say
    rc, peak, err = _cli(["pack", "dt", "--D", "1.5", "--N", "10000000", "--ratio", "100",
                          "--bc", "zero", "--phi", "0.9", "--out", str(tmp_path / "p.h5")],
                         prelude="import fracpack.resources as r; r.memory_limit = lambda: 1 << 30")
    assert rc == 2, err[-2000:]
    assert "N = 10000000 needs about" in err and "of memory" in err
    assert "N must be at most about" in err and "Traceback" not in err
    assert peak < PEAK_KB
    assert not list(tmp_path.iterdir())


def test_a_disk_count_beyond_its_cap_is_refused_naming_the_range(tmp_path):
    # N 1e12 was a 7.28 TiB MemoryError at parse time (issue 27, item 13)
    rc, peak, err = _cli(["pack", "dt", "--D", "1.5", "--N", "1000000000000", "--ratio", "100",
                          "--bc", "periodic", "--phi", "0.9", "--out", str(tmp_path / "p.h5")])
    assert rc == 2 and "N = 1000000000000 is outside the allowed range [1, 10000000]" in err
    assert "Traceback" not in err and peak < PEAK_KB and not list(tmp_path.iterdir())


@pytest.mark.slow
@pytest.mark.parametrize("option, field", [("--nq", "structure.nq"), ("--nr", "structure.nr")])
def test_structure_grids_have_an_upper_limit(tmp_path, option, field):
    p = _packing(tmp_path)
    rc, peak, err = _cli(["structure", str(p), "--out", str(tmp_path / "c.h5"),
                          option, "1000000000000"])
    assert rc == 2, err[-2000:]
    assert f"{field} = 1000000000000 is outside the allowed range [2, 100000]" in err
    assert peak < PEAK_KB


@pytest.mark.slow
def test_structure_too_large_for_memory_is_refused_before_allocating(tmp_path):
    p = _packing(tmp_path)
    # a q grid up to qR = 1e9 needs ~1e12 wavevectors on the polar grid of a zero-BC packing
    rc, peak, err = _cli(["structure", str(p), "--out", str(tmp_path / "c.h5"),
                          "--qR-max", "1e9"])
    assert rc == 2, err[-2000:]
    assert "nq = 300, nr = 300 needs about" in err and "lower structure.nq" in err
    assert peak < PEAK_KB
    assert not (tmp_path / "c.h5").exists()


def test_trial_streams_are_the_spawned_children():
    # the reference: the children SeedSequence.spawn makes, as trials were derived before
    for seed in (0, 7, 2**63 + 5, 2**64 - 1):
        children = np.random.SeedSequence(seed).spawn(10)
        for trial in range(10):
            expect = np.random.default_rng(children[trial]).random(8)
            np.testing.assert_array_equal(trial_rng(seed, trial).random(8), expect)


def test_a_large_trial_number_is_instant():
    # spawning 1e8 children took minutes and gigabytes; the child gets 2 GiB and 60 s
    code = ("import resource; resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30)); "
            "from fracpack.disks import trial_rng; print(trial_rng(7, 100_000_000).random())")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0, run.stderr[-2000:]
    expect = np.random.default_rng(np.random.SeedSequence(7, spawn_key=(100_000_000,))).random()
    assert float(run.stdout) == expect


def test_trials_and_seed_limits_at_config_parse_time():
    with pytest.raises(ConfigError, match=r"trials = 1000000 is outside the allowed range "
                                          r"\[1, 1000\]"):
        read_scene({"cases": [dict(DT, trials=1_000_000)]})
    with pytest.raises(ConfigError, match=r"seed = 18446744073709551616 is outside the "
                                          r"allowed range \[0, 18446744073709551615\]"):
        read_scene({"cases": [dict(DT, seed=2**64)]})
    scene = read_scene({"cases": [dict(DT, seed=2**64 - 1, trials=1000)]})
    assert scene.cases["z"].dt.seed == 2**64 - 1


@pytest.mark.slow
def test_a_seed_of_2_64_is_refused_before_packing(tmp_path):
    rc, _, err = _cli(["pack", "dt", "--D", "1.5", "--N", "300", "--m", "1", "--bc", "zero",
                       "--phi", "0.5", "--seed", str(2**64), "--out", str(tmp_path / "p.h5")])
    assert rc == 2 and "seed = 18446744073709551616 is outside the allowed range" in err
    assert not list(tmp_path.iterdir())


def test_largest_seed_is_stored_and_read_back(tmp_path):
    from fracpack.cli import main
    from fracpack.io.layouts import read_packing

    out = tmp_path / "p.h5"
    assert main(["pack", "dt", "--D", "1.5", "--N", "300", "--m", "1", "--bc", "zero",
                 "--phi", "0.5", "--seed", str(2**64 - 1), "--trial", str(2**64 - 1),
                 "--out", str(out), "--no-gsd", "--no-progress"]) == 0
    attrs = read_packing(out).attrs
    assert (attrs["seed"], attrs["trial"]) == (2**64 - 1, 2**64 - 1)


def test_long_pair_counts_are_announced_and_chunked(monkeypatch, caplog):
    import logging

    from fracpack.structure import mass_radius as st

    rng = np.random.default_rng(3)
    pos = rng.random((3000, 2))
    r = np.geomspace(1e-3, 0.3, 40)
    whole = st.pair_counts(pos, r, "zero")
    monkeypatch.setattr(st, "PROGRESS_PAIRS", 0.0)
    with caplog.at_level(logging.INFO, logger="fracpack.structure"):
        chunked = st.pair_counts(pos, r, "zero")
    np.testing.assert_array_equal(chunked, whole)
    msgs = [rec.getMessage() for rec in caplog.records]
    assert any("pairs within r = 0.3 box to count" in m for m in msgs)
    assert sum("of the cells" in m for m in msgs) == st.PROGRESS_CHUNKS
    # the announced count is that of uniform points, close to the count of these
    expect = st.expected_pairs(3000, 0.3, "zero")
    assert whole[-1] == pytest.approx(expect, rel=0.02)


@pytest.mark.slow
def test_coincident_disks_are_refused_in_bounded_memory(tmp_path):
    # 20000 disks at one centre: 2e8 overlapping pairs, 6-7.7 GB and bad_alloc when the
    # check collected them all; it stops at the first chunk that proves an overlap
    import h5py

    path = tmp_path / "pile.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("positions", data=np.full((20000, 2), 0.5))
        f.create_dataset("radii", data=np.full(20000, 1e-3))
        f.attrs.update({"bc": "periodic", "protocol": "dt"})
    rc, peak, err = _cli(["structure", str(path), "--out", str(tmp_path / "c.h5")])
    assert rc == 2, err[-2000:]
    assert "disks 0 and 1 overlap by 2 a" in err and "Traceback" not in err
    assert peak < PEAK_KB
