"""Build the caches the tests need, once per machine, before them (``make test`` runs this):

* Anny's body-model cache (``$ANNY_CACHE_DIR``, default ``~/.cache/anny``; the first Anny model
  of a machine takes about a minute and a few GB of memory to build it);
* MuJoCo Warp's compiled kernels (``~/.cache/warp``), by stepping the G1 tracking environment on
  Warp's CPU device exactly as the Warp test does, when mujoco-warp is installed.

``python -m pipeline.caches`` builds both at once, in two processes, and prints how long each took.
"""

from __future__ import annotations

import importlib.util
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Callable

from pipeline.parallel import single_thread


def warm_warp() -> None:
    """A few PD-replay steps of the G1 environment on MuJoCo Warp's CPU device."""
    from dataclasses import replace

    import torch
    from omegaconf import OmegaConf

    from pipeline.config import build, compose
    from pipeline.learning.config import TrainConfig
    from pipeline.learning.evaluate import pd_replay
    from pipeline.learning.motion_library import standing_library
    from pipeline.learning.train import make_env
    from pipeline.robots.config import RobotConfig

    cfg = compose([])
    robot = build(RobotConfig, OmegaConf.to_container(cfg.robots.g1, resolve=True))
    train = build(TrainConfig, OmegaConf.to_container(cfg.train, resolve=True))
    library = standing_library(robot, 1.0, train.library.fps, train.library.categories)
    warp = replace(train, env=replace(train.env, backend="warp", device="cpu"))
    env = make_env(robot, library, warp, num_envs=2, auto_reset=False)
    env.reset_to(torch.arange(2), torch.zeros(2, dtype=torch.long), torch.zeros(2, dtype=torch.long))
    obs = env.get_observations()
    for _ in range(3):
        obs, *_ = pd_replay(env, obs)


def _timed(build: Callable[[], None]) -> float:
    """``build()`` in this worker, held to one thread; the seconds it took."""
    single_thread()
    start = time.perf_counter()
    build()
    return time.perf_counter() - start


def main() -> None:
    """Both caches at once, in two processes (each is one core's work: 1.5 to 3 minutes on a new
    machine)."""
    from pipeline.body_models.anny_body import build_cache

    jobs = {"Anny cache ready": build_cache}
    if importlib.util.find_spec("mujoco_warp") is None:
        print("mujoco-warp is not installed: no Warp kernels to compile")
    else:
        jobs["MuJoCo Warp kernels compiled"] = warm_warp
    with ProcessPoolExecutor(max_workers=len(jobs), mp_context=get_context("spawn")) as pool:
        futures = {what: pool.submit(_timed, job) for what, job in jobs.items()}
        for what, future in futures.items():
            print(f"{what} ({future.result():.0f} s)")


if __name__ == "__main__":
    main()
