"""The package's layout (issue 25, the design card): who may import whom, and module sizes.

Read from the sources with ast (nothing is imported), so a function-level import counts
as much as one at the top. The science modules take arrays and plain arguments: they
import neither the config layer (settings, scene, sweep) nor files (io, stages) nor the
front ends (cli, tables, plots*).
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "fracpack"

#: the science units (a module or a package, by its first name under fracpack)
SCIENCE = ("structure", "fit", "pores", "stats", "gap", "disks", "dt", "cp")
#: what no science unit may import
UPPER = ("settings", "scene", "job_checks", "sweep", "io", "stages", "cli", "tables", "plots",
         "plots_pores", "plots_sweep")
#: no module over this many lines
MAX_LINES = 700

#: the ground floor: imported by anyone, importing nothing of fracpack but each other
GROUND = ("errors", "packing", "geometry", "stats")


def _modules():
    return sorted(p for p in SRC.rglob("*.py"))


def _name(path: Path) -> list[str]:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def imported_units(path: Path) -> set[str]:
    """The fracpack units (first name under fracpack) that ``path`` imports, anywhere in it."""
    name = _name(path)
    package = name if path.name == "__init__.py" else name[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name.split(".") for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
            else:
                base = []
            mod = base + (node.module.split(".") if node.module else [])
            # `from . import x` / `from fracpack import x`: x is a unit itself
            targets = ([mod + [a.name] for a in node.names] if len(mod) == 1 else [mod])
        else:
            continue
        for t in targets:
            if len(t) >= 2 and t[0] == "fracpack":
                out.add(t[1])
    return out


def _unit(path: Path) -> str:
    return _name(path)[1] if len(_name(path)) > 1 else "__init__"


SCIENCE_FILES = [p for p in _modules() if _unit(p) in SCIENCE]


def _id(path):
    return str(path.relative_to(SRC))


@pytest.mark.parametrize("path", SCIENCE_FILES, ids=_id)
def test_science_modules_import_no_settings_files_or_front_ends(path):
    bad = imported_units(path) & set(UPPER)
    assert not bad, f"{path.relative_to(SRC)} imports {sorted(bad)}"


@pytest.mark.parametrize("path", _modules(), ids=_id)
def test_no_module_is_over_700_lines(path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(SRC)} has {n} lines (at most {MAX_LINES})"


@pytest.mark.parametrize("path", [p for p in _modules() if _unit(p) in GROUND], ids=_id)
def test_the_ground_floor_imports_only_the_ground_floor(path):
    bad = imported_units(path) - set(GROUND)
    assert not bad, f"{path.relative_to(SRC)} imports {sorted(bad)}"


def test_the_science_units_exist_and_are_checked():
    # a renamed unit must not slip out of the import check unnoticed
    units = {_unit(p) for p in SCIENCE_FILES}
    assert set(SCIENCE) <= units


def test_the_import_reader_sees_relative_and_function_level_imports():
    pkg = SRC / "pores" / "metrics.py"
    assert "fit" in imported_units(pkg)              # from ..fit import ...
    assert "errors" in imported_units(pkg)            # from ..errors import ...
    stages = SRC / "stages.py"
    assert {"io", "settings", "structure", "pores"} <= imported_units(stages)
