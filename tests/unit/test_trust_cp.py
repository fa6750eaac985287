"""Trust, second round (issue 27), the CP run and packing files: no work directory, process
or file makes fracpack destroy data or accept a wrong result."""

import h5py
import numpy as np
import pytest

from fracpack.errors import InvalidFile
from fracpack.io import layouts
from fracpack.packing import SOFT_BOUND_LIMITS
from fracpack.settings import CPParams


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
