"""Benchmark ``sim``: the tracking environment's throughput on one core, with and without PPO.

Reads the motion library the pipeline built (``dvc repro`` first) for ``--robot``, then measures
on one thread: policy (control) steps per second of the environment alone (PD replay, for each
``--num-envs``), of PPO training (rollouts and updates, the ``train`` config's teacher settings),
and evaluation rollouts (whole held-out clips from their first frame) per second. ``--backend
warp --device cuda:0`` measures MuJoCo Warp instead (one GPU; no PPO there unless ``--ppo``).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from pipeline.bench import machine


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--robot", default="g1")
    parser.add_argument("--num-envs", type=int, nargs="+", default=[1, 16, 64])
    parser.add_argument("--steps", type=int, default=200, help="control steps per measurement")
    parser.add_argument("--ppo-iterations", type=int, default=5)
    parser.add_argument("--backend", default="cpu", choices=["cpu", "warp"])
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--json", type=Path)
    parser.add_argument("overrides", nargs="*", help="Hydra overrides (e.g. train=gpu)")


def run(args: argparse.Namespace) -> dict[str, Any]:
    import torch
    from omegaconf import OmegaConf

    from pipeline.config import build, compose
    from pipeline.learning.config import TrainConfig
    from pipeline.learning.evaluate import evaluate_clips, pd_replay
    from pipeline.learning.motion_library import MotionLibrary
    from pipeline.learning.train import make_env, make_runner, training_clips
    from pipeline.robots.config import RobotConfig

    torch.set_num_threads(1)
    cfg = compose(args.overrides)
    train = build(TrainConfig, OmegaConf.to_container(cfg.train, resolve=True))
    train = replace(train, env=replace(train.env, backend=args.backend, device=args.device))
    robot = build(RobotConfig, OmegaConf.to_container(cfg.robots[args.robot], resolve=True))
    path = Path(str(cfg.catalog.datasets.motion_library.path)) / f"robot={args.robot}" / "library.npz"
    if not path.exists():
        raise SystemExit(f"{path} is missing: run `dvc repro` first (its motion_library stage builds it)")
    library = MotionLibrary.load(path)
    clips = training_clips(library, None)
    result: dict[str, Any] = {"benchmark": "sim", "machine": machine(), "robot": args.robot,
                              "backend": args.backend, "device": args.device, "config": train.name,
                              "library_clips": library.num_clips, "environment": {}}
    for n in args.num_envs:
        env = make_env(robot, clips, train, num_envs=n)
        obs = env.get_observations()
        obs, *_ = env.step(obs["reference_action"])  # warm-up (Warp compiles its kernels here)
        start = time.perf_counter()
        for _ in range(args.steps):
            obs, *_ = env.step(obs["reference_action"])
        seconds = time.perf_counter() - start
        result["environment"][str(n)] = {"policy_steps_per_second": n * args.steps / seconds,
                                         "physics_steps_per_second": n * args.steps * train.env.decimation / seconds}
        print(f"{n:5d} envs: {n * args.steps / seconds:9.0f} policy steps/s "
              f"({n * args.steps * train.env.decimation / seconds:.0f} physics steps/s)")

    env = make_env(robot, clips, train)
    runner = make_runner("teacher", env, train.teacher.runner, seed=0)
    runner.learn(1)  # warm-up
    first = env.common_step_counter
    start = time.perf_counter()
    runner.learn(args.ppo_iterations)
    seconds = time.perf_counter() - start
    steps = (env.common_step_counter - first) * env.num_envs
    result["ppo"] = {"num_envs": env.num_envs, "iterations": args.ppo_iterations,
                     "policy_steps_per_second": steps / seconds, "seconds_per_iteration": seconds / args.ppo_iterations}
    print(f"PPO ({env.num_envs} envs): {steps / seconds:.0f} policy steps/s, "
          f"{seconds / args.ppo_iterations:.2f} s/iteration")

    held_out = [c for c in range(library.num_clips) if library.splits[c] != "train"] or [0]
    env = make_env(robot, library, train, num_envs=train.evaluation.num_envs, auto_reset=False)
    start = time.perf_counter()
    rows = evaluate_clips(env, pd_replay, held_out, "body", train.evaluation.thresholds)
    seconds = time.perf_counter() - start
    rollouts = rows.drop_duplicates("chunk_id")  # one row per clip and threshold; one rollout per clip
    result["evaluation"] = {"clips": len(rollouts), "rollouts_per_second": len(rollouts) / seconds,
                            "policy_steps_per_second": float(rollouts.evaluated_steps.sum()) / seconds,
                            "num_envs": train.evaluation.num_envs}
    print(f"evaluation: {len(rollouts) / seconds:.2f} rollouts/s ({rollouts.evaluated_steps.sum() / seconds:.0f} "
          f"steps/s, {len(rollouts)} clips; rollouts stop when every threshold has failed)")
    return result
