"""Benchmark ``floating``: where PhySINK leaves a sole above the floor on a contact frame, and why.

PhySINK (the configured method) on the kept chunks of the shared samples, as
``python -m pipeline.bench retarget`` runs them, for each robot of ``--robots``. Every (frame,
region) pair that fails the paper's non-floating test (a contact label, the robot's sole point
more than 1 cm up, :mod:`pipeline.retarget.metrics`) is listed with what explains it: the sole
heights (cm) of the robot, of the shape-adapted human target its quality is measured against
(PhySINK solves a copy turned within the robot's foot twist range, :mod:`pipeline.retarget.twist`,
which leaves heights as they are) and of the curated human; the height difference (cm) of the left hip joint over the right, in the human
and in the target (a rolled pelvis, widened to the robot's hips, lifts one leg); and the robot's
joints within ``--near-limit`` rad of a bound on that frame. Also counted: the contact pairs
whose target sole is more than 1 cm up (the targets and the contact labels disagree there, and
only the grounding term brings the robot down), and the contact pairs whose ground weight the
contact continuation boosted (:func:`pipeline.retarget.physink.enforce_contacts`).

    python -m pipeline.bench floating [--robots h1_2] [--json out.json] [hydra overrides ...]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from pipeline.bench import machine


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--robots", default="g1,h1_2")
    parser.add_argument("--near-limit", type=float, default=0.05, help="rad from a joint bound")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides (e.g. retarget.methods.physink.ground=200)")


def floating_pairs(robot_name: str, cfg: Any, config: Any, chunks: list, near_limit: float) -> dict[str, Any]:
    """The floating contact pairs of one robot over ``chunks`` (see the module docstring)."""
    from pipeline.bench.retarget import posed_chunks
    from pipeline.retarget.metrics import CONTACT_TOLERANCE_M
    from pipeline.skeleton import FOOT_REGIONS
    from pipeline.skeleton import JOINT_INDEX as J

    rt, posed = posed_chunks(cfg, config, robot_name, chunks)
    robot = rt.robot
    hips = [J["left_hip"], J["right_hip"]]
    rows, contact_pairs, raised_targets, boosted, boosted_chunks = [], 0, 0, 0, 0
    for (source, motion, _, _), ((joints, feet), contacts, planted, fps, _) in zip(chunks, posed):
        out = rt.run(config.method, joints, feet, contacts, fps, planted)
        frames = out.frames
        contact_pairs += int(frames.contacts.sum())
        boosted += out.boosted_contacts
        boosted_chunks += out.boosted_contacts > 0
        targets = out.reference
        raised_targets += int((frames.contacts & (targets.foot_points[..., 2].min(axis=-1) > CONTACT_TOLERANCE_M)).sum())
        if not frames.floating_fails.any():
            continue
        q = out.trajectory.joints
        for t, region in np.argwhere(frames.floating_fails):
            near = (q[t] - robot.lower < near_limit) | (robot.upper - q[t] < near_limit)
            rows.append({
                "source": source, "chunk": motion.clip_id, "frame": int(t), "region": FOOT_REGIONS[region],
                "robot_sole_cm": 100 * float(frames.robot_foot_height[t, region]),
                "target_sole_cm": 100 * float(targets.foot_points[t, region, :, 2].min()),
                "human_sole_cm": 100 * float(feet[t, region, :, 2].min()),
                "human_hip_rise_cm": 100 * float(np.subtract(*joints[t, hips, 2])),
                "target_hip_rise_cm": 100 * float(np.subtract(*targets.joints[t, hips, 2])),
                "joints_near_limit": [robot.joint_names[j] for j in np.flatnonzero(near)]})
    return {"contact_pairs": contact_pairs, "floating_pairs": len(rows),
            "non_floating": 100.0 * (1.0 - len(rows) / max(contact_pairs, 1)),
            "raised_target_pairs": raised_targets, "boosted_contact_pairs": boosted,
            "boosted_chunks": boosted_chunks, "chunks": len(chunks), "pairs": rows}


def run(args: argparse.Namespace) -> dict[str, Any]:
    from pipeline.bench.retarget import curated_chunks
    from pipeline.config import build
    from pipeline.parallel import single_thread
    from pipeline.retarget.run import RetargetConfig

    single_thread()
    with tempfile.TemporaryDirectory() as tmp:
        overrides = ["dataset=shared", *args.overrides]
        cfg, chunks = curated_chunks(overrides, Path(tmp))
    config = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    result: dict[str, Any] = {"benchmark": "floating", "machine": machine(), "method": config.method,
                              "overrides": overrides, "robots": {}}
    for robot in args.robots.split(","):
        entry = floating_pairs(robot, cfg, config, chunks, args.near_limit)
        result["robots"][robot] = entry
        print(f"{robot}: {entry['floating_pairs']} of {entry['contact_pairs']} contact pairs float "
              f"(non-floating {entry['non_floating']:.2f}%); the target sole is over 1 cm up on "
              f"{entry['raised_target_pairs']} ({100 * entry['raised_target_pairs'] / max(entry['contact_pairs'], 1):.0f}%); "
              f"the contact continuation boosted the ground weight of {entry['boosted_contact_pairs']} "
              f"in {entry['boosted_chunks']} of {entry['chunks']} chunks; "
              f"sole cm robot / target / human, "
              f"left hip over right cm human / target, joints within {args.near_limit} rad of a bound")
        for row in entry["pairs"]:
            print(f"  {row['chunk']:28s} frame {row['frame']:3d} {row['region']:10s} "
                  f"{row['robot_sole_cm']:5.1f} {row['target_sole_cm']:5.1f} {row['human_sole_cm']:5.1f}   "
                  f"{row['human_hip_rise_cm']:+5.1f} {row['target_hip_rise_cm']:+5.1f}   "
                  f"{', '.join(row['joints_near_limit']) or '-'}")
    return result
