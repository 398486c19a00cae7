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


def matched_targets(robot, points):
    """The keypoint and bone targets (fields of ``pipeline.retarget.targets.Targets``) that robot
    points (T, P, 3) match exactly."""
    return {"keypoints": points[:, robot.keypoint_points],
            "bones": points[:, robot.bone_points[:, 1]] - points[:, robot.bone_points[:, 0]]}


def pytest_report_header(config: pytest.Config) -> str:
    return f"shared data: {SHARED}"


#: The longest tests (about 3.5, 3 and 1.5 minutes on 2 cores). ``make test`` runs two workers
#: that take tests in collection order, two each at the start (``--dist load --maxschedchunk
#: 1``): these go first, one to each worker, so that no worker is left with all of them.
LONGEST = ("tests/test_dvc_pipeline.py::test_one_line_switch_to_the_real_samples",
           "tests/test_dvc_pipeline.py::test_a_threshold_change_reruns_only_what_it_affects",
           "tests/test_learning.py::test_the_teacher_learns_to_stand_with_the_robots_own_servos")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """The :data:`LONGEST` tests first, each followed by one short test (a worker's first two),
    the others in their usual order."""
    longest = [item for name in LONGEST for item in items if item.nodeid == name]
    rest = [item for item in items if item not in longest]
    order: list[pytest.Item] = []
    for item in longest:
        order += [item] + rest[:1]
        rest = rest[1:]
    items[:] = order + rest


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
