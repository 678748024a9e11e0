"""Scenario files, the only configuration path: :mod:`.reader` reads YAML and resolves
``extends:``, :mod:`.validate` turns mappings into frozen dataclasses, :mod:`.schema` says what a
scenario may hold. The dependency runs one way: reader -> schema -> validate."""

from .reader import load, resolve_mapping, write_resolved
from .validate import LawChoice, build, to_plain

__all__ = ["LawChoice", "build", "load", "resolve_mapping", "to_plain", "write_resolved"]
