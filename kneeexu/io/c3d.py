"""C3D marker files via ezc3d.

On read, points are converted to mm using POINT:UNITS, the rate comes from POINT:RATE [Hz] and
time [s] is (first_frame + i) / rate. A point is a gap (NaN) when its residual is negative or all
its coordinates are exactly zero -- both are how C3D writers flag an unseen marker.
On write, points are stored in mm; a point with any NaN coordinate is a gap, written as zero
coordinates with residual -1.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kneeexu.errors import InputError
from kneeexu.io.markers import MarkerData, mm_per_unit

__all__ = ["read_c3d", "write_c3d"]


def _param(c3d, group: str, name: str, *, file):
    try:
        return c3d["parameters"][group][name]["value"]
    except KeyError:
        raise InputError("parameter missing", file=file, key=f"{group}:{name}") from None


def read_c3d(path) -> MarkerData:
    """Read a C3D file's points as MarkerData (positions in mm, time in s, rate in Hz)."""
    import ezc3d  # imported here so the package does not need ezc3d unless C3D is used

    path = Path(path)
    if not path.is_file():
        raise InputError("no such C3D file", file=path)
    try:
        c3d = ezc3d.c3d(str(path))
    except (OSError, RuntimeError) as e:
        raise InputError(f"not a readable C3D file: {e}", file=path) from None
    rate_v = np.atleast_1d(_param(c3d, "POINT", "RATE", file=path))
    if rate_v.size == 0 or not float(rate_v[0]) > 0:
        raise InputError("invalid point rate", file=path, key="POINT:RATE",
                         expected="a positive rate in Hz", got=rate_v.tolist())
    rate = float(rate_v[0])
    units_v = list(_param(c3d, "POINT", "UNITS", file=path))
    # C3D files without units are, by the standard's default, in mm.
    scale = mm_per_unit(units_v[0] if units_v and str(units_v[0]).strip() else "mm",
                        file=path, key="POINT:UNITS")
    names = [str(n).strip() for n in _param(c3d, "POINT", "LABELS", file=path)]
    pts = np.asarray(c3d["data"]["points"], dtype=float)  # (4, M, N)
    if pts.shape[1] != len(names):
        raise InputError("POINT:LABELS does not match the number of points", file=path,
                         key="POINT:LABELS", expected=f"{pts.shape[1]} labels", got=len(names))
    xyz = np.transpose(pts[:3], (2, 1, 0)).copy()  # (N, M, 3)
    res = np.asarray(c3d["data"]["meta_points"]["residuals"], dtype=float)
    gap = np.all(xyz == 0.0, axis=2)
    if res.size:
        gap |= res[0].T < 0
    xyz[gap] = np.nan
    n = xyz.shape[0]
    first = int(c3d["header"]["points"]["first_frame"])
    time = (first + np.arange(n)) / rate
    try:
        return MarkerData(time, xyz * scale, names, rate)
    except ValueError as e:
        raise InputError(str(e), file=path) from None


def write_c3d(path, data: MarkerData) -> Path:
    """Write MarkerData to a C3D file (points in mm, POINT:RATE = data.rate); returns the path.

    C3D stores no time column, so ``data.time`` must be uniform at ``data.rate`` and start on a
    whole frame (time[0] * rate an integer >= 0); otherwise InputError.
    """
    import ezc3d

    path = Path(path)
    n, m = len(data.time), len(data.names)
    first = data.time[0] * data.rate if n else 0.0
    expected = (round(first) + np.arange(n)) / data.rate
    if round(first) < 0 or not np.allclose(data.time, expected, rtol=0, atol=1e-6 / data.rate + 1e-9):
        raise InputError("time cannot be stored in C3D", file=path, key="time",
                         expected=f"uniform samples at {data.rate:g} Hz starting on a whole frame")
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [data.rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(data.names)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    pts = np.ones((4, m, n))
    pts[:3] = np.transpose(data.positions, (2, 1, 0))
    gaps = data.gaps().T  # (M, N)
    pts[:3, gaps] = 0.0  # the C3D convention for a gap is zero coordinates and residual -1
    c3d["data"]["points"] = pts
    c3d["data"]["meta_points"]["residuals"] = np.where(gaps, -1.0, 0.0)[np.newaxis]
    c3d["header"]["points"]["first_frame"] = int(round(first))
    c3d.write(str(path))
    return path
