"""Stage ``ingest@<source>``: read one source into canonical human-motion shards.

Outputs (paths from the catalog): ``human_motion/source=<source>/part-NNNNN.parquet`` and
``ingest_rejects/source=<source>/part-00000.parquet`` (every rejected input with its reason).
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from pipeline.body_models.smplx_body import model_file
from pipeline.config import build
from pipeline.foot_geometry import SoleModel
from pipeline.io import schema
from pipeline.io.parquet import shard_name, write_table
from pipeline.io.tables import rejects_table
from pipeline.parallel import executor
from pipeline.readers import clip_id_for, discover_files
from pipeline.readers.options import ReadOptions
from pipeline.readers.skeleton_map import load_skeleton_maps
from pipeline.synthetic import SyntheticConfig, clip_specs
from pipeline.tasks import IngestTask, ingest_shard
from stages._common import HYDRA, fresh_dir, log, parallel_config, partition, plain, require_source


def _chunks(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)] or [[]]


def ingest_tasks(cfg: DictConfig, source: str, out_dir: Path) -> list[IngestTask]:
    """Work units of a source: its files (or synthetic clip specs) in fixed-size shards."""
    src = plain(cfg.sources[source])
    read = dict(src["read"])
    reader = read.pop("reader")
    per_shard = int(cfg.ingest.clips_per_shard)
    if reader == "synthetic":
        generator = dict(src["generator"])
        sole = build(SoleModel, generator.pop("sole", {}))
        synthetic = build(SyntheticConfig, generator)
        return [IngestTask(shard=i, out_path=str(out_dir / shard_name(i)), reader=reader,
                           specs=tuple(part), synthetic=synthetic, sole=sole)
                for i, part in enumerate(_chunks(clip_specs(synthetic), per_shard))]
    body = plain(cfg.body_model)
    if reader == "smpl_params" and body["name"] == "smplx":
        model_file(body["model_dir"], "neutral")  # fail now, naming the missing file
    options = ReadOptions(
        target_fps=float(cfg.ingest.target_fps), min_fps=float(cfg.ingest.min_fps),
        max_fps=float(cfg.ingest.max_fps), fps=read.get("fps"),
        skeleton_map=read.get("skeleton_map", "auto"),
        skeleton_maps=load_skeleton_maps(list(cfg.ingest.skeleton_map_dirs)),
        body_model=body["name"], body_model_dir=body["model_dir"], up_axis=read.get("up_axis"),
    )
    root = Path(src["path"])
    files = [(str(p), clip_id_for(root, p)) for p in discover_files(root, reader)]
    return [IngestTask(shard=i, out_path=str(out_dir / shard_name(i)), reader=reader,
                       files=tuple(part), options=options)
            for i, part in enumerate(_chunks(files, per_shard))]


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    source = require_source(cfg)
    out_dir = fresh_dir(partition(cfg, "human_motion", source))
    rejects_dir = fresh_dir(partition(cfg, "ingest_rejects", source))
    tasks = ingest_tasks(cfg, source, out_dir)
    if cfg.body_model.name == "anny" and any(t.reader == "smpl_params" for t in tasks):
        from pipeline.body_models.anny_body import build_cache

        build_cache()  # once, here, before workers need it
    with executor(parallel_config(cfg)) as run:
        results = run(ingest_shard, tasks, f"ingest {source}")
    rejects = [row for r in results for row in r.rejects]
    write_table(rejects_table(rejects), rejects_dir / shard_name(0), schema.REJECTS)
    clips, hours = sum(r.clips for r in results), sum(r.seconds for r in results) / 3600
    log.info("ingest %s: %d clips (%.3f h) in %d shards, %d rejected inputs", source, clips,
             hours, len(tasks), len(rejects))
    for row in rejects:
        log.warning("rejected %s: %s", row["source_file"], row["problem"])


if __name__ == "__main__":
    main()
