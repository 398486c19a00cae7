"""Stage ``evaluate_tracking@<robot>``: the paper's tracking evaluation of every policy in
``train.evaluation.policies`` (``pd_replay``: the zero-learning baseline; ``teacher``: full-state
tracking; ``student``: pelvis-only path following) on every test set: ``held_out`` (the clips
held out of training) and each of the library's test sources (the dataset profile's
``test_sources``, recorded in the library when it was built).

Writes ``tracking/robot=<robot>/part-00000.parquet`` (one row per policy, test set and clip: error
curve summary, failure step and success per threshold) and ``tracking_stats/robot=<robot>/summary.json``
(``{policy: {test_set: {threshold: {total, stationary, angular, vertical, horizontal}}}}``,
percentages). Reruns from the checkpoints without retraining.
"""

from __future__ import annotations

import hydra
import numpy as np
import pandas as pd
import pyarrow as pa
import torch
from omegaconf import DictConfig

from pipeline.io import schema
from pipeline.io.parquet import shard_name, write_json, write_table
from pipeline.learning.evaluate import evaluate_clips, pd_replay, policy_controller, success_rates
from pipeline.learning.motion_library import MotionLibrary
from pipeline.learning.train import load_policy, make_env
from stages._common import (
    HYDRA, fresh_dir, log, require_train_robot, robot_config, robot_dir, train_config,
)

#: What decides success for each policy (paper 5.4: the student follows the pelvis path).
CRITERION = {"pd_replay": "body", "teacher": "body", "student": "pelvis"}


def test_sets(library: MotionLibrary) -> dict[str, np.ndarray]:
    """Clip indices of each test set: ``held_out`` and one per test source of the library (a test
    source that kept no clip is an empty set, reported as such)."""
    sets = {"held_out": np.flatnonzero(library.splits == "held_out")}
    for source in library.test_sources:
        sets[source] = np.flatnonzero((library.splits == "test_source") & (library.sources == source))
    return sets


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    torch.set_num_threads(1)
    name = require_train_robot(cfg)
    train = train_config(cfg)
    robot = robot_config(cfg, name)
    library = MotionLibrary.load(robot_dir(cfg, "motion_library", name) / "library.npz")
    env = make_env(robot, library, train, num_envs=train.evaluation.num_envs, auto_reset=False)
    thresholds = train.evaluation.thresholds
    frames, summary = [], {}
    for policy in train.evaluation.policies:
        if policy == "pd_replay":
            controller = pd_replay
        else:
            settings = train.teacher if policy == "teacher" else train.student
            checkpoint = robot_dir(cfg, "policies", name) / f"{policy}.pt"
            controller = policy_controller(load_policy(policy, checkpoint, env, settings.runner))
        summary[policy] = {}
        for test_set, clips in test_sets(library).items():
            rows = evaluate_clips(env, controller, clips.tolist(), CRITERION[policy], thresholds) \
                if len(clips) else pd.DataFrame(columns=[f.name for f in schema.TRACKING][2:])
            rows.insert(0, "policy", policy)
            rows.insert(1, "test_set", test_set)
            frames.append(rows)
            summary[policy][test_set] = success_rates(rows, thresholds)
            log.info("%s %-9s %-12s %d clips: %s", name, policy, test_set, len(rows),
                     {d: r["total"] for d, r in summary[policy][test_set].items()})
    table = pa.Table.from_pandas(pd.concat(frames, ignore_index=True), schema=schema.TRACKING, preserve_index=False)
    write_table(table, fresh_dir(robot_dir(cfg, "tracking_clips", name)) / shard_name(0), schema.TRACKING)
    write_json(robot_dir(cfg, "tracking_stats", name) / "summary.json", summary)


if __name__ == "__main__":
    main()
