"""Where the project, its generated geometry and the shared real data live."""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent


def shared_data_dir() -> Path:
    """The public measurements folder: ``$KNEEEXU_SHARED_DATA`` or ``<project>/../shared/data``."""
    env = os.environ.get("KNEEEXU_SHARED_DATA")
    return Path(env) if env else (PROJECT_ROOT.parent / "shared" / "data")


def jam_knee_dir() -> Path:
    return shared_data_dir() / "jam_healthy_knee"


def geometry_dir() -> Path:
    return PROJECT_ROOT / "geometry"


def results_dir() -> Path:
    env = os.environ.get("KNEEEXU_RESULTS")
    return Path(env) if env else PROJECT_ROOT / "results"


def cache_dir() -> Path:
    """Disk cache for derived data (signed-distance fields), keyed by content hashes."""
    env = os.environ.get("KNEEEXU_CACHE")
    return Path(env) if env else PROJECT_ROOT / ".cache"
