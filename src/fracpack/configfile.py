"""A scene's config files and its results directory, checked before :func:`fracpack.scene.read_scene`.

Snakemake reads a config file with a YAML loader that lets a key given twice win silently
(``phi`` twice, two ``cases:`` lists) and expands nothing itself, but anything that walks
the loaded config walks each alias again: a YAML alias bomb of 10 aliases to 10 aliases,
nine deep, is 1e9 nodes. :func:`check_config_file` reads each file again, strictly:
a key given twice is refused naming its lines, and a document that would expand to more
than :data:`MAX_NODES` nodes is refused before it is built. :func:`numbers_from_yaml`,
the one pass over the loaded config, stops at the same bound.

A results directory belongs to one scene: the workflow writes the scene's config files
into :data:`OWNER` there when it first runs (:func:`claim_results`), and
:func:`check_results_owner` refuses, at parse time, a scene whose ``results:`` is
another scene's directory (by that file, or the default scene's ``results``).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import yaml

from .errors import ConfigError
from .io.atomic import output_set

#: most nodes of a config, aliases expanded (the study's configs have a few thousand)
MAX_NODES = 100_000
#: the file in a results directory that names the scene (its config files) writing there
OWNER = ".fracpack-scene"
#: the default scene's config (``configfile:`` in the Snakefile) and results directory
DEFAULT_CONFIG, DEFAULT_RESULTS = "config.yaml", "results"
_MERGE = "tag:yaml.org,2002:merge"
#: keys whose values are names (case ids), never numbers: `id: 1e3` is the id '1e3'
NAME_KEYS = ("id", "source", "packing_figures")


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader that refuses a mapping key given twice."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE:
                    continue
                key = self.construct_object(key_node, deep=True)
                line = key_node.start_mark.line + 1
                try:
                    first = seen.get(key)
                except TypeError:      # an unhashable key: the base class says so
                    break
                if first is not None:
                    raise ConfigError(f"config {self.name}: key {key!r} is given twice (lines "
                                      f"{first} and {line}); give it once")
                seen[key] = line
        return super().construct_mapping(node, deep=deep)


def _expanded_size(node, sizes: dict, name: str) -> int:
    """Nodes of ``node`` with every alias expanded; refuses past :data:`MAX_NODES` (each
    distinct node is sized once, so an alias bomb costs its own size, not its expansion)."""
    key = id(node)
    if key in sizes:
        if sizes[key] is None:
            raise ConfigError(f"config {name}: an alias refers to the node that holds it")
        return sizes[key]
    sizes[key] = None
    children = node.value if isinstance(node, yaml.SequenceNode) else \
        [n for pair in node.value for n in pair] if isinstance(node, yaml.MappingNode) else []
    size = 1 + sum(_expanded_size(child, sizes, name) for child in children)
    if size > MAX_NODES:
        raise ConfigError(f"config {name}: expands to more than {MAX_NODES} values (YAML "
                          f"aliases of aliases); write the values out")
    sizes[key] = size
    return size


def check_config_file(path) -> dict:
    """Read a config file strictly (see the module docstring); its content.

    Raises
    ------
    ConfigError
        A key given twice, a document over :data:`MAX_NODES` values, or no valid YAML;
        naming the file.
    """
    with open(path, encoding="utf-8") as stream:
        loader = _StrictLoader(stream)
        try:
            node = loader.get_single_node()
            if node is None:
                return {}
            _expanded_size(node, {}, str(path))
            return loader.construct_document(node)
        except yaml.YAMLError as err:
            raise ConfigError(f"config {path}: not valid YAML: {err}") from None
        finally:
            loader.dispose()


def numbers_from_yaml(node, key=None, _budget=None):
    """PyYAML (YAML 1.1) reads 1e-6, without a dot, as a string: make such values numbers.

    Refuses a config of more than :data:`MAX_NODES` values (aliases counted each time)."""
    budget = [MAX_NODES] if _budget is None else _budget
    budget[0] -= 1
    if budget[0] < 0:
        raise ConfigError(f"config: more than {MAX_NODES} values (YAML aliases of aliases?); "
                          f"write the values out")
    if isinstance(node, dict):
        return {k: numbers_from_yaml(v, k, budget) for k, v in node.items()}
    if isinstance(node, list):
        return [numbers_from_yaml(v, key, budget) for v in node]
    if isinstance(node, str) and key not in NAME_KEYS and \
            re.fullmatch(r"[+-]?\d+[eE][+-]?\d+", node):
        return float(node)
    return node


def scene_name(configfiles) -> str:
    """What names a scene in :data:`OWNER`: its config files, absolute, one a line."""
    return "".join(f"{Path(p).resolve()}\n" for p in configfiles)


def is_default_scene(configfiles) -> bool:
    """The scene of the working directory's config.yaml alone (no --configfile)."""
    return [Path(p).resolve() for p in configfiles] == [Path(DEFAULT_CONFIG).resolve()]


def check_results_owner(results: str, configfiles) -> None:
    """Refuse a results directory that is another scene's (before any job; a dry run too).

    Parameters
    ----------
    results : str
        The scene's results directory (:func:`fracpack.scene.check_results`'s).
    configfiles : list of path
        The scene's config files, as the workflow read them.
    """
    if os.path.normpath(results) == DEFAULT_RESULTS and not is_default_scene(configfiles):
        raise ConfigError(f"config: results = {results!r} is the default scene's directory "
                          f"({DEFAULT_CONFIG}'s); give this scene its own (leave results: "
                          f"out for results-<config stem>)")
    owner = Path(results) / OWNER
    try:
        other = owner.read_text(encoding="utf-8")
    except (FileNotFoundError, NotADirectoryError):
        return
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"config: results = {results!r}: {owner} cannot be read ({err}); "
                          f"delete it if no other scene writes there") from None
    if other != scene_name(configfiles):
        raise ConfigError(f"config: results = {results!r} is the results directory of the scene "
                          f"of {other.strip()!r} ({owner}); give this scene another results:, "
                          f"or delete {owner} if that scene is gone")


def claim_results(results: str, configfiles) -> None:
    """Name the scene in its results directory's :data:`OWNER` (when it first runs)."""
    owner = Path(results) / OWNER
    if not owner.exists():
        with output_set([owner]) as (tmp,):     # never half-written: a torn name is refused
            tmp.write_text(scene_name(configfiles), encoding="utf-8")
