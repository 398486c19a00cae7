"""Settings of policy learning and evaluation (``conf/train/<name>.yaml``, the ``train`` group).

``cpu_demo`` (the default) trains one robot on a handful of clips in minutes on 2 cores;
``gpu`` holds paper-scale settings on MuJoCo Warp. The rsl-rl runner settings are rsl-rl's own
dictionaries, passed through verbatim.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.learning.env import EnvConfig
from pipeline.learning.split import CategoryThresholds


@dataclass(frozen=True)
class LibraryConfig:
    fps: float = 50.0  # the control rate: 1 / (env.timestep * env.decimation)
    test_fraction: float = 0.1  # clips held out of training (see pipeline.learning.split)
    categories: CategoryThresholds = field(default_factory=CategoryThresholds)


@dataclass(frozen=True)
class PolicyConfig:
    iterations: int
    seed: int = 0
    runner: dict = field(default_factory=dict)  # rsl-rl runner configuration


@dataclass(frozen=True)
class EvaluationConfig:
    thresholds: tuple[float, ...] = (0.15, 0.5)  # metres
    num_envs: int = 32  # clips simulated at once
    policies: tuple[str, ...] = ("pd_replay", "teacher", "student")


@dataclass(frozen=True)
class TrainConfig:
    name: str
    robots: tuple[str, ...]  # the robots trained (each one gets its own stages)
    library: LibraryConfig
    env: EnvConfig
    teacher: PolicyConfig
    student: PolicyConfig
    servo_frequency_hz: float | None = None  # None: the robot's actuation.natural_frequency_hz
    train_clips_per_category: int | None = None  # None: every training clip
    probe_envs: int = 32  # fixed starts of the learning probe (pipeline.learning.train.probe)
    probe_seed: int = 1
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
