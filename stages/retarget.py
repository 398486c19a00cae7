"""Stage ``retarget@<robot>``: retarget every kept chunk of every source to one robot.

The dataset method (``retarget.method``, PhySINK) runs on every chunk; every method in
``retarget.evaluate`` is also measured (on ``retarget.max_eval_chunks`` chunks of each source,
all when null: the first ones of each of its shards, in proportion to the shards' sizes, so the
workers share them). Outputs, per source partition: ``retargeted/robot=<r>/source=<s>`` (robot
motion), ``retarget_clip_metrics/robot=<r>/source=<s>`` (per-chunk quality of each method),
``retarget_frames/robot=<r>/source=<s>`` (per-frame quality of the dataset method),
``retarget_rejects/robot=<r>`` and ``retarget_stats/robot=<r>/stats.json`` (chunks and frames per
source and method: deterministic), and the solver timing ``timings/retarget-<r>.json`` (seconds and
frames per second per core of every method), which no stage depends on: a rerun that changes only
timings reruns nothing else. Partitions of sources that are no longer configured are removed
from the robot's outputs (this stage owns ``<table>/robot=<r>``).

Under a Hydra multirun (``python -m stages.retarget -m robot_name=g1 retarget.fidelity.keypoint=0.5,1``)
each job writes into its own job directory instead, ``<sweep dir>/<job>/data`` and ``.../metrics``,
so runs never overwrite each other; ``python -m stages.collect_sweep <sweep dir>`` tabulates them.
"""

from __future__ import annotations

import json
from collections import Counter

import hydra
import pyarrow.parquet as pq
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from pipeline.config import build
from pipeline.io import schema
from pipeline.io.parquet import shard_name, shard_paths, write_json, write_table
from pipeline.io.tables import rejects_table
from pipeline.parallel import executor
from pipeline.retarget.run import RetargetConfig
from pipeline.retarget.shards import RetargetTask, evaluation_budgets, retarget_shard
from stages._common import (
    HYDRA, dataset_path, fresh_dir, log, parallel_config, partition, plain, remove_other_sources,
    require_robot, robot_config, robot_dir,
)


OUTPUTS = {"retargeted": "data/retargeted", "retarget_clip_metrics": "data/retarget_metrics",
           "retarget_frames": "data/retarget_frames",
           "retarget_rejects": "data/rejects/retarget", "retarget_stats": "data/retarget_stats",
           "retarget_quality": "metrics/retarget_quality.json", "timings": "metrics/timing"}


def redirect_multirun_outputs(cfg: DictConfig) -> list[str]:
    """In a Hydra multirun, point this stage's outputs (not its inputs) into the job's
    directory; return the job's overrides (empty otherwise)."""
    if not HydraConfig.initialized() or HydraConfig.get().mode != RunMode.MULTIRUN:
        return []
    job_dir = HydraConfig.get().runtime.output_dir
    for name, relative in OUTPUTS.items():
        OmegaConf.update(cfg, f"catalog.datasets.{name}.path", f"{job_dir}/{relative}")
    return list(HydraConfig.get().overrides.task)


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    overrides = redirect_multirun_outputs(cfg)
    name = require_robot(cfg)
    robot = robot_config(cfg, name)
    config = build(RetargetConfig, plain(cfg.retarget))
    shape = json.loads((robot_dir(cfg, "body_shape", name) / "shape.json").read_text())
    tasks, sources = [], []
    for table in ("retargeted", "retarget_clip_metrics", "retarget_frames"):
        remove_other_sources(robot_dir(cfg, table, name), set(cfg.sources))
    for source in sorted(cfg.sources):
        curated = shard_paths(partition(cfg, "curated_chunks", source))
        motion_dir = fresh_dir(robot_dir(cfg, "retargeted", name) / f"source={source}")
        metrics_dir = fresh_dir(robot_dir(cfg, "retarget_clip_metrics", name) / f"source={source}")
        frames_dir = fresh_dir(robot_dir(cfg, "retarget_frames", name) / f"source={source}")
        rows = [pq.ParquetFile(path).metadata.num_rows for path in curated]
        budgets = evaluation_budgets(rows, config.max_eval_chunks)
        for i, (path, evaluate) in enumerate(zip(curated, budgets)):
            tasks.append(RetargetTask(
                shard=i, chunks_path=str(path), motion_path=str(motion_dir / shard_name(i)),
                metrics_path=str(metrics_dir / shard_name(i)), frames_path=str(frames_dir / shard_name(i)),
                robot=robot, config=config,
                body_fit=shape["body_fit"], body_model_dir=cfg.body_model.model_dir,
                evaluate_chunks=evaluate))
            sources.append(source)
    with executor(parallel_config(cfg)) as run:
        results = run(retarget_shard, tasks, f"retarget {name}")
    rejects = [row for r in results for row in r.rejects]
    rejects_dir = fresh_dir(robot_dir(cfg, "retarget_rejects", name))
    write_table(rejects_table(rejects), rejects_dir / shard_name(0), schema.REJECTS)
    stats: dict = {"robot": name, "overrides": overrides, "sources": {}}
    seconds: Counter[str] = Counter()
    frames: Counter[str] = Counter()
    for source, result in zip(sources, results):
        entry = stats["sources"].setdefault(source, {"chunks": 0, "frames": 0, "frames_by_method": {}})
        entry["chunks"] += result.chunks
        entry["frames"] += result.frames
        for method, value in result.frames_by_method.items():
            entry["frames_by_method"][method] = entry["frames_by_method"].get(method, 0) + value
        seconds.update(result.seconds)
        frames.update(result.frames_by_method)
    stats["rejected_chunks"] = len(rejects)
    write_json(robot_dir(cfg, "retarget_stats", name) / "stats.json", stats)
    write_json(dataset_path(cfg, "timings") / f"retarget-{name}.json", {
        "stage": f"retarget@{name}", "unit": "frames per second per core (one thread per worker)",
        "methods": {m: {"frames": frames[m], "solver_seconds": seconds[m],
                        "frames_per_second_per_core": frames[m] / max(seconds[m], 1e-9)} for m in sorted(seconds)}})
    log.info("retarget %s: %d chunks, %d rejected", name, sum(r.chunks for r in results), len(rejects))
    for row in rejects:
        log.warning("could not retarget %s: %s: %s", row["source_file"], row["error_type"], row["problem"])
    if overrides:  # a sweep job: summarise right here
        from stages.retarget_summary import summarise

        write_json(dataset_path(cfg, "retarget_quality"), summarise(cfg, [name]))


if __name__ == "__main__":
    main()
