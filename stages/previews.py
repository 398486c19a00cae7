"""Stage ``previews``: GIFs of the first ``report.previews_per_source`` retargeted chunks of every
source for every robot (``previews/robot=<r>/source=<s>/<chunk>.gif``, at most
``report.preview_seconds`` each), and ``previews/index.json`` listing them. Without an offscreen
OpenGL backend (EGL or OSMesa, chosen by ``MUJOCO_GL``, default ``egl``) the stage says so,
records the reason in the index and renders nothing; it does not fail.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported

import shutil  # noqa: E402

import hydra  # noqa: E402
import numpy as np  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

from pipeline.export.preview import gl_status, render_frames, write_gif  # noqa: E402
from pipeline.io.parquet import shard_paths, write_json  # noqa: E402
from stages._common import HYDRA, dataset_path, log, robot_config  # noqa: E402

COLUMNS = ["chunk_id", "fps", "root_pos", "root_quat", "joint_pos"]


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    out = dataset_path(cfg, "previews")
    if out.exists():
        shutil.rmtree(out)
    ok, detail = gl_status()
    index: dict = {"rendered": ok, "backend": detail if ok else None, "reason": None if ok else detail, "previews": []}
    if not ok:
        log.warning("previews: not rendered (%s)", detail)
    for robot in sorted(cfg.robots) if ok else []:
        mjcf = robot_config(cfg, robot).mjcf
        for source in sorted(cfg.sources):
            shards = shard_paths(dataset_path(cfg, "retargeted") / f"robot={robot}" / f"source={source}")
            rows = [r for s in shards for r in pq.read_table(s, columns=COLUMNS).to_pylist()]
            for row in rows[: cfg.report.previews_per_source]:
                frames = int(cfg.report.preview_seconds * row["fps"]) + 1
                qpos = np.concatenate([np.asarray(row[k], dtype=np.float64)[:frames]
                                       for k in ("root_pos", "root_quat", "joint_pos")], axis=1)
                name = row["chunk_id"].replace("/", "__") + ".gif"
                path = out / f"robot={robot}" / f"source={source}" / name
                write_gif(render_frames(mjcf, qpos, row["fps"], cfg.report.preview_fps), cfg.report.preview_fps, path)
                index["previews"].append({"robot": robot, "source": source, "chunk_id": row["chunk_id"],
                                          "path": str(path.relative_to(out))})
    write_json(out / "index.json", index)
    log.info("previews: %d rendered%s", len(index["previews"]), "" if ok else f" ({detail})")


if __name__ == "__main__":
    main()
