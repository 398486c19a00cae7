"""Stage ``report``: ``report/index.html`` (path from the catalog) with its figures, the clip
lists ``report/clips/<robot>.html`` and a page per selected chunk
``report/clips/<robot>/<chunk>.html`` (:mod:`pipeline.report.site`), built from the metrics
(``metrics/curation.json``, ``metrics/retarget_quality.json``, ``metrics/tracking.json``), the
per-chunk and per-frame retargeting quality tables, the small columns of the retargeted dataset,
the motion-clip and tracking tables and the previews (the same chunks:
:func:`pipeline.report.clips.select_clips` with ``report.clip_pages_per_source``)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import hydra
import pandas as pd
import pyarrow.dataset as ds
from omegaconf import DictConfig

from pipeline.io import schema
from pipeline.io.parquet import read_partitioned
from pipeline.report.clips import clip_foot_values, select_clips
from pipeline.report.site import ClipData, write_report
from pipeline.report.summary import tables
from stages._common import HYDRA, dataset_path, log


def read(cfg: DictConfig, name: str, robots: list[str], columns: list[str] | None = None,
         where: ds.Expression | None = None) -> pd.DataFrame:
    """The ``robots``' partitions of a hive-partitioned table of the catalog (checked against its
    schema) as pandas, partition columns as strings. The robots are those of the summaries
    (retargeted or trained): a robot taken out of the configuration leaves its stages' old
    partitions on disk, which are not read."""
    table = schema.SCHEMAS[str(cfg.catalog.datasets[name].schema)]
    frame = read_partitioned(dataset_path(cfg, name), table, columns=columns, where=where, robots=robots).to_pandas()
    for column in ("robot", "source"):
        if column in frame:
            frame[column] = frame[column].astype(str)
    return frame


def clip_data(cfg: DictConfig, robots: list[str], trained: list[str], previews: dict,
              categories: pd.DataFrame) -> ClipData:
    method = str(cfg.retarget.method)
    metrics = read(cfg, "retarget_clip_metrics", robots)
    dataset = metrics[metrics.method == method]
    selected = select_clips(dataset, cfg.report.clip_pages_per_source)
    foot = read(cfg, "retarget_frames", robots,
                columns=["robot", "source", "chunk_id", "contacts", "robot_foot_height", "robot_foot_speed"])
    values = dataset[["robot", "source", "chunk_id", "mpjpe_cm"]].merge(clip_foot_values(foot),
                                                                        on=["robot", "source", "chunk_id"])
    keys = set(zip(selected.robot, selected.source, selected.chunk_id))
    frames = read(cfg, "retarget_frames", robots, where=ds.field("chunk_id").isin(sorted(set(selected.chunk_id))))
    frames = frames[[k in keys for k in zip(frames.robot, frames.source, frames.chunk_id)]]
    tracking = read(cfg, "tracking_clips", trained)
    root = dataset_path(cfg, "previews")
    gifs = {(p["robot"], p["source"], p["chunk_id"]): root / p["path"] for p in previews["previews"]}
    return ClipData(metrics=metrics, frames=frames, values=values, selected=selected, method=method,
                    categories=categories, tracking=tracking, previews=gifs, list_rows=int(cfg.report.clip_list_rows))


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    metrics = {name: json.loads(dataset_path(cfg, name).read_text())
               for name in ("curation_metrics", "retarget_quality", "tracking_metrics")}
    robots = sorted(metrics["retarget_quality"])
    trained = sorted(r for r in metrics["tracking_metrics"] if r in robots)  # train.robots
    motion = read(cfg, "retargeted", robots, columns=["robot", "source", "chunk_id", "num_frames", "fps"])
    clips = read(cfg, "motion_clips", trained, columns=["robot", "chunk_id", "clip_source", "category"])
    parts = tables(metrics["curation_metrics"], metrics["retarget_quality"], metrics["tracking_metrics"],
                   motion, clips)
    previews = json.loads((dataset_path(cfg, "previews") / "index.json").read_text())
    note = None if previews["rendered"] else f"Previews were not rendered: {previews['reason']}"
    out = dataset_path(cfg, "report")
    if out.exists():
        shutil.rmtree(out)
    files = write_report(out, parts, previews["previews"], note, dataset_path(cfg, "previews"),
                         clip_data(cfg, robots, trained, previews, clips))
    pages = sum(1 for f in files if Path(f).suffix == ".html")
    log.info("report: %s (%d files, %d pages)", out / "index.html", len(files), pages)


if __name__ == "__main__":
    main()
