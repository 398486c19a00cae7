"""Stage ``report``: ``report/index.html`` (path from the catalog) with PNG figures, built from
the metrics (``metrics/curation.json``, ``metrics/retarget_quality.json``,
``metrics/tracking.json``), the small columns of the retargeted dataset, the motion-clip tables and
the previews index (see :mod:`pipeline.report`)."""

from __future__ import annotations

import json
import shutil

import hydra
import pandas as pd
import pyarrow.dataset as ds
from omegaconf import DictConfig

from pipeline.report import tables, write_report
from stages._common import HYDRA, dataset_path, log


def _read(path, columns: list[str]) -> pd.DataFrame:
    """Columns of a hive-partitioned Parquet table (partition columns included)."""
    return ds.dataset(path, format="parquet", partitioning="hive").to_table(columns=columns).to_pandas()


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    metrics = {name: json.loads(dataset_path(cfg, name).read_text())
               for name in ("curation_metrics", "retarget_quality", "tracking_metrics")}
    motion = _read(dataset_path(cfg, "retargeted"), ["robot", "source", "chunk_id", "num_frames", "fps"])
    clips = _read(dataset_path(cfg, "motion_clips"), ["robot", "chunk_id", "category"])
    for frame in (motion, clips):
        for column in ("robot", "source"):
            if column in frame:
                frame[column] = frame[column].astype(str)
    parts = tables(metrics["curation_metrics"], metrics["retarget_quality"], metrics["tracking_metrics"],
                   motion, clips)
    previews = json.loads((dataset_path(cfg, "previews") / "index.json").read_text())
    note = None if previews["rendered"] else f"Previews were not rendered: {previews['reason']}"
    out = dataset_path(cfg, "report")
    if out.exists():
        shutil.rmtree(out)
    files = write_report(out, parts, previews["previews"], note, dataset_path(cfg, "previews"))
    log.info("report: %s (%d files)", out / "index.html", len(files))


if __name__ == "__main__":
    main()
