"""Export the retargeted dataset in the PHUMA release layout (see :mod:`pipeline.retarget.export`).

``python -m stages.export_phuma +out=phuma_export [robot_name=g1] [source=synthetic]``
"""

from __future__ import annotations

import hydra
import pandas as pd
from omegaconf import DictConfig

from pipeline.retarget.export import export_phuma
from stages._common import HYDRA, dataset_path, log


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    filters = [(k, "=", cfg[v]) for k, v in (("robot", "robot_name"), ("source", "source")) if cfg[v]]
    table = pd.read_parquet(dataset_path(cfg, "retargeted"), filters=filters or None)
    out = cfg.get("out") or "phuma_export"
    files = export_phuma(table, out)
    log.info("wrote %d PHUMA files under %s", len(files), out)


if __name__ == "__main__":
    main()
