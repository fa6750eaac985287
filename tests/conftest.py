import os
import shlex
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fracpack.geometry import max_overlap, max_wall_excess


def assert_valid_packing(positions, radii, bc, rel_tol=1e-9, walls=True):
    """No overlaps (exact pairwise, tolerance rel_tol * a) and, for zero BC with walls, inside the square."""
    a = float(np.min(radii))
    assert np.all(np.isfinite(positions))
    if bc == "periodic":
        assert np.all((positions >= 0.0) & (positions < 1.0))
    elif walls:
        assert max_wall_excess(positions, radii) <= rel_tol * a
    assert max_overlap(positions, radii, bc) <= rel_tol * a


@pytest.fixture
def valid_packing():
    return assert_valid_packing


# ---------------------------------------------------------------------------- test tiers
# Markers (registered in pyproject.toml): `lammps` (launches LAMMPS), `workflow` (runs
# Snakemake: every test under tests/workflow), `slurm` (needs a Slurm: tests/cluster),
# `slow` (the rest of the heavy ones). Each of lammps, workflow and slurm implies slow,
# so `python -m pytest -m "not slow"` is the fast tier and `python -m pytest` everything.
TESTS = Path(__file__).resolve().parent
TIERS = ("lammps", "workflow", "slurm")


def pytest_collection_modifyitems(config, items):
    for item in items:
        top = Path(str(item.fspath)).resolve().relative_to(TESTS).parts[0]
        if top == "workflow":
            item.add_marker(pytest.mark.workflow)
        elif top == "cluster":
            item.add_marker(pytest.mark.slurm)
        if any(item.get_closest_marker(m) for m in TIERS):
            item.add_marker(pytest.mark.slow)


def _is_lammps(name: str) -> bool:
    return name.startswith("lmp") or name in ("mpiexec", "mpirun", "mpiexec.hydra")


def _launches_lammps(args, env=None) -> bool:
    """A command line that runs LAMMPS: lmp or an MPI launcher, or `fracpack pack cp`
    unless its FRACPACK_LMP names a stand-in (tests/unit/test_trust_cp.py's fake)."""
    argv = shlex.split(args) if isinstance(args, str) else [str(a) for a in args]
    if any(_is_lammps(Path(a).name) for a in argv):
        return True
    stand_in = (os.environ if env is None else env).get("FRACPACK_LMP", "")
    if stand_in and not any(_is_lammps(Path(a).name) for a in shlex.split(stand_in)):
        return False
    return any(a == "pack" and b == "cp" for a, b in zip(argv, argv[1:]))


@pytest.fixture(autouse=True)
def _lammps_only_in_tests_marked_lammps(request, monkeypatch):
    """A test that launches LAMMPS must say so (marker `lammps`), or the fast tier would
    run it: unmarked, its launch fails. (LAMMPS started by a module-scoped fixture, before
    this guard, is not seen: mark the tests that use such a fixture by hand.)"""
    if any(request.node.get_closest_marker(m) for m in TIERS):
        return
    real = subprocess.Popen

    class Guarded(real):
        def __init__(self, args, *a, **kw):
            if _launches_lammps(args, kw.get("env")):
                raise AssertionError(f"{request.node.nodeid} launches LAMMPS ({args!r}) but "
                                     "is not marked lammps (tests/conftest.py)")
            super().__init__(args, *a, **kw)

    monkeypatch.setattr(subprocess, "Popen", Guarded)
