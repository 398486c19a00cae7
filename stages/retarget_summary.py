"""Stage ``retarget_summary``: ``metrics/retarget_quality.json`` (path from the catalog),
``{robot: {method: {motion_fidelity, joint_feasibility, non_floating, non_penetration,
non_skating, mpjpe_cm, mpjpe_root_relative_cm, orientation_error_deg, joint_jerk, clips, frames,
frames_per_second_per_core}}}``: the per-chunk quality of every source aggregated (frame- or
contact-pair-weighted, see :mod:`pipeline.retarget.metrics`), and solver throughput on one core
(frames over solver seconds, each worker using one thread).
"""

from __future__ import annotations

import json

import hydra
from omegaconf import DictConfig

from pipeline.io import schema
from pipeline.io.parquet import read_partitioned, write_json
from pipeline.retarget.metrics import aggregate
from stages._common import HYDRA, dataset_path, log


def summarise(cfg: DictConfig, robots: list[str]) -> dict:
    out: dict = {}
    for robot in robots:
        root = dataset_path(cfg, "retarget_clip_metrics") / f"robot={robot}"
        table = read_partitioned(root, schema.RETARGET_METRICS).to_pandas()
        stats = json.loads((dataset_path(cfg, "retarget_stats") / f"robot={robot}" / "stats.json").read_text())
        seconds: dict[str, float] = {}
        frames: dict[str, int] = {}
        for entry in stats["sources"].values():
            for method, value in entry["seconds"].items():
                seconds[method] = seconds.get(method, 0.0) + value
                frames[method] = frames.get(method, 0) + entry["frames_by_method"][method]
        out[robot] = {}
        for method, rows in table.groupby("method", sort=True) if len(table) else []:
            figures = aggregate(rows.to_dict("records"))
            figures["frames_per_second_per_core"] = frames[method] / max(seconds[method], 1e-9)
            out[robot][method] = figures
    return out


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    summary = summarise(cfg, sorted(cfg.robots))
    out = dataset_path(cfg, "retarget_quality")
    write_json(out, summary)
    for robot, methods in summary.items():
        for method, f in methods.items():
            log.info("%s %-24s fidelity %5.1f feasibility %5.1f non-floating %5.1f non-penetration "
                     "%5.1f non-skating %5.1f mpjpe %.2f cm  %.0f frames/s/core", robot, method,
                     f["motion_fidelity"], f["joint_feasibility"], f["non_floating"],
                     f["non_penetration"], f["non_skating"], f["mpjpe_cm"], f["frames_per_second_per_core"])


if __name__ == "__main__":
    main()
