"""The one validating reader (issue 17): every malformed input file is refused with the file,
the dataset or attribute and what is wrong; the command line exits 2, never a traceback."""

import tracemalloc

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fracpack import stages
from fracpack.errors import InvalidFile
from fracpack.io import layouts
from fracpack.cli import main
from fracpack.settings import DTSettings, FitSettings, PoreSettings, StructureSettings

FAST = settings(max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A valid file of every layout, made by the stages: {layout name: (layout, path)}."""
    d = tmp_path_factory.mktemp("valid")
    grid = StructureSettings(nq=24, nr=24, qR_max=200.0)
    for k in range(2):
        t = d / f"trial-{k}"
        stages.pack_dt(DTSettings(D=1.5, N=300, m=1, bc="zero", phi=0.7, seed=5, trial=k),
                       t / "packing.h5", gsd=None)
        stages.structure(t / "packing.h5", t / "curves.h5", grid)
        stages.pores(t / "packing.h5", t / "pores.h5", PoreSettings(pixels=256))
    trials = [d / f"trial-{k}" for k in range(2)]
    stages.average([t / "curves.h5" for t in trials], d / "curves.h5",
                   FitSettings(q=(2.0, 30.0), r=(0.05, 0.5)), case="c")
    stages.pores_summary([t / "pores.h5" for t in trials], [t / "packing.h5" for t in trials],
                         d / "pores-summary.h5", case="c")
    return {layouts.PACKING.name: (layouts.PACKING, trials[0] / "packing.h5"),
            layouts.CURVES.name: (layouts.CURVES, trials[0] / "curves.h5"),
            layouts.CASE_CURVES.name: (layouts.CASE_CURVES, d / "curves.h5"),
            layouts.PORES.name: (layouts.PORES, trials[0] / "pores.h5"),
            layouts.PORE_SUMMARY.name: (layouts.PORE_SUMMARY, d / "pores-summary.h5")}


def raw(path):
    with h5py.File(path, "r") as f:
        return {k: f[k][()] for k in f}, dict(f.attrs)


def write_raw(path, data, attrs, extra=None):
    with h5py.File(path, "w") as f:
        for k, v in data.items():
            f.create_dataset(k, data=v)
        for k, v in attrs.items():
            f.attrs[k] = v
        if extra:
            extra(f)


def read(layout, path):
    return layouts.read_packing(path) if layout is layouts.PACKING else layouts.read_h5(path, layout)


def test_every_writer_output_passes_its_reader(files):
    for layout, path in files.values():
        read(layout, path)


# ---------------------------------------------------------------- malformed datasets


@st.composite
def dataset_damage(draw, layout):
    spec = draw(st.sampled_from(layout.data))
    kind = draw(st.sampled_from(["missing", "group", "int", "string", "complex", "bool",
                                 "ndim", "size", "nonfinite", "nonpositive"]))
    if kind == "nonpositive" and spec.values != "positive":
        kind = "nonfinite"
    if kind == "nonfinite":
        bad = draw(st.sampled_from([np.inf, -np.inf] if spec.values == "defined"
                                   else [np.nan, np.inf, -np.inf]))
    else:
        bad = draw(st.sampled_from([0.0, -1e-3, -1.0]))
    return spec.name, kind, bad, draw(st.integers(0, 10**6))


def damaged(data, name, kind, bad, where):
    """``data`` with dataset ``name`` damaged; the datasets to write (or None: make a group)."""
    data = dict(data)
    v = np.array(data[name], dtype=np.float64)
    if kind == "missing":
        del data[name]
    elif kind == "group":
        data[name] = None
    elif kind == "int":
        data[name] = v.astype(np.int64)
    elif kind == "string":
        data[name] = np.array([b"x"] * max(v.size, 1))
    elif kind == "complex":
        data[name] = v.astype(np.complex128)
    elif kind == "bool":
        data[name] = v > 0
    elif kind == "ndim":
        data[name] = v[..., None] if v.ndim < 2 else v.ravel()
    elif kind == "size":
        data[name] = np.concatenate([v, v[:1]]) if where % 2 else v[1:]
    else:
        flat = v.ravel()
        flat[where % flat.size] = bad
        data[name] = flat.reshape(v.shape)
    return data


@pytest.mark.parametrize("layout_name", [layouts.PACKING.name, layouts.CURVES.name, layouts.CASE_CURVES.name,
                                         layouts.PORES.name, layouts.PORE_SUMMARY.name])
@FAST
@given(st.data())
def test_a_damaged_dataset_is_refused_naming_it(files, tmp_path, layout_name, hdata):
    layout, path = files[layout_name]
    name, kind, bad, where = hdata.draw(dataset_damage(layout))
    data, attrs = raw(path)
    data = damaged(data, name, kind, bad, where)
    groups = [k for k, v in data.items() if v is None]
    bad_path = tmp_path / f"damaged-{layout_name.replace(' ', '-')}.h5"
    write_raw(bad_path, {k: v for k, v in data.items() if v is not None}, attrs,
              lambda f: [f.create_group(g) for g in groups])
    with pytest.raises(InvalidFile) as exc:
        read(layout, bad_path)
    msg = str(exc.value)
    assert str(bad_path) in msg and f"{layout.name} file" in msg
    size = next(d for d in layout.data if d.name == name).shape[0]
    binds = next(d.name for d in layout.data if size in d.shape) == name
    if kind == "size" and binds:
        # the first dataset with that size sets it: the next one with it disagrees
        assert "dataset " in msg and f"{size} = " in msg, msg
    else:
        assert f"dataset {name}" in msg, msg


@pytest.mark.parametrize("layout_name", [layouts.PACKING.name, layouts.CURVES.name, layouts.PORES.name])
@FAST
@given(st.data())
def test_a_missing_or_wrong_attribute_is_refused_naming_it(files, tmp_path, layout_name, hdata):
    layout, path = files[layout_name]
    spec = hdata.draw(st.sampled_from(layout.attrs))
    data, attrs = raw(path)
    if hdata.draw(st.booleans()):
        del attrs[spec.name]
    elif spec.kind == "str":
        attrs[spec.name] = hdata.draw(st.sampled_from([3, "nonsense"] if spec.choices else [3]))
    else:
        attrs[spec.name] = hdata.draw(st.sampled_from([np.inf, "1.0", np.array([1.0, 2.0])]))
    bad_path = tmp_path / "attrs.h5"
    write_raw(bad_path, data, attrs)
    with pytest.raises(InvalidFile, match=f"attribute {spec.name}") as exc:
        read(layout, bad_path)
    assert str(bad_path) in str(exc.value)


@FAST
@given(extras=st.lists(st.tuples(st.sampled_from(["group", "dataset", "attr", "nested"]),
                                 st.text("abcxyz_", min_size=1, max_size=6)), max_size=4))
def test_extra_groups_datasets_and_attributes_are_ignored(files, tmp_path, extras):
    _, path = files[layouts.PACKING.name]
    data, attrs = raw(path)

    def add(f):
        for kind, name in extras:
            name = "extra_" + name
            if name in f or name in f.attrs:
                continue
            if kind == "group":
                f.create_group(name)
            elif kind == "nested":
                f.create_group(name).create_dataset("x", data=np.arange(3))
            elif kind == "dataset":
                f.create_dataset(name, data=np.array([b"text"]))
            else:
                f.attrs[name] = "text"

    extra_path = tmp_path / "extra.h5"
    write_raw(extra_path, data, attrs, add)
    p = layouts.read_packing(extra_path)
    np.testing.assert_array_equal(p.positions, data["positions"])
    np.testing.assert_array_equal(p.radii, data["radii"])


# ---------------------------------------------------------------- not HDF5 at all


@FAST
@given(blob=st.binary(max_size=3000), signature=st.booleans())
def test_random_bytes_are_refused(tmp_path, blob, signature):
    path = tmp_path / "random.h5"
    path.write_bytes((b"\x89HDF\r\n\x1a\n" if signature else b"") + blob)
    with pytest.raises(InvalidFile, match="not a readable HDF5 file") as exc:
        layouts.read_packing(path)
    assert str(path) in str(exc.value)


@FAST
@given(fraction=st.floats(0.0, 0.999))
def test_a_truncated_file_is_refused(files, tmp_path, fraction):
    _, path = files[layouts.PACKING.name]
    full = path.read_bytes()
    cut = tmp_path / "cut.h5"
    cut.write_bytes(full[:int(fraction * len(full))])
    with pytest.raises(InvalidFile) as exc:
        layouts.read_packing(cut)
    assert str(cut) in str(exc.value)


def test_a_text_file_or_a_directory_is_refused(tmp_path):
    (tmp_path / "notes.h5").write_text("positions, radii\n0.5, 0.5, 0.1\n")
    with pytest.raises(InvalidFile, match="notes.h5 is not a readable HDF5 file"):
        layouts.read_packing(tmp_path / "notes.h5")
    with pytest.raises(InvalidFile, match="is not a regular file"):
        layouts.read_packing(tmp_path)


# ---------------------------------------------------------------- sizes


def test_a_file_declaring_a_billion_rows_is_refused_before_allocating(tmp_path):
    path = tmp_path / "huge.h5"
    with h5py.File(path, "w") as f:       # declared, never written: a few KB on disk
        f.create_dataset("positions", shape=(10**9, 2), dtype="f8", chunks=(1024, 2))
        f.create_dataset("radii", shape=(10**9,), dtype="f8", chunks=(1024,))
        f.attrs.update(bc="zero", protocol="dt")
    assert path.stat().st_size < 100_000
    tracemalloc.start()
    with pytest.raises(InvalidFile, match="dataset positions declares shape") as exc:
        layouts.read_packing(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 10 * 2**20 and str(path) in str(exc.value)


def test_a_file_larger_than_the_memory_limit_is_refused(files, monkeypatch):
    _, path = files[layouts.PACKING.name]
    monkeypatch.setattr(layouts, "read_budget", lambda: 4000)
    with pytest.raises(InvalidFile, match="more than the memory limit"):
        layouts.read_packing(path)


# ---------------------------------------------------------------- packings that cannot be


def packing_file(path, positions, radii, **attrs):
    write_raw(path, {"positions": np.asarray(positions, float), "radii": np.asarray(radii, float)},
              {"bc": "zero", "protocol": "dt", **attrs})
    return path


TWO = [[0.3, 0.5], [0.7, 0.5]]


@pytest.mark.parametrize("positions, radii, attrs, match", [
    (TWO, [0.1, 0.1], {"bc": "walls"}, "attribute bc is 'walls'; allowed: zero, periodic"),
    ([[0.3, 0.5], [1.2, 0.5]], [0.1, 0.1], {}, "outside the unit box"),
    ([[0.3, 0.5], [-0.1, 0.5]], [0.1, 0.1], {"bc": "periodic"}, "outside the unit box"),
    (TWO, [0.1, 0.1], {"N": 5}, "attribute N = 5 but there are 2 disks"),
    # periodic: zero-BC DT disks of radius 0.4 at x 0.3 would cross the wall first
    (TWO, [0.4, 0.4], {"bc": "periodic"}, r"phi = 1\.005\d* > 1"),
    (TWO, [0.31, 0.1], {}, r"disk 0 .* crosses a wall by 0\.01"),
    (TWO, [0.25, 0.2], {}, r"disks 0 and 1 overlap by 0\.25 a"),
    (TWO, [0.2 + 1e-5, 0.2], {}, "tolerance is 1e-06 a"),
    (TWO, [0.212, 0.2], {"protocol": "cp", "cp_max_overlap": 0.05}, "tolerance is 0.05 a"),
    (np.zeros((0, 2)), [], {}, "has no disks"),
    (TWO, [0.1, -0.1], {}, "dataset radii has 1 values that are not finite and > 0"),
    (TWO, [0.1], {}, "dataset radii has shape"),
])
def test_a_packing_no_stage_can_use_is_refused(tmp_path, positions, radii, attrs, match):
    path = packing_file(tmp_path / "bad.h5", positions, radii, **attrs)
    with pytest.raises(InvalidFile, match=match) as exc:
        layouts.read_packing(path)
    assert str(path) in str(exc.value)


@pytest.mark.parametrize("radii, attrs", [
    ([0.2 + 1e-8, 0.2], {}),                                           # rounding: hard disks
    ([0.2 + 0.009, 0.2], {"protocol": "cp", "cp_max_overlap": 0.05}),   # soft: its own bound
    # soft giants within their relative bound: r = 0.2 and 0.2 + 0.0015, under
    # 100 p_a r / kn = 2e-3 at p_a = 1e-4, where the absolute bound is 0.05 a = 5e-6 with
    # a = 0.0001 (one small disk)
    ([0.2 + 0.0015, 0.2, 1e-4], {"protocol": "cp", "cp_max_overlap": 0.05,
                                 "cp_max_overlap_load": 100.0, "cp_pressure": 1e-4}),
])
def test_overlaps_within_the_tolerance_are_accepted(tmp_path, radii, attrs):
    positions = (TWO + [[0.1, 0.1]])[:len(radii)]
    layouts.read_packing(packing_file(tmp_path / "ok.h5", positions, radii, **attrs))


def test_giant_overlap_needs_the_relative_bound(tmp_path):
    # the same giants without cp_max_overlap_load (a file from before the relative
    # bound): the absolute bound refuses them
    path = packing_file(tmp_path / "old.h5", TWO + [[0.1, 0.1]], [0.2 + 0.0015, 0.2, 1e-4],
                        protocol="cp", cp_max_overlap=0.05)
    with pytest.raises(InvalidFile, match=r"tolerance is 0\.05 a for that pair"):
        layouts.read_packing(path)


# ---------------------------------------------------------------- through the command line


@pytest.mark.parametrize("argv", [["structure", "{bad}", "--out", "{d}/c.h5"],
                                  ["pores", "{bad}", "--pixels", "64", "--out", "{d}/p.h5"],
                                  ["trim", "{bad}", "--out", "{d}/t.h5"],
                                  ["plot", "packing", "{bad}", "--out", "{d}/a.png"],
                                  ["average", "{bad}", "--out", "{d}/a.h5"]])
@pytest.mark.parametrize("damage", ["negative", "extra-long", "text", "int"])
def test_the_command_line_refuses_a_bad_packing_with_exit_2(tmp_path, capsys, argv, damage):
    bad = tmp_path / "bad.h5"
    if damage == "text":
        bad.write_text("hello")
    elif damage == "int":
        write_raw(bad, {"positions": np.array([[1, 2]]), "radii": np.array([1])},
                  {"bc": "zero", "protocol": "dt"})
    else:
        packing_file(bad, [[0.5, 0.5]] * (2 if damage == "extra-long" else 1),
                     [-0.1] if damage == "negative" else [0.1])
    with pytest.raises(SystemExit) as exc:
        main([a.format(bad=bad, d=tmp_path) for a in argv])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and str(bad) in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.h5"]


def test_average_given_a_packing_names_the_curves_layout(files, tmp_path, capsys):
    _, packing = files[layouts.PACKING.name]
    with pytest.raises(SystemExit) as exc:
        main(["average", str(packing), "--out", str(tmp_path / "a.h5")])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and str(packing) in err
    assert "curves file" in err and "dataset qR is missing" in err
    assert "r, S, S_smooth, M" in err and "looks like a packing file" in err


def test_trim_refuses_to_write_an_impossible_packing(tmp_path, capsys):
    # a large disk in the middle: trimmed to an edge of 0.2 it would cover 2.3 boxes
    src = packing_file(tmp_path / "big.h5", [[0.5, 0.5], [0.1, 0.1]], [0.3, 0.05],
                       phi=0.29, D=1.5, ratio=6.0, N=2, m=1, seed=0, trial=0,
                       fracpack_version="x")
    with pytest.raises(SystemExit) as exc:
        main(["trim", str(src), "--trim", "0.2", "--out", str(tmp_path / "t.h5"), "--no-gsd"])
    err = capsys.readouterr().err
    # refused by trim's own check (no packing of the unit square) before the writer's
    assert exc.value.code == 2 and "no packing of the unit square" in err and "phi = " in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.h5"]


@pytest.mark.parametrize("text", [b"\x89HDF\r\n\x1a\n\x00\xff\xfe", b"case,alpha\nc1,abc\n",
                                  b'case,alpha\n"c1,1.2\n'])
def test_a_bad_table_i_csv_is_refused_naming_it(tmp_path, text):
    from fracpack.tables import read_alpha

    path = tmp_path / "exponents.csv"
    path.write_bytes(text)
    with pytest.raises(InvalidFile, match="is not a readable Table I CSV") as exc:
        read_alpha(path)
    assert str(path) in str(exc.value)



HANG = """
import sys
from fracpack.errors import InvalidFile
from fracpack.io.layouts import read_packing
try:
    read_packing(sys.argv[1])
except InvalidFile as err:
    print(err)
"""


def test_a_damaged_string_heap_is_refused_not_read_forever(files, tmp_path):
    # HDF5 loops forever reading a string attribute whose global heap has an object of the
    # wrong size (found by flipping bytes); the reader walks the heap first
    import subprocess
    import sys

    _, path = files[layouts.PACKING.name]
    blob = bytearray(path.read_bytes())
    first_size = blob.find(b"GCOL") + 24          # the size field of the first heap object
    blob[first_size] ^= 0xBE
    bad = tmp_path / "heap.h5"
    bad.write_bytes(bytes(blob))
    proc = subprocess.run([sys.executable, "-c", HANG, str(bad)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and "global heap" in proc.stdout and str(bad) in proc.stdout
