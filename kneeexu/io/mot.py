"""OpenSim .mot / .sto tables.

Layout: header lines (``key=value``, or old-style ``key value``; the first line may be a bare name)
ending with ``endheader``; then a line of column names starting with ``time``; then rows, tab or
whitespace separated. Time is in s; other columns keep the file's units (angles in degrees when
``inDegrees=yes``). ``nRows``/``nColumns`` (or old-style ``datarows``/``datacolumns``) are checked
against the data when present.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kneeexu.errors import InputError

__all__ = ["Table", "read_mot", "write_mot"]

# Keys that write_mot computes itself, so stale copies in Table.header are not written twice.
_COMPUTED = {"name", "version", "nrows", "ncolumns", "datarows", "datacolumns", "indegrees"}


@dataclass
class Table:
    """A time series table: time (N,) [s]; columns name -> (N,) array; in_degrees None if unknown."""

    time: np.ndarray
    columns: dict[str, np.ndarray]
    in_degrees: bool | None = None
    header: dict[str, str] = field(default_factory=dict)

    def __post_init__(self):
        self.time = np.asarray(self.time, dtype=float)
        if self.time.ndim != 1:
            raise ValueError(f"time must be 1-D, got shape {self.time.shape}")
        self.columns = {str(k): np.asarray(v, dtype=float) for k, v in self.columns.items()}
        if "time" in self.columns:
            raise ValueError("'time' is held in Table.time, not in columns")
        for k, v in self.columns.items():
            if v.shape != self.time.shape:
                raise ValueError(f"column '{k}' has shape {v.shape}, expected {self.time.shape}")

    def column(self, name: str) -> np.ndarray:
        """Values of column ``name``; KeyError lists the available columns."""
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(f"no column named '{name}'; available: {', '.join(self.columns)}") from None


def _split(line: str) -> list[str]:
    # OpenSim writes tabs; older .mot files pad with spaces. Tabs allow empty fields (gaps).
    if "\t" in line:
        return [f.strip() for f in line.split("\t")]
    return line.split()


def _count(header: dict, keys: tuple[str, ...], *, file) -> tuple[str, int] | None:
    for k, v in header.items():
        if k.lower() in keys:
            try:
                return k, int(v)
            except ValueError:
                raise InputError("not an integer", file=file, key=k, got=v) from None
    return None


def read_mot(path, *, strict: bool = True) -> Table:
    """Read an OpenSim .mot or .sto file into a Table (time in s, columns in file units).

    With ``strict`` (default) a header nRows/nColumns that disagrees with the data is an
    InputError; ``strict=False`` trusts the data instead (some OpenSim outputs carry stale counts).
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as e:
        raise InputError(f"cannot read file: {e}", file=path) from None
    end = next((i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader"), None)
    if end is None:
        raise InputError("missing 'endheader' line", file=path,
                         expected="a header block ending with 'endheader'")
    header: dict[str, str] = {}
    for i, raw in enumerate(lines[:end]):
        ln = raw.strip()
        if not ln:
            continue
        if "=" in ln:
            k, v = ln.split("=", 1)
        elif len(ln.split(None, 1)) == 2:
            k, v = ln.split(None, 1)
        elif i == 0:
            k, v = "name", ln  # OpenSim's first header line is the table's name
        else:
            k, v = ln, ""  # a bare flag such as 'wrap'
        header[k.strip()] = v.strip()

    in_degrees = None
    for k, v in header.items():
        if k.lower() == "indegrees":
            if v.lower() not in ("yes", "no"):
                raise InputError("bad inDegrees value", file=path, key=k, expected="yes or no", got=v)
            in_degrees = v.lower() == "yes"

    body = [(i + 1, ln) for i, ln in enumerate(lines[end + 1:], start=end + 1) if ln.strip()]
    if not body:
        raise InputError(f"line {end + 2}: no column-name line after 'endheader'", file=path,
                         expected="'time' then column names")
    name_line, names = body[0][0], _split(body[0][1])
    while names and names[-1] == "":
        names.pop()  # OpenSim often ends the name line with a tab
    if "" in names:
        raise InputError(f"line {name_line}: empty column name at position {names.index('') + 1}",
                         file=path, expected="a name for every column")
    if names[0].lower() != "time":
        raise InputError(f"line {name_line}: first column must be 'time'", file=path,
                         expected="'time'", got=names[0])
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"line {name_line}: repeated column names {dup}", file=path)

    ncols = len(names)
    data = np.empty((len(body) - 1, ncols))
    for r, (lineno, ln) in enumerate(body[1:]):
        fields = _split(ln)
        while len(fields) > ncols and fields[-1] == "":
            fields.pop()  # a trailing tab is not a column
        if len(fields) != ncols:
            raise InputError(f"line {lineno}: wrong number of fields", file=path,
                             expected=f"{ncols} fields", got=len(fields))
        for c, f in enumerate(fields):
            try:
                data[r, c] = math.nan if f == "" else float(f)
            except ValueError:
                raise InputError(f"line {lineno}: non-numeric value in column '{names[c]}' "
                                 f"row {r + 1}", file=path, key=names[c], got=f) from None

    for keys, actual, what in ((("nrows", "datarows"), data.shape[0], "rows"),
                               (("ncolumns", "datacolumns"), ncols, "columns")):
        found = _count(header, keys, file=path)
        if strict and found and found[1] != actual:
            raise InputError(f"{found[0]} says {found[1]} but the file has {actual} {what}",
                             file=path, key=found[0], expected=str(found[1]), got=actual)
    if np.isnan(data[:, 0]).any():
        raise InputError("missing value in column 'time'", file=path, key="time")
    return Table(data[:, 0].copy(), {n: data[:, c].copy() for c, n in enumerate(names) if c},
                 in_degrees, header)


def write_mot(path, table: Table) -> Path:
    """Write a Table as an OpenSim .mot/.sto (version=1, tab separated, NaN for gaps)."""
    path = Path(path)
    n = len(table.time)
    out = [table.header.get("name", path.stem), "version=1", f"nRows={n}",
           f"nColumns={len(table.columns) + 1}"]
    if table.in_degrees is not None:
        out.append(f"inDegrees={'yes' if table.in_degrees else 'no'}")
    out += [f"{k}={v}" if v else k for k, v in table.header.items() if k.lower() not in _COMPUTED]
    out += ["endheader", "\t".join(["time", *table.columns])]
    cols = [table.time, *table.columns.values()]
    for i in range(n):
        out.append("\t".join("NaN" if math.isnan(c[i]) else f"{c[i]:.12g}" for c in cols))
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path
