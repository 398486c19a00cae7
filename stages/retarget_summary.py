"""Stage ``retarget_summary``: ``metrics/retarget_quality.json`` (path from the catalog), per
robot:

* ``methods``: ``{method: figures}`` for every evaluated method (the rows of the paper's Table 2)
  on the **same** chunks: those every method was run on (``compared_chunks``), a method's
  failures counted (:func:`pipeline.retarget.metrics.aggregate`);
* ``dataset``: the dataset method's figures over every chunk of the dataset.

Figures: the paper's metrics (headline), the same foot metrics on the independent planted labels
(``*_planted``), non-skating over every contact frame, MPJPE, orientation error, jerk, clips,
failed clips and frames, aggregated over the configured sources (frame- or pair-weighted, see
:mod:`pipeline.retarget.metrics`), and the mean position error of each keypoint and angle of
each bone (``keypoint_error_cm``, ``bone_angle_deg``, by name, :func:`pipeline.retarget.metrics.part_names`;
the file lists names alphabetically: which correspondences the mean errors and motion fidelity
suffer from on a new robot). Solver speed is not here: it changes from run to run, so
each ``retarget@<robot>`` keeps it in ``timings/retarget-<robot>.json``.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from pipeline.io import schema
from pipeline.io.parquet import read_partitioned, write_json
from pipeline.retarget.metrics import aggregate, name_parts, part_names
from stages._common import HYDRA, dataset_path, log, robot_config, robot_dir


def summarise(cfg: DictConfig, robots: list[str]) -> dict:
    out: dict = {}
    for robot in robots:
        table = read_partitioned(robot_dir(cfg, "retarget_clip_metrics", robot), schema.RETARGET_METRICS,
                                 sources=cfg.sources).to_pandas()
        methods = sorted(set(table.method)) if len(table) else []
        per_chunk = table.groupby("chunk_id").method.nunique() if len(table) else None
        common = set(per_chunk.index[per_chunk == len(methods)]) if len(table) else set()
        compared = table[table.chunk_id.isin(common)]
        dataset = table[table.method == cfg.retarget.method]
        names = part_names(robot_config(cfg, robot))
        out[robot] = {
            "compared_chunks": len(common),
            "methods": {m: name_parts(aggregate(rows.to_dict("records")), names)
                        for m, rows in compared.groupby("method", sort=True)},
            "dataset": name_parts(aggregate(dataset.to_dict("records")), names),
        }
    return out


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    summary = summarise(cfg, sorted(cfg.robots))
    out = dataset_path(cfg, "retarget_quality")
    write_json(out, summary)
    for robot, entry in summary.items():
        for method, f in [*entry["methods"].items(), ("dataset", entry["dataset"])]:
            if f:
                log.info("%s %-24s fidelity %5.1f feasibility %5.1f non-floating %5.1f/%5.1f non-penetration "
                         "%5.1f/%5.1f non-skating %5.1f/%5.1f (paper/planted labels) mpjpe %.2f cm", robot, method,
                         f["motion_fidelity"], f["joint_feasibility"], f["non_floating"], f["non_floating_planted"],
                         f["non_penetration"], f["non_penetration_planted"], f["non_skating"],
                         f["non_skating_planted"], f["mpjpe_cm"])


if __name__ == "__main__":
    main()
