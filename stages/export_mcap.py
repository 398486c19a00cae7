"""Export clips to MCAP for Foxglove (a command, not a DVC stage).

    python -m stages.export_mcap --table retargeted --robot g1 --id walk_000_clean/0 --out exports/
    python -m stages.export_mcap --table curated --where "clip_id.str.startswith('kick')" --limit 3
    python -m stages.export_mcap --table rollout --robot g1 --policy teacher --where "category == 'vertical'"
    python -m stages.export_mcap --table human --where "source == 'cmu_bvh'" -- dataset=shared

``--table``: ``human`` (ingested clips), ``curated`` (curated chunks), ``retargeted`` (robot
motion of ``--robot``) or ``rollout`` (``--policy`` simulated on clips of the robot's motion
library: ``pd_replay``, ``teacher`` or ``student``). Select rows by ``--id`` (a chunk or clip id)
or ``--where`` (a ``pandas.DataFrame.query`` expression over the table's columns, e.g.
``source``, ``clip_id``; for rollouts the motion-clip table's ``split``/``category``). Paths come
from the data catalog; trailing arguments are Hydra overrides. Writes ``<out>/<id>.mcap`` (``/``
in ids becomes ``__``) and prints the files.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from pipeline.config import compose
from pipeline.export.clips import human_clip, robot_motion_clip, rollout_clip
from pipeline.export.foxglove import write_mcap
from stages._common import robot_config, train_config

TABLES = {"human": "human_motion", "curated": "curated_chunks", "retargeted": "retargeted", "rollout": "motion_clips"}


def select(frame: pd.DataFrame, clip_id: str | None, where: str | None, limit: int | None) -> pd.DataFrame:
    """Rows whose ``chunk_id`` or ``clip_id`` is ``clip_id``, or that match the query ``where``."""
    if (clip_id is None) == (where is None):
        raise SystemExit("give exactly one of --id and --where")
    if clip_id is not None:
        keys = [c for c in ("chunk_id", "clip_id") if c in frame]
        chosen = frame[frame[keys].eq(clip_id).any(axis=1)]
    else:
        chosen = frame.query(where)
    if chosen.empty:
        raise SystemExit(f"no rows match {clip_id or where!r}")
    return chosen if limit is None else chosen.head(limit)


def main(argv: list[str]) -> list[Path]:
    parser = argparse.ArgumentParser(prog="python -m stages.export_mcap", description=__doc__.splitlines()[0])
    parser.add_argument("--table", choices=sorted(TABLES), required=True)
    parser.add_argument("--id")
    parser.add_argument("--where")
    parser.add_argument("--robot", default="g1")
    parser.add_argument("--policy", default="pd_replay", choices=["pd_replay", "teacher", "student"])
    parser.add_argument("--limit", type=int)
    parser.add_argument("--out", type=Path, default=Path("exports"))
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args(argv)
    cfg = compose(args.overrides)
    root = Path(str(cfg.catalog.datasets[TABLES[args.table]].path))
    if args.table in ("retargeted", "rollout"):
        root = root / f"robot={args.robot}"
    frame = pd.read_parquet(root)
    chosen = select(frame, args.id, args.where, args.limit)
    robot = robot_config(cfg, args.robot)
    if args.table == "rollout":
        clips = rollout_clips(cfg, robot, args.robot, args.policy, chosen.chunk_id.tolist())
    elif args.table == "retargeted":
        clips = [robot_motion_clip(row, robot.mjcf) for _, row in chosen.iterrows()]
    else:
        clips = [human_clip(row) for _, row in chosen.iterrows()]
    files = [write_mcap(c, args.out / f"{c.clip_id.replace('/', '__')}.mcap") for c in clips]
    for f in files:
        print(f)
    return files


def rollout_clips(cfg, robot, name: str, policy: str, chunk_ids: list[str]):
    import torch

    from pipeline.learning.evaluate import pd_replay, policy_controller
    from pipeline.learning.motion_library import MotionLibrary
    from pipeline.learning.train import load_policy, make_env

    torch.set_num_threads(1)
    train = train_config(cfg)
    library = MotionLibrary.load(Path(str(cfg.catalog.datasets.motion_library.path)) / f"robot={name}" / "library.npz")
    env = make_env(robot, library, train, num_envs=1, auto_reset=False)
    if policy == "pd_replay":
        controller = pd_replay
    else:
        settings = train.teacher if policy == "teacher" else train.student
        checkpoint = Path(str(cfg.catalog.datasets.policies.path)) / f"robot={name}" / f"{policy}.pt"
        controller = policy_controller(load_policy(policy, checkpoint, env, settings.runner))
    index = {c: i for i, c in enumerate(library.chunk_ids)}
    return [rollout_clip(env, controller, index[c], robot.mjcf) for c in chunk_ids]


if __name__ == "__main__":
    main(sys.argv[1:])
