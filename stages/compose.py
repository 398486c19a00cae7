"""Write ``params.yaml``: the Hydra composition of ``conf/`` (plus overrides), exactly as
``dvc exp run`` composes it (DVC's Hydra integration is enabled in ``.dvc/config``).

``dvc repro`` reads the committed ``params.yaml``; after editing ``conf/`` either run
``dvc exp run`` (which recomposes it) or ``python -m stages.compose [overrides] && dvc repro``.
A test keeps the committed file equal to the composition of ``conf/`` without overrides.
A composition that leaves a robot's ``mjcf`` or ``model_dir`` unset is refused, naming the robot:
``dvc.yaml``'s stages depend on both, and DVC fails every command on a null path with nothing
but "unexpected error". ``--check`` refuses or accepts without writing: ``make exp`` and ``make
shared``, where DVC composes the parameters itself, run it first with their overrides, ``make
queue`` without (a sweep's values are not one composition).
"""

from __future__ import annotations

import sys
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline.config import compose

ROOT = Path(__file__).resolve().parents[1]


#: The paths of a robot that ``dvc.yaml``'s stages depend on, and what each is.
ROBOT_PATHS = {"mjcf": "its MJCF file", "model_dir": "the folder of its MJCF and every file it loads"}


def composed_params(overrides: list[str]) -> str:
    """The YAML text DVC writes for these Hydra overrides (DVC dumps the resolved composition
    with ``OmegaConf.to_yaml``)."""
    return OmegaConf.to_yaml(compose(overrides))


def missing_robot_paths(cfg: DictConfig) -> list[str]:
    """A sentence for each robot path of :data:`ROBOT_PATHS` the composition leaves unset: DVC
    cannot depend on a null path, and fails every command with an unexpected error then."""
    return [f"robot {name}: `{key}` is not set, and the DVC stages depend on it ({what}): set "
            f"robots.{name}.{key} (in the robot's file in conf/robot/; for a robot_descriptions module, "
            f"download it first and give its files)"
            for name, robot in cfg.robots.items() for key, what in ROBOT_PATHS.items() if robot.get(key) is None]


def main(argv: list[str]) -> None:
    """``[--check] [overrides]``: refuse a composition with a robot path unset
    (:func:`missing_robot_paths`), else write ``params.yaml`` (with ``--check``, nothing)."""
    overrides = [arg for arg in argv if arg != "--check"]
    cfg = compose(overrides)
    problems = missing_robot_paths(cfg)
    if problems:
        sys.exit("\n".join(problems))
    if "--check" not in argv:
        (ROOT / "params.yaml").write_text(OmegaConf.to_yaml(cfg), encoding="utf-8")


if __name__ == "__main__":
    main(sys.argv[1:])
