"""Shared fixtures. Real sample data lives outside the repository, in ``$PHUMA_SHARED``
(default ``../shared`` relative to the repository root); tests read it there and never copy it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pipeline.readers.options import ReadOptions
from pipeline.readers.skeleton_map import load_skeleton_maps

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("PHUMA_SHARED", ROOT.parent / "shared")).resolve()
MOTIONS = SHARED / "motions"


def pytest_report_header(config: pytest.Config) -> str:
    return f"shared data: {SHARED}"


@pytest.fixture(scope="session")
def motions_dir() -> Path:
    if not MOTIONS.is_dir():
        raise FileNotFoundError(f"sample motions not found at {MOTIONS}: set PHUMA_SHARED")
    return MOTIONS


@pytest.fixture(scope="session")
def skeleton_maps():
    return load_skeleton_maps([ROOT / "conf" / "skeletons"])


@pytest.fixture()
def options(skeleton_maps) -> ReadOptions:
    return ReadOptions(skeleton_maps=skeleton_maps)
