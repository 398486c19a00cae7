"""What every stage shares: config access, catalog paths, output directories, logging."""

from __future__ import annotations

import logging
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Any

from omegaconf import DictConfig, OmegaConf

from pipeline.config import build
from pipeline.parallel import ParallelConfig

if TYPE_CHECKING:
    from pipeline.robots.config import RobotConfig

log = logging.getLogger("stages")

#: Arguments of every stage's ``@hydra.main``.
HYDRA = dict(config_path="../conf", config_name="config", version_base="1.3")


def plain(node: Any) -> Any:
    """A resolved plain-Python copy of a config node."""
    return OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node


def require_source(cfg: DictConfig) -> str:
    """The source this invocation works on (``+source=<name>`` / ``source=<name>``)."""
    if cfg.source is None or cfg.source not in cfg.sources:
        raise SystemExit(f"choose a source with source=<name>; configured sources: "
                         f"{sorted(cfg.sources)} (dataset={cfg.dataset})")
    return str(cfg.source)


def require_robot(cfg: DictConfig) -> str:
    """The robot this invocation works on (``robot_name=<name>``)."""
    if cfg.robot_name is None or cfg.robot_name not in cfg.robots:
        raise SystemExit(f"choose a robot with robot_name=<name>; configured robots: {sorted(cfg.robots)}")
    return str(cfg.robot_name)


def robot_config(cfg: DictConfig, name: str) -> RobotConfig:
    """The configured robot ``name`` (``robots.<name>``, resolved)."""
    from pipeline.robots.config import RobotConfig

    return build(RobotConfig, plain(cfg.robots[name]))


def dataset_path(cfg: DictConfig, name: str) -> Path:
    """Path of a catalog dataset."""
    return Path(str(cfg.catalog.datasets[name].path))


def partition(cfg: DictConfig, name: str, source: str) -> Path:
    """Hive partition ``<dataset path>/source=<source>`` of a catalog table."""
    return dataset_path(cfg, name) / f"source={source}"


def fresh_dir(path: Path) -> Path:
    """Create ``path`` and remove what an earlier (possibly interrupted) run left in it."""
    path.mkdir(parents=True, exist_ok=True)
    for old in list(path.glob("part-*.parquet")) + list(path.glob(".*.tmp")):
        old.unlink()
    return path


def remove_other_sources(root: Path, sources: set[str]) -> None:
    """Remove the ``source=<name>`` partitions under ``root`` (a directory one stage owns) whose
    source is not among ``sources``: what an earlier configuration left there."""
    for part in root.glob("source=*"):
        if part.name.removeprefix("source=") not in sources:
            log.info("removing %s: source %s is not configured", part, part.name.removeprefix("source="))
            shutil.rmtree(part)


def parallel_config(cfg: DictConfig) -> ParallelConfig:
    return build(ParallelConfig, plain(cfg.parallel))


def train_config(cfg: DictConfig):
    from pipeline.learning.config import TrainConfig

    return build(TrainConfig, plain(cfg.train))


def require_train_robot(cfg: DictConfig) -> str:
    """The robot this learning stage works on: one of ``train.robots``."""
    name = require_robot(cfg)
    if name not in cfg.train.robots:
        raise SystemExit(f"robot {name!r} is not trained by train={cfg.train.name}: {list(cfg.train.robots)}")
    return name


def test_sources(cfg: DictConfig) -> tuple[str, ...]:
    """The dataset profile's ``test_sources``: sources that are tracking test sets of their own,
    never trained on. Each must be a configured source (a typo or a removed source would
    otherwise leave the test set silently empty)."""
    names = tuple(sorted(cfg.get("test_sources") or ()))
    unknown = sorted(set(names) - set(cfg.sources))
    if unknown:
        raise SystemExit(f"test_sources {unknown} are not configured sources {sorted(cfg.sources)}: "
                         "take them out of test_sources too (e.g. ~test_sources or test_sources=[...])")
    return names


def robot_dir(cfg: DictConfig, dataset: str, robot: str) -> Path:
    """Partition ``<dataset path>/robot=<robot>`` of a catalog dataset."""
    return dataset_path(cfg, dataset) / f"robot={robot}"
