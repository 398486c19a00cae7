"""Training the tracking policies with rsl-rl-lib: a PPO teacher on the full-body goal and a
pelvis-only student distilled from it (DAgger: the student acts, the teacher labels).

Runner settings are rsl-rl's own configuration dictionaries (``conf/train/*.yaml`` hold them
verbatim: ``num_steps_per_env``, ``obs_groups``, ``algorithm``, ``actor``/``critic`` or
``student``/``teacher``), so every rsl-rl option is available. Observation groups come from
:class:`~pipeline.learning.env.TrackingEnv`: ``policy`` (full goal) and ``student`` (pelvis goal).

Learning progress is measured by :func:`probe`: the deterministic policy run from fixed
reference-state starts until it loses track or its clip ends, before and after training. Unlike
statistics of the episodes that happen to finish during an iteration (short ones finish first,
so early iterations look worse than they are), the probe compares like with like.
"""

from __future__ import annotations

import copy
import io
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd
import torch

from pipeline.io.parquet import atomic_write_bytes
from pipeline.learning.config import PolicyConfig, TrainConfig
from pipeline.learning.env import TrackingEnv
from pipeline.learning.evaluate import policy_controller
from pipeline.learning.motion_library import MotionLibrary
from pipeline.robots.config import RobotConfig
from pipeline.simulation.scene import build_scene


def seed_everything(seed: int) -> None:
    """Seed torch and numpy (network initialisation, sampling)."""
    torch.manual_seed(seed)
    np.random.seed(seed)


def make_runner(kind: str, env: TrackingEnv, runner_cfg: dict, seed: int,
                teacher_checkpoint: str | Path | None = None):
    """An rsl-rl runner on ``env``: ``teacher`` (PPO, ``OnPolicyRunner``) or ``student``
    (``DistillationRunner``, whose teacher is loaded from ``teacher_checkpoint``, a
    :func:`save_checkpoint` file of a teacher). Networks are initialised from ``seed``."""
    from rsl_rl.runners import DistillationRunner, OnPolicyRunner

    seed_everything(seed)
    cls = {"teacher": OnPolicyRunner, "student": DistillationRunner}[kind]
    cfg = copy.deepcopy(runner_cfg)
    cfg.setdefault("save_interval", 10**9)
    runner = cls(env, cfg, log_dir=cfg.pop("log_dir", None), device=str(env.device))
    if teacher_checkpoint is not None:
        loaded = torch.load(str(teacher_checkpoint), weights_only=False, map_location=str(env.device))
        runner.alg.load(loaded, {"teacher": True}, strict=True)
    return runner


def save_checkpoint(runner, path: str | Path, infos: dict | None = None) -> None:
    """Write the runner's models and optimiser state to ``path`` atomically (no half-written
    checkpoint survives an interruption)."""
    saved = runner.alg.save()
    saved["iter"] = runner.current_learning_iteration
    saved["infos"] = infos
    buffer = io.BytesIO()
    torch.save(saved, buffer)
    atomic_write_bytes(path, buffer.getvalue())


def load_policy(kind: str, checkpoint: str | Path, env: TrackingEnv, runner_cfg: dict) -> Callable:
    """The deterministic policy (observations -> actions) of a ``teacher`` or ``student``
    checkpoint, for ``env``'s observation layout."""
    runner = make_runner(kind, env, runner_cfg, seed=0)
    loaded = torch.load(str(checkpoint), weights_only=False, map_location=str(env.device))
    if kind == "student":
        runner.alg.load(loaded, {"student": True, "teacher": True}, strict=True)
    else:
        runner.alg.load(loaded, {"actor": True, "critic": True}, strict=True)
    return runner.get_inference_policy(device=str(env.device))


@torch.inference_mode()
def probe(env: TrackingEnv, controller: Callable, clips: torch.Tensor, frames: torch.Tensor) -> dict[str, float]:
    """Mean episode length (control steps) and return of ``controller`` (see
    :mod:`pipeline.learning.evaluate`) from the given starts
    (one per environment of ``env``, which must not auto-reset), each run until it loses track,
    reaches its clip's end or ``env.max_episode_length``."""
    if env.auto_reset:
        raise ValueError("probe needs an environment created with auto_reset=False")
    ids = torch.arange(env.num_envs, device=env.device)
    env.reset_to(ids, clips, frames)
    obs = env.get_observations()
    alive = torch.ones(env.num_envs, dtype=torch.bool, device=env.device)
    length = torch.zeros(env.num_envs, device=env.device)
    ret = torch.zeros(env.num_envs, device=env.device)
    for _ in range(env.max_episode_length):
        obs, reward, done, _ = controller(env, obs)
        ret += torch.where(alive, reward, 0.0)
        length += alive.float()
        alive &= ~done
        if not alive.any():
            break
    return {"mean_episode_length": float(length.mean()), "mean_episode_return": float(ret.mean())}


def probe_starts(env: TrackingEnv, seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """One fixed (clip, frame) start per environment, drawn with ``seed``."""
    g = torch.Generator().manual_seed(seed)
    lengths = torch.as_tensor(env.library.lengths)
    clips = torch.randint(env.library.num_clips, (env.num_envs,), generator=g)
    frames = (torch.rand(env.num_envs, generator=g) * (lengths[clips] - 1).clamp(min=1)).long()
    return clips.to(env.device), frames.to(env.device)


def training_curve(episodes: dict[str, np.ndarray], steps_per_iteration: int) -> pd.DataFrame:
    """Per training iteration, the episodes that ended in it (``TrackingEnv.episode_log``):
    count, mean return, mean length (control steps), fraction that lost track."""
    frame = pd.DataFrame({"iteration": (np.asarray(episodes["step"]) - 1) // steps_per_iteration,
                          "return": episodes["return"], "length": episodes["length"],
                          "lost": np.asarray(episodes["lost"], dtype=float)})
    return (frame.groupby("iteration")
            .agg(episodes=("return", "size"), mean_episode_return=("return", "mean"),
                 mean_episode_length=("length", "mean"), lost_fraction=("lost", "mean"))
            .reset_index())


def training_clips(library: MotionLibrary, per_category: int | None) -> MotionLibrary:
    """The ``train`` split of ``library``; with ``per_category``, only the first that many clips
    (by chunk id) of each motion category: the handful of a CPU demo."""
    train = library.splits == "train"
    if per_category is None:
        return library.select(train)
    keep = np.zeros(library.num_clips, dtype=bool)
    for category in np.unique(library.categories[train]):
        ids = np.flatnonzero(train & (library.categories == category))
        keep[ids[np.argsort(library.chunk_ids[ids], kind="stable")][:per_category]] = True
    return library.select(keep)


def make_env(robot: RobotConfig, library: MotionLibrary, cfg: TrainConfig, num_envs: int | None = None,
             auto_reset: bool = True) -> TrackingEnv:
    """A tracking environment of ``robot`` over ``library`` with the settings of ``cfg``
    (``num_envs`` overrides ``cfg.env.num_envs``)."""
    from dataclasses import replace

    scene = build_scene(robot.mjcf, robot, cfg.env.timestep, cfg.servo_frequency_hz)
    env_cfg = cfg.env if num_envs is None else replace(cfg.env, num_envs=num_envs)
    return TrackingEnv(scene, library, env_cfg, auto_reset=auto_reset)


def train_policy(kind: str, env: TrackingEnv, probe_env: TrackingEnv, cfg: PolicyConfig, probe_seed: int,
                 teacher_checkpoint: str | Path | None = None):
    """Train a ``teacher`` (PPO) or ``student`` (distillation from ``teacher_checkpoint``) for
    ``cfg.iterations`` on ``env``. Returns the runner, the learning record (the :func:`probe`
    on ``probe_env`` before and after training, iterations, environment steps, seconds) and the
    training curve (:func:`training_curve`)."""
    import time

    runner = make_runner(kind, env, cfg.runner, cfg.seed, teacher_checkpoint)
    starts = probe_starts(probe_env, probe_seed)
    device = str(env.device)
    before = probe(probe_env, policy_controller(runner.get_inference_policy(device=device)), *starts)
    first_step = env.common_step_counter
    start = time.perf_counter()
    runner.learn(cfg.iterations)
    seconds = time.perf_counter() - start
    after = probe(probe_env, policy_controller(runner.get_inference_policy(device=device)), *starts)
    steps = int(cfg.runner["num_steps_per_env"])
    episodes = env.episode_log()
    episodes["step"] = np.asarray(episodes["step"]) - first_step
    record = {"probe_before": before, "probe_after": after, "iterations": cfg.iterations,
              "env_steps": int(env.common_step_counter - first_step) * env.num_envs, "seconds": seconds}
    return runner, record, training_curve(episodes, steps)
