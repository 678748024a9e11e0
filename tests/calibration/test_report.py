"""l0 table (CSV, markdown), convergence plot and method comparison."""

from __future__ import annotations

import csv

import pytest

from kneeexu.calibration import (calibrate, compare_methods_markdown, plot_convergence,
                                 write_l0_table)
from kneeexu.errors import InputError

from .toys import EPS1, K, PrescribedPath

IMAGING = {"ACL": 32.0, "MCL": 36.0, "PCL": 33.0}  # mm, also the starting l0
CONDYLE = 80.0  # mm


@pytest.fixture(scope="module")
def results():
    return {m: calibrate(PrescribedPath(), IMAGING, K, EPS1, method=m, progress=None)
            for m in ("source_rule", "force_law", "illinois")}


def test_l0_table_csv_and_markdown(tmp_path, results):
    r = results["force_law"]
    csv_path, md_path = write_l0_table(tmp_path / "l0_table", r, IMAGING, CONDYLE)
    assert csv_path.name == "l0_table.csv" and md_path.name == "l0_table.md"
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["bundle", "imaging_length [mm]", "l0 [mm]", "l0/condyle_width [1]",
                       "peak_force_final [N]", "peak_length_final [mm]"]
    by_bundle = {row[0]: [float(v) for v in row[1:]] for row in rows[1:]}
    assert set(by_bundle) == set(IMAGING)
    for b, (img, l0, ratio, force, length) in by_bundle.items():
        assert img == IMAGING[b]
        assert l0 == pytest.approx(r.l0[b], rel=1e-8)
        assert ratio == pytest.approx(r.l0[b] / CONDYLE, rel=1e-8)
        assert force == pytest.approx(r.final.peak_force[b], rel=1e-8, abs=1e-9)
        assert length == pytest.approx(r.final.peak_length[b], rel=1e-8)
    md = md_path.read_text()
    assert "force_law" in md and "simulations: 2" in md and "iterations (l0 updates): 1" in md
    assert "converged: yes" in md
    acl = next(line for line in md.splitlines() if line.startswith("| ACL |"))
    cells = [c.strip() for c in acl.strip("|").split("|")]
    assert cells == ["ACL", "32.00", f"{r.l0['ACL']:.2f}", f"{32.0 / CONDYLE:.3f}",
                     f"{r.l0['ACL'] / CONDYLE:.3f}", "45.0"]


def test_l0_table_input_errors(tmp_path, results):
    with pytest.raises(InputError, match="PCL"):
        write_l0_table(tmp_path / "t", results["force_law"], {"ACL": 1.0, "MCL": 1.0}, CONDYLE)
    with pytest.raises(InputError, match="condyle"):
        write_l0_table(tmp_path / "t", results["force_law"], IMAGING, 0.0)


def test_convergence_plot_written(tmp_path, results):
    for m, r in results.items():
        p = plot_convergence(tmp_path / f"conv_{m}.png", r, 50.0)
        assert p.is_file() and p.stat().st_size > 1000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_methods_markdown(results):
    md = compare_methods_markdown(results)
    lines = md.strip().splitlines()
    assert len(lines) == 2 + len(results)
    row = next(line for line in lines if line.startswith("| force_law |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    r = results["force_law"]
    assert cells[:3] == ["force_law", "1", "2"] and cells[4] == "yes"
    assert float(cells[5]) == pytest.approx(r.final.max_force, abs=0.01)
    assert "| source_rule |" in md and "| illinois |" in md
