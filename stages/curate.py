"""Stage ``curate@<source>``: physics-aware curation of one source's human-motion shards.

Outputs (paths from the catalog), shard for shard: ``curated_chunks/source=<source>`` (kept
chunks), ``chunk_report/source=<source>`` (every chunk with its measures and verdicts),
``curate_rejects/source=<source>`` and ``curation_stats/source=<source>/stats.json`` (with
``contact_validation``: the planted labels against the joint-based reference).
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from pipeline.curation.criteria import CRITERIA
from pipeline.curation.planted import contact_validation
from pipeline.io import schema
from pipeline.io.parquet import read_table, shard_name, shard_paths, write_json, write_table
from pipeline.io.tables import rejects_table
from pipeline.parallel import executor
from pipeline.curation.shards import curate_shard, curate_tasks
from stages._common import HYDRA, fresh_dir, log, parallel_config, partition, require_source


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    source = require_source(cfg)
    inputs = shard_paths(partition(cfg, "human_motion", source))
    curated_dir = fresh_dir(partition(cfg, "curated_chunks", source))
    report_dir = fresh_dir(partition(cfg, "chunk_report", source))
    rejects_dir = fresh_dir(partition(cfg, "curate_rejects", source))
    stats_dir = partition(cfg, "curation_stats", source)
    tasks = curate_tasks(cfg, source, inputs, curated_dir, report_dir)
    with executor(parallel_config(cfg)) as run:
        results = run(curate_shard, tasks, f"curate {source}")
    rejects = [row for r in results for row in r.rejects]
    write_table(rejects_table(rejects), rejects_dir / shard_name(0), schema.REJECTS)
    ingest_rejects = read_table(partition(cfg, "ingest_rejects", source) / shard_name(0),
                                schema.REJECTS).num_rows
    stats = {
        "input_clips": sum(r.clips for r in results),
        "input_frames": sum(r.frames for r in results),
        "input_hours": sum(r.seconds for r in results) / 3600,
        "chunks": sum(r.chunks for r in results),
        "kept_chunks": sum(r.kept_chunks for r in results),
        "kept_frames": sum(r.kept_frames for r in results),
        "kept_hours": sum(r.kept_seconds for r in results) / 3600,
        "kept_chunk_hours": sum(r.kept_chunk_seconds for r in results) / 3600,
        "rejections": {c: sum(r.rejections[c] for r in results) for c in CRITERIA},
        "rejected_inputs": ingest_rejects + len(rejects),
        "contact_validation": contact_validation([r.contact_counts for r in results]),
    }
    write_json(stats_dir / "stats.json", stats)
    log.info("curate %s: %d clips -> %d/%d chunks kept (%.3f of %.3f h), rejections %s", source,
             stats["input_clips"], stats["kept_chunks"], stats["chunks"], stats["kept_hours"],
             stats["input_hours"], stats["rejections"])
    for row in rejects:
        log.warning("could not curate %s: %s: %s", row["source_file"], row["error_type"], row["problem"])


if __name__ == "__main__":
    main()
