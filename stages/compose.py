"""Write ``params.yaml``: the Hydra composition of ``conf/`` (plus overrides), exactly as
``dvc exp run`` composes it (DVC's Hydra integration is enabled in ``.dvc/config``).

``dvc repro`` reads the committed ``params.yaml``; after editing ``conf/`` either run
``dvc exp run`` (which recomposes it) or ``python -m stages.compose [overrides] && dvc repro``.
A test keeps the committed file equal to the composition of ``conf/`` without overrides.
"""

from __future__ import annotations

import sys
from pathlib import Path

from omegaconf import OmegaConf

from pipeline.config import compose

ROOT = Path(__file__).resolve().parents[1]


def composed_params(overrides: list[str]) -> str:
    """The YAML text DVC writes for these Hydra overrides (DVC dumps the resolved composition
    with ``OmegaConf.to_yaml``)."""
    return OmegaConf.to_yaml(compose(overrides))


def main(argv: list[str]) -> None:
    (ROOT / "params.yaml").write_text(composed_params(argv), encoding="utf-8")


if __name__ == "__main__":
    main(sys.argv[1:])
