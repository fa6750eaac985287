"""The ground floor (errors, packing, geometry) imports nothing of fracpack but itself.

Read from the sources with ast. That the science modules import no settings, files or
front ends is tests/unit/test_layout.py's (branch analysis); on this branch the same
rule is checked here for dt, cp, gap and disks until that test lands.
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "fracpack"

#: imported by anyone; import nothing of fracpack except each other
GROUND = {"errors", "packing", "geometry"}
#: what no science module may import (they take arrays and plain arguments)
UPPER = {"settings", "scene", "sweep", "io", "stages", "cli", "tables", "plots", "plots_pores",
         "plots_sweep"}
#: the science modules of this rule (CPParams is a settings class: fracpack.settings)
SCIENCE = ["disks", "gap", "dt", "cp"]


def _modules():
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        yield ".".join(parts), is_pkg, path


def _imports(name: str, is_pkg: bool, path: Path) -> set[str]:
    """The fracpack modules ``name`` imports (dotted, without the ``fracpack.`` prefix)."""
    here = name.split(".") if is_pkg else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            elif (node.module or "").startswith("fracpack"):
                mod = node.module[len("fracpack"):].lstrip(".")
            else:
                continue
            found.add(mod)
            found.update(f"{mod}.{a.name}".lstrip(".") for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name[len("fracpack."):] for a in node.names
                         if a.name.startswith("fracpack."))
    return {m for m in found if m}


MODULES = {name: _imports(name, is_pkg, path) for name, is_pkg, path in _modules()}


def _top(mod: str) -> str:
    return mod.split(".")[0]


@pytest.mark.parametrize("name", sorted(m for m in MODULES if _top(m) in GROUND))
def test_the_ground_floor_imports_only_itself(name):
    known = set(MODULES)
    outside = {m for m in MODULES[name] if m in known and _top(m) not in GROUND}
    assert not outside, f"fracpack.{name} imports {sorted(outside)}"


@pytest.mark.parametrize("name", sorted(m for m in MODULES if _top(m) in SCIENCE))
def test_science_modules_import_no_settings_files_or_cli(name):
    upper = {m for m in MODULES[name] if _top(m) in UPPER}
    assert not upper, f"fracpack.{name} imports {sorted(upper)}"


def test_the_rule_sees_a_violation(tmp_path):
    # the parser finds what it must: a relative import two levels up, from a package
    path = tmp_path / "x.py"
    path.write_text("from ..settings import Settings\nfrom ..io.layouts import read_h5\n")
    assert {"settings", "io.layouts"} <= _imports("dt.x", False, path)
