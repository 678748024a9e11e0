"""Scenario files: the only configuration path.

A scenario is YAML read with ``yaml.safe_load``. ``extends: other.yaml`` (relative to the file)
makes a variant: the variant holds only what changes; mappings merge key by key, anything else
(numbers, strings, lists) replaces; a key set to ``null`` in a variant removes it (back to the
default); a tagged block whose ``name:``/``kind:`` changes is replaced whole. The merged mapping
is validated into frozen dataclasses (:mod:`.schema`, by the rules in :mod:`.validate`).
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from ..errors import InputError
from .schema import Scenario
from .validate import Context, build, to_plain

_DELETE = object()


# --------------------------------------------------------------------------- reading + extends
# Parsed files by path and text: a loop or sweep loads its scenario again for every run, and
# parsing took a sixth of a short knee run; reading the text is cheap, and no edit is missed.
_PARSED: dict = {}


def _read_yaml(path: Path) -> dict:
    if not path.is_file():
        raise InputError("scenario file not found", file=path, expected="an existing YAML file")
    text = path.read_text()
    key = (str(path.resolve()), text)
    if key not in _PARSED:
        if len(_PARSED) > 256:
            _PARSED.clear()
        _PARSED[key] = _parse_yaml(path, text)
    return copy.deepcopy(_PARSED[key])


def _parse_yaml(path: Path, text: str) -> dict:
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise InputError(f"not valid YAML{where}: {getattr(exc, 'problem', exc)}", file=path) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError("top level must be a mapping", file=path,
                         expected="key: value pairs", got=type(data).__name__)
    return data


def _retagged(base: dict, override: dict) -> bool:
    """A tagged block (``name:`` of a law, ``kind:`` of an experiment) switched to another
    choice is replaced whole: the old choice's parameters mean nothing to the new one."""
    return any(t in override and t in base and override[t] != base[t] for t in ("name", "kind"))


def _merge(base: dict, override: dict) -> dict:
    out = dict(base)
    for key, value in override.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict) \
                and not _retagged(out[key], value):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def resolve_mapping(path: str | Path, _chain: tuple = ()) -> tuple[dict, dict[str, Path]]:
    """Read ``path`` and everything it extends; return the merged mapping and, per top-level
    key path, the file that last set it (for error messages)."""
    path = Path(path).resolve()
    if path in _chain:
        cycle = " -> ".join(p.name for p in (*_chain, path))
        raise InputError(f"'extends' makes a cycle: {cycle}", file=path, key="extends")
    data = _read_yaml(path)
    parent = data.pop("extends", None)
    origins: dict[str, Path] = {}
    if parent is not None:
        if not isinstance(parent, str):
            raise InputError("wrong type", file=path, key="extends",
                             expected="a path to another scenario file", got=parent)
        parent_path = (path.parent / parent)
        if not parent_path.is_file():
            raise InputError(f"extended scenario '{parent}' not found", file=path, key="extends",
                             expected=f"an existing file relative to {path.parent}")
        base, origins = resolve_mapping(parent_path, (*_chain, path))
        data = _merge(base, data)
    for key_path in _key_paths(_read_yaml(path)):
        origins[key_path] = path
    return data, origins


def _key_paths(data: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in data.items():
        kp = f"{prefix}{k}"
        out.append(kp)
        if isinstance(v, dict):
            out.extend(_key_paths(v, kp + "."))
    return out


# --------------------------------------------------------------------------- public entry points
def load(path: str | Path, schema: type | None = None, overrides: dict | None = None):
    """Read, resolve ``extends:``, apply ``overrides`` (a nested mapping) and validate."""
    path = Path(path).resolve()
    data, origins = resolve_mapping(path)
    if overrides:
        data = _merge(data, overrides)
    ctx = Context(file=path, base_dir=path.parent, origins=origins)
    scenario = build(schema or Scenario, data, ctx)
    return scenario


def write_resolved(scenario: Any, run_dir: str | Path, source: str | Path | None = None) -> Path:
    """Write the fully resolved scenario (internal units, absolute paths) into ``run_dir``."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    out = run_dir / "scenario.resolved.yaml"
    header = ("# Resolved scenario: every value in internal units (mm, t, s, N, rad)\n"
              + (f"# from {source}\n" if source else ""))
    out.write_text(header + yaml.safe_dump(to_plain(scenario), sort_keys=False))
    return out

