"""Stage ``tracking_summary``: ``metrics/tracking.json`` (path from the catalog),
``{robot: {policy: {test_set: {threshold: {total, stationary, angular, vertical, horizontal}}}}}``:
the success rates (percent of clips; ``null`` where a category has no clips) of every trained
robot, from each robot's ``tracking_stats/robot=<robot>/summary.json``."""

from __future__ import annotations

import json

import hydra
from omegaconf import DictConfig

from pipeline.io.parquet import write_json
from stages._common import HYDRA, dataset_path, log, robot_dir


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    out = {robot: json.loads((robot_dir(cfg, "tracking_stats", robot) / "summary.json").read_text())
           for robot in sorted(cfg.train.robots)}
    write_json(dataset_path(cfg, "tracking_metrics"), out)
    for robot, policies in out.items():
        for policy, sets in policies.items():
            for test_set, rates in sets.items():
                log.info("%s %-9s %-12s %s", robot, policy, test_set, {d: r["total"] for d, r in rates.items()})


if __name__ == "__main__":
    main()
