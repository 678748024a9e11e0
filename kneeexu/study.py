"""What every scenario script shares: start a run folder and a command line that reports user
mistakes as one clear line instead of a traceback."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import scenario
from .errors import KneeexuError
from .results import new_run_dir


def start_run(path: Path, overrides: dict | None, run: str | None, root: Path | None, progress):
    """Validate the scenario, make ``results/<scenario>/<run>/`` and write the resolved scenario
    into it first, so even a failed run says exactly what it ran."""
    sc = scenario.load(path, overrides=overrides)
    run_dir = new_run_dir(sc.name, run, root)
    scenario.write_resolved(sc, run_dir, source=path)
    progress(f"{sc.name}: knee '{sc.geometry.knee}' -> {run_dir}")
    return sc, run_dir


def cli(main, default: Path, description: str, argv=None) -> int:
    """``script.py [scenario.yaml] [--run NAME]``; exit code 2 with the message on bad input."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("scenario", nargs="?", type=Path, default=default)
    ap.add_argument("--run", default=None, help="run folder name (default: a timestamp)")
    args = ap.parse_args(argv)
    try:
        main(args.scenario, args.run)
    except KneeexuError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0
