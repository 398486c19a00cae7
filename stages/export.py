"""Export the retargeted dataset for a motion-tracking trainer (a command, and the DVC stage
``export@<robot>``, which writes every format of ``export.formats``).

    python -m stages.export --format mjlab --robot g1_29dof --out exports/mjlab
    python -m stages.export --format all --robot g1 --where "source == 'cmu_bvh'" --fps 50 --out exports
    python -m stages.export --format protomotions --robot g1 --as-robot g1_29dof --out exports/proto -- dataset=shared

``--format``: mjlab, holosoma, beyondmimic, protomotions, gmr, phuma, or ``all`` (every format of
``export.formats``, one folder each under ``--out``). ``--where``: a ``pandas.DataFrame.query`` over the retargeted table's
columns (``source``, ``clip_id``, ``chunk_id``, ``num_frames``, ...). ``--fps``: the trainers'
rate (default ``export.fps``, 50 Hz: mjlab, BeyondMimic and holosoma play one frame per control
step). ``--as-robot``: write the motion in another robot's joint layout and model (the 23-DoF G1
as the 29-DoF one: its extra joints held at ``export.fill``, 0 rad, by name; see
:mod:`pipeline.robots.layouts`). Every folder gets ``manifest.json`` (model, joint and body order,
rate, quaternion order, clips; :mod:`pipeline.export.trainers`). Trailing arguments are Hydra
overrides. Each clip is written in every format in turn, so its reference states (MuJoCo's kinematics at
the export rate) are computed once for all formats. The seconds and clips/s of each format, and
the seconds of those shared states, go to ``timings/export-<robot>.json`` when ``--timing`` is
given (the DVC stage does).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from pipeline.config import compose
from pipeline.export.trainers import FORMATS, ExportModel, MotionClip, export_clips
from pipeline.io import schema
from pipeline.io.parquet import read_partitioned, write_json
from pipeline.robots.layouts import convert_layout
from stages._common import robot_config


def clips_of(cfg: DictConfig, robot: str, where: str | None) -> tuple[list[MotionClip], list[str]]:
    """The robot's retargeted chunks of the configured sources (those matching ``where``) and
    their joint order."""
    root = Path(str(cfg.catalog.datasets.retargeted.path)) / f"robot={robot}"
    frame = read_partitioned(root, schema.ROBOT_MOTION, sources=cfg.sources).to_pandas()
    frame["source"] = frame["source"].astype(str)
    if where:
        frame = frame.query(where)
    if frame.empty:
        raise SystemExit(f"no retargeted chunks of robot {robot} match {where!r} under {root}")
    names = {tuple(n) for n in frame["joint_names"]}
    if len(names) != 1:
        raise SystemExit(f"retargeted chunks of robot {robot} under {root} have {len(names)} joint orders")
    clips = [MotionClip(clip_id=str(r.chunk_id), fps=float(r.fps), root_pos=np.stack(r.root_pos).astype(np.float64),
                       root_quat=np.stack(r.root_quat).astype(np.float64), joints=np.stack(r.joint_pos).astype(np.float64),
                       contacts=np.stack(r.contacts).astype(bool),
                       meta={"chunk_id": str(r.chunk_id), "clip_id_source": str(r.clip_id), "source": r.source,
                             "source_file": str(r.source_file)})
             for r in frame.sort_values("chunk_id", kind="stable").itertuples()]
    return clips, list(names.pop())


def export_model(cfg: DictConfig, robot: str) -> ExportModel:
    """The MuJoCo model of the configured robot ``robot`` with the foot body of each contact
    region (the link of the region's sole point)."""
    config = robot_config(cfg, robot)
    links = {region: config.points[point].link for region, point in config.feet.items()}
    return ExportModel(robot, config.mjcf, links)


def main(argv: list[str]) -> list[dict]:
    parser = argparse.ArgumentParser(prog="python -m stages.export", description=__doc__.splitlines()[0])
    parser.add_argument("--format", required=True, choices=[*FORMATS, "all"])
    parser.add_argument("--robot", required=True)
    parser.add_argument("--where")
    parser.add_argument("--fps", type=float)
    parser.add_argument("--as-robot", dest="as_robot")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--timing", type=Path, help="write seconds and clips/s per format here")
    parser.add_argument("--config", type=Path, help="a composed config (params.yaml, as the DVC stage uses) "
                                                     "instead of composing conf/ with the overrides")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args(argv)
    cfg = OmegaConf.load(args.config) if args.config else compose(args.overrides)
    fps = float(args.fps or cfg.export.fps)
    clips, source = clips_of(cfg, args.robot, args.where)
    model = export_model(cfg, args.as_robot or args.robot)
    # joints go into the model's order by name, whatever order the table stores them in
    if args.as_robot:
        fill = dict(OmegaConf.to_container(cfg.export.fill)) if cfg.export.fill else {}
        fill = {k: v for k, v in fill.items() if k in model.joint_names and k not in source}
    elif set(source) != set(model.joint_names):
        raise SystemExit(f"retargeted chunks of robot {args.robot} name joints {sorted(set(source) ^ set(model.joint_names))} "
                         f"that {model.mjcf} does not have, or lack some of its joints")
    else:
        fill = {}
    converted = []
    for clip in clips:
        joints, dropped = convert_layout(clip.joints, source, model.joint_names, fill)
        meta = {**clip.meta, "layout_from": args.robot, "dropped_joints": list(dropped)} if args.as_robot else clip.meta
        converted.append(MotionClip(clip.clip_id, clip.fps, clip.root_pos, clip.root_quat, joints, clip.contacts, meta))
    clips = converted
    formats = {fmt: args.out / fmt for fmt in cfg.export.formats} if args.format == "all" else {args.format: args.out}
    manifests, seconds = export_clips(clips, model, formats, fps)
    timing = {fmt: {"clips": len(clips), "seconds": seconds[fmt], "clips_per_second": len(clips) / max(seconds[fmt], 1e-9)}
              for fmt in formats}
    for fmt, out in formats.items():
        print(f"{fmt}: {len(clips)} clips of {model.name} at {fps:g} fps in {out} ({timing[fmt]['clips_per_second']:.1f} clips/s)")
    print(f"reference states of {len(clips)} clips at {fps:g} fps, shared by the formats: {seconds['reference_states']:.2f} s")
    if args.timing:
        write_json(args.timing, {"stage": f"export@{args.robot}", "formats": timing,
                                 "reference_states_seconds": seconds["reference_states"]})
    return list(manifests.values())


if __name__ == "__main__":
    main(sys.argv[1:])
