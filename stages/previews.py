"""Stage ``previews``: a GIF of every chunk that gets a report page
(:func:`pipeline.report.clips.select_clips` with ``report.clip_pages_per_source``, per robot and
source), the first ``report.preview_seconds`` of it at ``report.preview_fps`` and
``report.preview_size``: a camera that follows the robot, and beside the robot the shape-adapted
human it was retargeted to (the targets the solver matched, rebuilt from the curated chunk and the
robot's body fit). Written to ``previews/robot=<r>/source=<s>/<chunk>.gif`` with
``previews/index.json`` listing them. Without an offscreen OpenGL backend (EGL or OSMesa, chosen
by ``MUJOCO_GL``, default ``egl``) the stage says so, records the reason in the index and renders
nothing; it does not fail.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported

import json  # noqa: E402
import shutil  # noqa: E402

import hydra  # noqa: E402
import numpy as np  # noqa: E402
import pyarrow.dataset as ds  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

from pipeline.config import build  # noqa: E402
from pipeline.export.preview import PreviewRenderer, gl_status, write_gif  # noqa: E402
from pipeline.io import schema  # noqa: E402
from pipeline.io.parquet import read_partitioned, write_json  # noqa: E402
from pipeline.io.tables import frames_values, table_to_motions  # noqa: E402
from pipeline.report.clips import select_clips  # noqa: E402
from pipeline.retarget.run import RetargetConfig  # noqa: E402
from pipeline.retarget.shards import fitted_pose, retargeter  # noqa: E402
from pipeline.skeleton import SMPL_PARENTS  # noqa: E402
from stages._common import HYDRA, dataset_path, log, plain, robot_config, robot_dir  # noqa: E402


def selected_chunks(cfg: DictConfig):
    """The report's chunks (robot, source, chunk_id, why), from the dataset method's metrics."""
    metrics = read_partitioned(dataset_path(cfg, "retarget_clip_metrics"), schema.RETARGET_METRICS,
                               columns=["robot", "source", "chunk_id", "method", *schema.QUALITY],
                               where=ds.field("method") == str(cfg.retarget.method), robots=cfg.robots).to_pandas()
    for column in ("robot", "source"):
        metrics[column] = metrics[column].astype(str)
    return select_clips(metrics, cfg.report.clip_pages_per_source)


def human_targets(cfg: DictConfig, robot: str, chunks: set[tuple[str, str]]) -> dict[tuple[str, str], np.ndarray]:
    """The shape-adapted human joints (T, 22, 3; the robot's world frame, Z-up, m) of each
    (source, chunk id)."""
    table = read_partitioned(dataset_path(cfg, "curated_chunks"), schema.CURATED_CHUNK,
                             where=ds.field("chunk_id").isin(sorted({c for _, c in chunks})))
    sources = [str(s) for s in table.column("source").to_pylist()]
    fit = json.loads((robot_dir(cfg, "body_shape", robot) / "shape.json").read_text())["body_fit"]
    rt = retargeter(robot_config(cfg, robot), build(RetargetConfig, plain(cfg.retarget)))
    contacts = frames_values(table.column("contacts"), 4)
    out = {}
    for motion, contact, source in zip(table_to_motions(table, id_column="chunk_id"), contacts, sources):
        if (source, motion.clip_id) in chunks:
            joints, feet = fitted_pose(motion, fit, cfg.body_model.model_dir)
            out[(source, motion.clip_id)] = rt.targets(joints, feet, contact, motion.fps).joints
    return out


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    out = dataset_path(cfg, "previews")
    if out.exists():
        shutil.rmtree(out)
    ok, detail = gl_status()
    index: dict = {"rendered": ok, "backend": detail if ok else None, "reason": None if ok else detail, "previews": []}
    if not ok:
        log.warning("previews: not rendered (%s)", detail)
    selected = selected_chunks(cfg) if ok else None
    settings = cfg.report
    for robot in sorted(cfg.robots) if ok else []:
        chosen = selected[selected.robot == robot]
        if chosen.empty:
            continue
        mjcf = robot_config(cfg, robot).mjcf
        keys = set(zip(chosen.source, chosen.chunk_id))
        humans = human_targets(cfg, robot, keys)
        motion = read_partitioned(dataset_path(cfg, "retargeted") / f"robot={robot}", schema.ROBOT_MOTION,
                                  columns=["source", "chunk_id", "fps", "root_pos", "root_quat", "joint_pos"],
                                  where=ds.field("chunk_id").isin(sorted(chosen.chunk_id))).to_pylist()
        with PreviewRenderer(mjcf, tuple(settings.preview_size), settings.preview_mesh_detail) as renderer:
            for row in sorted(motion, key=lambda r: (str(r["source"]), r["chunk_id"])):
                key = (str(row["source"]), row["chunk_id"])
                if key not in keys:
                    continue
                limit = len(row["root_pos"]) if settings.preview_seconds is None else \
                    int(settings.preview_seconds * row["fps"]) + 1
                qpos = np.concatenate([np.asarray(row[k], dtype=np.float64)[:limit]
                                       for k in ("root_pos", "root_quat", "joint_pos")], axis=1)
                path = out / f"robot={robot}" / f"source={row['source']}" / (row["chunk_id"].replace("/", "__") + ".gif")
                frames = renderer.frames(qpos, row["fps"], settings.preview_fps, humans[key][:limit], SMPL_PARENTS)
                write_gif(frames, settings.preview_fps, path)
                index["previews"].append({"robot": robot, "source": str(row["source"]), "chunk_id": row["chunk_id"],
                                          "path": str(path.relative_to(out))})
    write_json(out / "index.json", index)
    log.info("previews: %d rendered%s", len(index["previews"]), "" if ok else f" ({detail})")


if __name__ == "__main__":
    main()
