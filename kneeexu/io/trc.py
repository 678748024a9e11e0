"""TRC marker files (OpenSim / Motion Analysis text format).

Layout: ``PathFileType 4 (X/Y/Z) name``; a line of keys (DataRate CameraRate NumFrames NumMarkers
Units OrigDataRate OrigDataStartFrame OrigNumFrames) and a line of their values; ``Frame# Time m1
<tab><tab> m2 ...``; ``X1 Y1 Z1 X2 ...``; then tab-separated rows ``frame time x1 y1 z1 ...``.
Positions are converted to mm on read and from mm on write; time is in s; gaps are empty fields.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from kneeexu.errors import InputError
from kneeexu.io.markers import MarkerData, mm_per_unit

__all__ = ["MarkerData", "read_trc", "write_trc"]

_KEYS = ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units",
         "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"]


def _num(text: str, *, file, line: int, column: str) -> float:
    # Empty fields and 'nan' are gaps; anything else must be a number.
    t = text.strip()
    if t == "" or t.lower() == "nan":
        return math.nan
    try:
        return float(t)
    except ValueError:
        raise InputError(f"line {line}: non-numeric value in column '{column}'", file=file,
                         expected="a number, 'nan' or an empty field", got=t) from None


def read_trc(path) -> MarkerData:
    """Read a TRC file; positions returned in mm (file units mm, cm or m), time in s."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as e:
        raise InputError(f"cannot read TRC file: {e}", file=path) from None
    if len(lines) < 5:
        raise InputError(f"only {len(lines)} lines, too short for a TRC header", file=path,
                         expected="5 header lines then data rows")
    if not lines[0].startswith("PathFileType"):
        raise InputError("line 1: not a TRC file", file=path,
                         expected="'PathFileType 4 (X/Y/Z) ...'", got=lines[0][:40])
    keys = [k.strip() for k in lines[1].split("\t")]
    values = [v.strip() for v in lines[2].split("\t")]
    header = dict(zip(keys, values))
    for k in ("DataRate", "NumFrames", "NumMarkers", "Units"):
        if k not in header or header[k] == "":
            raise InputError(f"line 2-3: header key '{k}' missing or empty", file=path, key=k,
                             expected="the keys " + " ".join(_KEYS))
    try:
        rate = float(header["DataRate"])
        n_frames = int(float(header["NumFrames"]))
        n_markers = int(float(header["NumMarkers"]))
    except ValueError:
        raise InputError("line 3: DataRate, NumFrames and NumMarkers must be numbers", file=path,
                         got=lines[2]) from None
    scale = mm_per_unit(header["Units"], file=path, key="Units")

    # Marker names sit every third field after 'Frame#' and 'Time'; the blanks between are padding.
    name_fields = [f.strip() for f in lines[3].split("\t")]
    if len(name_fields) < 2 or name_fields[0] != "Frame#":
        raise InputError("line 4: expected 'Frame#<tab>Time<tab>marker names'", file=path,
                         got=lines[3][:40])
    names = [f for f in name_fields[2:] if f]
    if len(names) != n_markers:
        raise InputError(f"line 4: NumMarkers says {n_markers} but {len(names)} marker names",
                         file=path, key="NumMarkers", expected=str(n_markers), got=len(names))

    n_fields = 2 + 3 * n_markers
    columns = ["Frame#", "Time"] + [f"{n}.{a}" for n in names for a in "XYZ"]
    time, rows = [], []
    for lineno, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue  # blank lines (one usually follows the X1 Y1 Z1 line) carry no data
        fields = line.split("\t")
        # Some writers end rows with a tab; trailing empty extras are harmless, missing fields are not.
        while len(fields) > n_fields and fields[-1].strip() == "":
            fields.pop()
        if len(fields) != n_fields:
            raise InputError(f"line {lineno}: wrong number of fields", file=path,
                             expected=f"{n_fields} tab-separated fields", got=len(fields))
        vals = [_num(f, file=path, line=lineno, column=c) for f, c in zip(fields[1:], columns[1:])]
        if math.isnan(vals[0]):
            raise InputError(f"line {lineno}: missing time", file=path, expected="a time in s")
        time.append(vals[0])
        rows.append(vals[1:])
    if len(rows) != n_frames:
        raise InputError(f"NumFrames says {n_frames} but {len(rows)} rows", file=path,
                         key="NumFrames", expected=f"{n_frames} data rows", got=len(rows))
    positions = np.array(rows, dtype=float).reshape(len(rows), n_markers, 3) * scale
    try:
        return MarkerData(np.array(time, dtype=float), positions, names, rate)
    except ValueError as e:
        raise InputError(str(e), file=path) from None


def _fmt(v: float) -> str:
    # Gaps are written as empty fields, which OpenSim and Motion Analysis both read as missing.
    return "" if math.isnan(v) else f"{v:.10g}"


def write_trc(path, data: MarkerData, units: str = "mm") -> Path:
    """Write ``data`` (positions in mm) to a TRC file in ``units`` (mm, cm or m); returns the path."""
    path = Path(path)
    scale = mm_per_unit(units, key="units")
    n, m = len(data.time), len(data.names)
    out = [
        f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
        "\t".join(_KEYS),
        "\t".join(str(v) for v in (f"{data.rate:g}", f"{data.rate:g}", n, m, units.strip(),
                                   f"{data.rate:g}", 1, n)),
        "\t".join(["Frame#", "Time"] + [f"{name}\t\t" for name in data.names]),
        "\t".join(["", ""] + [f"{a}{i}" for i in range(1, m + 1) for a in "XYZ"]),
        "",
    ]
    flat = data.positions.reshape(n, 3 * m) / scale
    for i in range(n):
        out.append("\t".join([str(i + 1), f"{data.time[i]:.10g}"] + [_fmt(v) for v in flat[i]]))
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path
