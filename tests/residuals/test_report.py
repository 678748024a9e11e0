"""Residual report files exist and name every channel."""

import csv

import numpy as np

from kneeexu.residuals import Series, compare
from kneeexu.residuals.report import metrics_table, plot_channels, write_metrics_csv


def _results():
    t = np.linspace(0, 2, 201)
    pred = {"flexion_angle": Series("f", "rad", t, 0.5 * np.sin(np.pi * t) + 0.01),
            "medial_force": Series("m", "N", t, 300 + 50 * t), "extra": Series("e", "mm", t, t)}
    meas = {"flexion_angle": Series("f", "deg", t, np.degrees(0.5 * np.sin(np.pi * t))),
            "medial_force": Series("m", "N", t, 310 + 50 * t)}
    return compare(pred, meas)


def test_plot_png_written(tmp_path):
    p = plot_channels(tmp_path / "res.png", _results(), {"medial_force": "kN"})
    data = p.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_markdown_table_names_channels_and_missing():
    md = metrics_table(_results())
    assert "| flexion_angle | deg |" in md and "| medial_force | N |" in md
    assert "no measurement: extra" in md
    assert "-10" in md  # force bias −10 N


def test_csv_rows_in_display_units(tmp_path):
    p = write_metrics_csv(tmp_path / "m.csv", _results(), {"flexion_angle": "rad"})
    rows = list(csv.DictReader(open(p)))
    by = {r["name"]: r for r in rows}
    assert set(by) == {"flexion_angle", "medial_force"}
    assert by["flexion_angle"]["unit"] == "rad"
    assert float(by["flexion_angle"]["bias"]) == np.float64(0.01).round(6)
    assert float(by["medial_force"]["rms"]) == 10.0
