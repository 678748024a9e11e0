"""The validation engine: a mapping read from YAML -> frozen dataclasses, errors naming the key.

Rules, from dataclass field types and metadata:
- unknown keys, missing required keys, wrong types raise :class:`~kneeexu.errors.InputError`
  naming the file, the key path (``contact.tibiofemoral.stiffness``) and what was expected;
- ``metadata={"unit": "N/mm"}`` marks a quantity: a bare number is taken in internal units
  (mm, t, s, N), a string ``"0.5 N*s/mm"`` is converted; a unit of another dimension is an error;
- ``metadata={"positive": True}`` / ``{"nonnegative": True}`` / ``{"range": (lo, hi)}`` bound it;
- ``metadata={"exists": True}`` on a ``Path`` resolves it against the scenario file's folder and
  requires the file to exist; ``shared:<path>`` is a file in the shared measurements folder
  (``../shared/data`` or ``$KNEEEXU_SHARED_DATA``);
- a field typed with a :class:`LawChoice` subclass is a tagged block: ``law: <name>`` picks the
  parameter dataclass from the family's registry; an unknown name lists the known ones.

It knows no schema: :mod:`.schema` builds on it and :mod:`.reader` joins the two.
"""

from __future__ import annotations

import dataclasses
import difflib
import types
import typing
from pathlib import Path
from typing import Any, Literal


from ..errors import InputError
from ..paths import shared_data_dir
from ..units import parse_quantity

SHARED_PREFIX = "shared:"

# --------------------------------------------------------------------------- validation engine
class LawChoice:
    """Marker base for a tagged block. Subclasses set ``family``, ``tag`` and ``registry()``.

    ``{name: hertz, stiffness: ...}``: the ``tag`` key (``name`` unless changed) picks the
    dataclass from ``registry()``; the other keys are that dataclass's fields.
    """

    family: str = "law"
    tag: str = "name"

    @classmethod
    def registry(cls) -> dict[str, type]:
        raise NotImplementedError


@dataclasses.dataclass(frozen=True)
class Context:
    file: Path
    base_dir: Path
    origins: dict

    def file_for(self, key: str) -> Path:
        parts = key.split(".")
        for i in range(len(parts), 0, -1):
            p = self.origins.get(".".join(parts[:i]))
            if p is not None:
                return p
        return self.file


def _fail(ctx: Context, key: str, what: str, expected: str | None = None, got: Any = None):
    raise InputError(what, file=ctx.file_for(key), key=key or None, expected=expected, got=got)


def _type_name(tp) -> str:
    origin = typing.get_origin(tp)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    if origin in (tuple, list):
        return "a list"
    if origin is dict:
        return "a mapping of names to entries"
    return {float: "a number", int: "an integer", str: "a string", bool: "true or false",
            Path: "a file path"}.get(tp, getattr(tp, "__name__", str(tp)))


def _check_bounds(value: float, meta: dict, ctx: Context, key: str, raw: Any):
    if meta.get("positive") and not value > 0:
        _fail(ctx, key, "must be positive", "a value > 0", raw)
    if meta.get("nonnegative") and not value >= 0:
        _fail(ctx, key, "must not be negative", "a value >= 0", raw)
    if "range" in meta:
        lo, hi = meta["range"]
        if not (lo <= value <= hi):
            _fail(ctx, key, "out of range", f"a value in [{lo}, {hi}]", raw)
    if "range_open_hi" in meta:
        lo, hi = meta["range_open_hi"]
        if not (lo <= value < hi):
            _fail(ctx, key, "out of range", f"a value in [{lo}, {hi})", raw)


def _convert(tp, raw: Any, meta: dict, ctx: Context, key: str):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if raw is None:
            return None
        if len(args) == 1:
            return _convert(args[0], raw, meta, ctx, key)
        for a in args:
            try:
                return _convert(a, raw, meta, ctx, key)
            except InputError:
                continue
        _fail(ctx, key, "wrong type", " or ".join(_type_name(a) for a in args), raw)
    if raw is None:
        _fail(ctx, key, "a value is required here", _type_name(tp))
    if origin is Literal:
        choices = typing.get_args(tp)
        if raw not in choices:
            hint = difflib.get_close_matches(str(raw), [str(c) for c in choices], n=1)
            _fail(ctx, key, "unknown choice" + (f" (did you mean '{hint[0]}'?)" if hint else ""),
                  _type_name(tp), raw)
        return raw
    if isinstance(tp, type) and issubclass(tp, LawChoice):
        return _convert_law(tp, raw, ctx, key)
    if dataclasses.is_dataclass(tp):
        return build(tp, raw, ctx, key)
    if origin is dict:
        _, vt = typing.get_args(tp)
        if not isinstance(raw, dict):
            _fail(ctx, key, "wrong type", _type_name(tp), raw)
        return types.MappingProxyType(
            {str(k): _convert(vt, v, meta, ctx, f"{key}.{k}") for k, v in raw.items()})
    if origin in (tuple, list):
        args = typing.get_args(tp)
        if not isinstance(raw, (list, tuple)):
            _fail(ctx, key, "wrong type", _type_name(tp), raw)
        if len(args) == 2 and args[1] is Ellipsis:
            items = [_convert(args[0], v, meta, ctx, f"{key}[{i}]") for i, v in enumerate(raw)]
        else:
            if len(raw) != len(args):
                _fail(ctx, key, f"wrong length {len(raw)}", f"a list of {len(args)} entries", raw)
            items = [_convert(a, v, meta, ctx, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, raw))]
        if "length" in meta and len(items) != meta["length"]:
            _fail(ctx, key, f"wrong length {len(items)}", f"a list of {meta['length']} entries", raw)
        return tuple(items)
    if tp is bool:
        if not isinstance(raw, bool):
            _fail(ctx, key, "wrong type", "true or false", raw)
        return raw
    if tp is float:
        if "unit" in meta:
            value = parse_quantity(raw, meta["unit"], file=ctx.file_for(key), key=key)
        elif isinstance(raw, (int, float)) and not isinstance(raw, bool):
            value = float(raw)
        else:
            _fail(ctx, key, "wrong type", "a number", raw)
        _check_bounds(value, meta, ctx, key, raw)
        return value
    if tp is int:
        if not isinstance(raw, int) or isinstance(raw, bool):
            _fail(ctx, key, "wrong type", "an integer", raw)
        _check_bounds(raw, meta, ctx, key, raw)
        return raw
    if tp is str:
        if not isinstance(raw, str):
            _fail(ctx, key, "wrong type", "a string", raw)
        return raw
    if tp is Path:
        if not isinstance(raw, str):
            _fail(ctx, key, "wrong type", "a file path (string)", raw)
        if raw.startswith(SHARED_PREFIX):   # the public measurements folder (kneeexu.paths)
            p = shared_data_dir() / raw[len(SHARED_PREFIX):]
        else:
            p = Path(raw).expanduser()
            p = p if p.is_absolute() else (ctx.file_for(key).parent / p)
        p = p.resolve()
        if meta.get("exists") and not p.exists():
            _fail(ctx, key, f"file not found: {p}", "an existing file (relative paths start at the "
                  "scenario file's folder)", raw)
        return p
    raise TypeError(f"scenario schema uses unsupported type {tp!r} at {key}")


def _convert_law(tp: type[LawChoice], raw: Any, ctx: Context, key: str):
    if not isinstance(raw, dict):
        _fail(ctx, key, "wrong type", f"a mapping with 'law:' naming a {tp.family} law", raw)
    registry = tp.registry()
    name = raw.get(tp.tag)
    if name is None:
        _fail(ctx, f"{key}.{tp.tag}", "missing key", "one of " + ", ".join(sorted(registry)))
    if name not in registry:
        hint = difflib.get_close_matches(str(name), list(registry), n=1)
        _fail(ctx, f"{key}.{tp.tag}", f"unknown {tp.family}"
              + (f" (did you mean '{hint[0]}'?)" if hint else ""),
              "one of " + ", ".join(sorted(registry)), name)
    params = {k: v for k, v in raw.items() if k != tp.tag}
    return build(registry[name], params, ctx, key)


def build(cls, raw: Any, ctx: Context, key: str = ""):
    """Validate mapping ``raw`` into dataclass ``cls`` (recursively)."""
    if not isinstance(raw, dict):
        _fail(ctx, key, "wrong type", "a mapping", raw)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for k in raw:
        if k not in fields:
            hint = difflib.get_close_matches(str(k), list(fields), n=1)
            kp = f"{key}.{k}" if key else str(k)
            _fail(ctx, kp, "unknown key" + (f" (did you mean '{hint[0]}'?)" if hint else ""),
                  "one of " + ", ".join(fields))
    values = {}
    # Fields whose unit names another field ("N/mm^{exponent}") are read after the others.
    ordered = sorted(fields.items(), key=lambda kv: "{" in str(kv[1].metadata.get("unit", "")))
    for name, f in ordered:
        kp = f"{key}.{name}" if key else name
        meta = dict(f.metadata)
        if "{" in str(meta.get("unit", "")):
            known = {k: v for k, v in values.items()}
            for other in fields.values():
                if other.name not in known and other.default is not dataclasses.MISSING:
                    known[other.name] = other.default
            try:
                meta["unit"] = meta["unit"].format(**{k: repr(v) if isinstance(v, float) else v
                                                      for k, v in known.items()})
            except KeyError as exc:
                _fail(ctx, kp, f"its unit depends on key {exc} which is missing")
        if name in raw:
            values[name] = _convert(hints[name], raw[name], meta, ctx, kp)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            _fail(ctx, kp, "missing key", _type_name(hints[name]))
    try:
        obj = cls(**values)
    except InputError as exc:
        # A dataclass's own check knows the field, not the file: add the file and key path.
        if exc.file is not None:
            raise
        sub = f"{key}.{exc.key}" if key and exc.key else (exc.key or key)
        what = str(exc).split(" (expected ")[0]
        if exc.key and what.startswith(f"key '{exc.key}': "):
            what = what[len(f"key '{exc.key}': "):]
        raise InputError(what, file=ctx.file_for(sub), key=sub or None, expected=exc.expected,
                         got=exc.got) from None
    except (ValueError, TypeError) as exc:
        _fail(ctx, key, str(exc))
    check = getattr(obj, "validate", None)
    if callable(check):
        try:
            check()
        except InputError as exc:
            raise InputError(str(exc.args[0]) if exc.args else "invalid",
                             file=ctx.file_for(key), key=key or None) from None
    return obj


def _tag_of(cls: type) -> tuple[str, str] | None:
    stack = list(LawChoice.__subclasses__())
    while stack:
        choice = stack.pop()
        stack.extend(choice.__subclasses__())
        for name, member in choice.registry().items():
            if member is cls:
                return choice.tag, name
    return None


def to_plain(obj: Any) -> Any:
    """A validated object back to plain YAML-able data (internal units, absolute paths)."""
    if dataclasses.is_dataclass(obj):
        out = {}
        tagged = _tag_of(type(obj))
        if tagged is not None:
            out[tagged[0]] = tagged[1]
        for f in dataclasses.fields(obj):
            out[f.name] = to_plain(getattr(obj, f.name))
        return out
    if isinstance(obj, (dict, types.MappingProxyType)):
        return {k: to_plain(v) for k, v in obj.items()}
    if isinstance(obj, (tuple, list)):
        return [to_plain(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "tolist"):
        return obj.tolist()
    return obj
