"""User-facing errors: one clear message naming the file, the key path and what was expected."""

from __future__ import annotations


class KneeexuError(Exception):
    """Base class of errors caused by user input (files, scenario values), not by bugs."""


class InputError(KneeexuError, ValueError):
    """Bad input: names where (file, key path or column) and what was expected."""

    def __init__(self, what: str, *, file: str | None = None, key: str | None = None,
                 expected: str | None = None, got: object = None):
        self.file = None if file is None else str(file)
        self.key = key
        self.expected = expected
        self.got = got
        parts = []
        if self.file:
            parts.append(self.file)
        if key:
            parts.append(f"key '{key}'")
        where = ": ".join(parts)
        msg = f"{where}: {what}" if where else what
        if expected is not None:
            msg += f" (expected {expected}"
            msg += f", got {got!r})" if got is not None else ")"
        super().__init__(msg)


class GeometryError(InputError):
    """A mesh cannot be used as asked (open where a volume is needed, empty, non-manifold...)."""
