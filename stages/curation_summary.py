"""Stage ``curation_summary``: gather per-source curation statistics into the metrics file
``metrics/curation.json`` (path from the catalog): ``{source: {input_clips, input_frames,
input_hours, chunks, kept_chunks, kept_frames, kept_hours, kept_chunk_hours,
rejections: {criterion: chunks}, rejected_inputs}}``.

``kept_hours`` is the source time covered by kept chunks (overlaps counted once);
``kept_chunk_hours`` sums kept chunk durations (the 0.5 s overlaps counted twice), and
``kept_frames`` counts chunk frames likewise. A chunk failing several criteria counts once under
each criterion in ``rejections``; ``rejected_inputs`` counts files or clips that could not be
read or curated at all (see the rejects tables).
"""

from __future__ import annotations

import json

import hydra
from omegaconf import DictConfig

from pipeline.io.parquet import write_json
from stages._common import HYDRA, dataset_path, log, partition


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    summary = {}
    for source in sorted(cfg.sources):
        path = partition(cfg, "curation_stats", source) / "stats.json"
        summary[source] = json.loads(path.read_text())
    out = dataset_path(cfg, "curation_metrics")
    write_json(out, summary)
    log.info("wrote %s for %d sources", out, len(summary))


if __name__ == "__main__":
    main()
