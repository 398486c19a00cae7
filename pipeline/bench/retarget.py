"""Benchmark ``retarget``: every method on every robot over the shared sample motions.

The samples of ``$PHUMA_SHARED/motions`` are ingested and curated here (as the stages do), the
body model is fitted to each robot, then every kept chunk is retargeted by every method in this
process on one thread. Methods run interleaved chunk by chunk (so a slow spell of a shared
machine costs them alike) and each chunk is solved ``--repeats`` times: a method's time on a
chunk is the fastest of its repeats (the results are deterministic, so the quality does not
change). Frames per second per core = chunk frames / solver seconds (targets, solve and nothing
else; shape fitting and curation are not counted).

Quality: the paper's metrics against the labels the solver used, and the same foot metrics on
the independent planted labels (:mod:`pipeline.retarget.metrics`), aggregated over all chunks
and per source (``by_source``).
Goals (issue 12): PhySINK at least ``SPEED_GOALS`` frames/s per core and at least
``IK_RATIO_GOAL`` times mink's per-frame IK in the same run, with :data:`QUALITY_GOALS` on the
solver's labels and :data:`PLANTED_GOALS` on the independent ones.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from pipeline.bench import machine
from pipeline.retarget.metrics import PLANTED_GOALS, QUALITY_GOALS

SPEED_GOALS = {"g1": 2000.0, "h1_2": 1500.0, "g1_29dof": 2000.0}
IK_RATIO_GOAL = 4.0
INDEPENDENT = ("non_floating_planted", "non_penetration_planted", "non_skating_planted", "non_skating_all_contact")


def curated_chunks(overrides: list[str], tmp: Path):
    """Kept chunks (source, motion, contact labels, independent planted labels) of every
    configured source, curated from scratch."""
    from pipeline.config import compose
    from pipeline.io import schema
    from pipeline.io.parquet import read_table
    from pipeline.io.tables import frames_values, table_to_motions
    from pipeline.curation.shards import curate_shard, curate_tasks
    from pipeline.readers.shards import ingest_shard, ingest_tasks

    cfg = compose(overrides)
    chunks = []
    for source in sorted(cfg.sources):
        dirs = {d: tmp / source / d for d in ("human", "checks", "curated", "report")}
        for d in dirs.values():
            d.mkdir(parents=True)
        for task in ingest_tasks(cfg, source, dirs["human"], dirs["checks"]):
            ingest_shard(task)
        for task in curate_tasks(cfg, source, sorted(dirs["human"].glob("part-*.parquet")), dirs["curated"], dirs["report"]):
            curate_shard(task)
            table = read_table(task.curated_path, schema.CURATED_CHUNK)
            chunks += [(source, m, c, p) for m, c, p in zip(table_to_motions(table, "chunk_id"),
                                                            frames_values(table.column("contacts"), 4),
                                                            frames_values(table.column("planted"), 4))]
    return cfg, chunks


def _solve_all(rt, methods: list[str], posed: list, repeats: int) -> dict[str, tuple[list[dict], float]]:
    """Per method: the quality rows and the solver seconds (per chunk the fastest of
    ``repeats``), methods interleaved chunk by chunk."""
    rows: dict[str, list[dict]] = {m: [] for m in methods}
    seconds = dict.fromkeys(methods, 0.0)
    for (joints, feet), contacts, planted, fps, rotations in posed:
        for method in methods:
            best = None
            for _ in range(repeats):
                out = rt.run(method, joints, feet, contacts, fps, planted, rotations)
                best = out.seconds if best is None else min(best, out.seconds)
            rows[method].append(out.quality.as_dict())
            seconds[method] += best
    return {m: (rows[m], seconds[m]) for m in methods}


def posed_chunks(cfg: Any, config: Any, robot_name: str, chunks: list) -> tuple[Any, list]:
    """A :class:`~pipeline.retarget.run.Retargeter` for ``robot_name`` and the chunks posed for
    it ((joints, foot points), contacts, planted labels, fps, global joint rotations or None),
    the body model fitted to the robot when a chunk holds SMPL parameters."""
    from pipeline.config import build
    from pipeline.retarget.body_fit import fit_anny
    from pipeline.retarget.run import Retargeter
    from pipeline.retarget.shape import robot_proportions
    from pipeline.retarget.shards import fitted_pose
    from pipeline.robots.config import RobotConfig
    from pipeline.robots.model import load_robot

    robot = load_robot(build(RobotConfig, OmegaConf.to_container(cfg.robots[robot_name], resolve=True)))
    fit = fit_anny(robot_proportions(robot)) if any(m.params is not None for _, m, _, _ in chunks) else None
    return Retargeter(robot, config), [(fitted_pose(m, fit, None), c, p, m.fps, m.global_rot) for _, m, c, p in chunks]


def run(args: argparse.Namespace) -> dict[str, Any]:
    from pipeline.config import build
    from pipeline.parallel import single_thread
    from pipeline.retarget.metrics import PER_PART, aggregate, name_parts, part_names
    from pipeline.retarget.run import RetargetConfig

    single_thread()
    overrides = ["dataset=synthetic" if args.synthetic else "dataset=shared", *args.overrides]
    with tempfile.TemporaryDirectory() as tmp:
        cfg, chunks = curated_chunks(overrides, Path(tmp))
    config = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    methods = args.methods.split(",") if args.methods else list(config.evaluate)
    frames = sum(m.num_frames for _, m, _, _ in chunks)
    print(f"{len(chunks)} kept chunks, {frames} frames from {sorted({s for s, _, _, _ in chunks})}; "
          f"best of {args.repeats} per chunk")
    result: dict[str, Any] = {"benchmark": "retarget", "machine": machine(), "overrides": overrides,
                              "chunks": len(chunks), "frames": frames, "repeats": args.repeats, "robots": {},
                              "goals": {"frames_per_second_per_core": SPEED_GOALS, "ik_ratio": IK_RATIO_GOAL,
                                        **QUALITY_GOALS, **PLANTED_GOALS}}
    sources = [source for source, _, _, _ in chunks]
    started = time.perf_counter()
    for robot_name in args.robots.split(","):
        rt, posed = posed_chunks(cfg, config, robot_name, chunks)
        entry: dict[str, Any] = {}
        names = part_names(rt.robot.config)
        for method, (rows, seconds) in _solve_all(rt, methods, posed, args.repeats).items():
            figures = name_parts(aggregate(rows), names)
            figures["frames_per_second_per_core"] = figures["frames"] / seconds
            figures["by_source"] = {source: name_parts(aggregate([r for r, s in zip(rows, sources) if s == source]),
                                                       names)
                                    for source in sorted(set(sources))}
            entry[method] = figures
            print(f"{robot_name:8s} {method:24s} {figures['frames_per_second_per_core']:7.0f} frames/s  "
                  + "  ".join(f"{k.replace('non_', 'n')[:12]} {figures[k]:5.1f}" for k in QUALITY_GOALS)
                  + f"  mpjpe {figures['mpjpe_cm']:5.2f} cm | independent "
                  + "  ".join(f"{figures[k]:5.1f}" for k in INDEPENDENT), flush=True)
        if "physink" in entry:
            physink = entry["physink"]
            met = {metric: bool(physink[metric] >= goal) for metric, goal in {**QUALITY_GOALS, **PLANTED_GOALS}.items()}
            if robot_name in SPEED_GOALS:
                met["frames_per_second_per_core"] = bool(physink["frames_per_second_per_core"] >= SPEED_GOALS[robot_name])
            if "ik" in entry:
                ratio = physink["frames_per_second_per_core"] / entry["ik"]["frames_per_second_per_core"]
                physink["ik_ratio"] = ratio
                met["ik_ratio"] = bool(ratio >= IK_RATIO_GOAL)
            entry["goals_met"] = met
            print(f"PhySINK {robot_name} goals: " + ", ".join(f"{k} {'met' if ok else 'NOT met'}"
                                                          for k, ok in met.items()), flush=True)
            if not met["motion_fidelity"] and all(key in physink for key in PER_PART):
                worst = [sorted(physink[key].items(), key=lambda item: -item[1])[:3] for key in PER_PART]
                print("  largest mean errors: keypoints " + ", ".join(f"{k} {v:.1f} cm" for k, v in worst[0])
                      + "; bones " + ", ".join(f"{k} {v:.1f} deg" for k, v in worst[1]), flush=True)
        result["robots"][robot_name] = entry
    result["seconds"] = time.perf_counter() - started
    return result


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--robots", default="g1,h1_2,g1_29dof")
    parser.add_argument("--repeats", type=int, default=3, help="solves per chunk and method; the fastest counts")
    parser.add_argument("--methods", default="", help="comma-separated (default: retarget.evaluate)")
    parser.add_argument("--synthetic", action="store_true", help="the synthetic default data instead")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides (e.g. retarget.methods.physink.skate=3000)")
