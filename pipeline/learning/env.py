"""The motion-tracking environment: ``N`` robots, each imitating a clip of the motion library.

An rsl-rl ``VecEnv``. Physics runs at ``1 / timestep`` (200 Hz), the policy at ``1 / (timestep *
decimation)`` (50 Hz), the library's rate. An episode starts at a random frame of a random clip
in the reference state there (reference-state initialisation) and ends when tracking is lost
(:func:`~pipeline.learning.mdp.terminations.tracking_lost`), at the clip's last frame or after
``max_episode_seconds`` (the last two are time-outs, bootstrapped by PPO).

Actions are joint position targets around the default pose, ``q* = q_default + scale * a``
(``scale`` per joint, see :class:`~pipeline.robots.config.ActuationConfig`). Observation groups
(a ``TensorDict``): ``policy`` (proprioception + full-body goal of the future reference frames,
the teacher's and critic's input), ``student`` (proprioception + pelvis-only goal) and
``reference_action`` (the action whose targets are the next reference joint angles: PD replay;
the teacher acts around it, see :mod:`pipeline.learning.models`).

Environment tensors never need gradients: every method that changes them runs in
``torch.inference_mode`` (as rsl-rl's rollouts do), so they can be stepped from anywhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch
from tensordict import TensorDict

from pipeline.learning.mdp import Reference, State, observations, rewards, terminations
from pipeline.learning.models import REFERENCE_ACTION
from pipeline.learning.motion_library import MotionLibrary
from pipeline.simulation.backends import make_backend
from pipeline.simulation.scene import Scene

from rsl_rl.env import VecEnv


@dataclass(frozen=True)
class RewardTerm:
    """``weight * term``; ``k`` is the sharpness of exponential tracking terms (``exp(-k e)``)."""

    weight: float
    k: float | None = None


@dataclass(frozen=True)
class TerminationConfig:
    body_error_m: float = 0.25  # mean distance of the tracked bodies to their reference
    root_height_m: float = 0.25


def _paper_rewards() -> dict[str, RewardTerm]:
    """Paper Table 9."""
    return {"body_position": RewardTerm(0.5, 100.0), "root_height": RewardTerm(0.2, 100.0),
            "body_rotation": RewardTerm(0.3, 10.0), "body_velocity": RewardTerm(0.1, 0.5),
            "body_angular_velocity": RewardTerm(0.1, 0.1), "power": RewardTerm(-1e-5),
            "action_rate": RewardTerm(-0.2)}


@dataclass(frozen=True)
class EnvConfig:
    num_envs: int = 64
    timestep: float = 0.005
    decimation: int = 4
    future_steps: tuple[int, ...] = tuple(range(1, 16))  # control steps ahead in the goal
    max_episode_seconds: float = 10.0
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    rewards: dict[str, RewardTerm] = field(default_factory=_paper_rewards)
    backend: str = "cpu"  # cpu | warp
    device: str = "cpu"  # the Warp device (and the tensors' device) for backend warp
    seed: int = 0

    @property
    def control_dt(self) -> float:
        return self.timestep * self.decimation


class TrackingEnv(VecEnv):
    """See the module docstring. ``library`` holds the clips to sample (at the control rate)."""

    def __init__(self, scene: Scene, library: MotionLibrary, cfg: EnvConfig, auto_reset: bool = True) -> None:
        if abs(library.fps * cfg.control_dt - 1.0) > 1e-6:
            raise ValueError(f"library rate {library.fps} Hz differs from the control rate {1 / cfg.control_dt} Hz")
        if tuple(library.body_names) != scene.body_names:
            raise ValueError("the motion library's bodies differ from the scene's: rebuild the library")
        if library.num_clips == 0:
            raise ValueError("the motion library has no clips")
        self.cfg = cfg
        self.scene = scene
        self.library = library
        self.auto_reset = auto_reset
        self.backend = make_backend(cfg.backend, scene, cfg.num_envs, cfg.decimation, cfg.device)
        self.device = self.backend.device
        self.num_envs = cfg.num_envs
        self.num_actions = scene.num_joints
        self.max_episode_length = int(round(cfg.max_episode_seconds / cfg.control_dt))
        dev = self.device
        self._ref = {k: torch.as_tensor(getattr(library, k), dtype=torch.float32, device=dev)
                     for k in ("qpos", "qvel", "body_pos", "body_quat", "body_lin_vel", "body_ang_vel")}
        self._starts = torch.as_tensor(library.starts, device=dev)
        self._lengths = torch.as_tensor(library.lengths, device=dev)
        self._offsets = torch.as_tensor((0, *cfg.future_steps), device=dev)
        self._default = torch.as_tensor(scene.default_pose, dtype=torch.float32, device=dev)
        self._scale = torch.as_tensor(scene.action_scale, dtype=torch.float32, device=dev)
        self._generator = torch.Generator(device=dev).manual_seed(cfg.seed)
        n = self.num_envs
        self.clip = torch.zeros(n, dtype=torch.long, device=dev)
        self.frame0 = torch.zeros(n, dtype=torch.long, device=dev)
        self.episode_length_buf = torch.zeros(n, dtype=torch.long, device=dev)
        self.episode_return = torch.zeros(n, device=dev)
        self.action = torch.zeros(n, self.num_actions, device=dev)
        self.last_action = torch.zeros_like(self.action)
        self.common_step_counter = 0
        #: every finished episode: (step counter at its end, return, length in steps, lost tracking)
        self.finished: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self._state: State | None = None
        self.reset_envs(torch.arange(n, device=dev))

    # ----------------------------------------------------------------------------- reference
    def frame_index(self, offsets: torch.Tensor | None = None) -> torch.Tensor:
        """Library frame indices (N, K) of the reference ``offsets`` control steps from now,
        held at each clip's last frame."""
        offsets = self._offsets if offsets is None else offsets
        now = self.frame0 + self.episode_length_buf
        last = self._lengths[self.clip] - 1
        return self._starts[self.clip, None] + torch.minimum(now[:, None] + offsets[None], last[:, None])

    def reference(self) -> tuple[Reference, Reference]:
        """The reference now (K = 1) and at the future goal steps."""
        idx = self.frame_index()
        fields = {k: self._ref[k][idx] for k in ("body_pos", "body_quat", "body_lin_vel", "body_ang_vel")}
        fields["joint_pos"] = self._ref["qpos"][idx][..., 7:]
        fields["time"] = (self._offsets.float() * self.cfg.control_dt).expand(self.num_envs, -1)
        return (Reference(**{k: v[:, :1] for k, v in fields.items()}),
                Reference(**{k: v[:, 1:] for k, v in fields.items()}))

    def reference_joint_targets(self) -> torch.Tensor:
        """Reference joint angles (N, n) at the next control step (the PD-replay action)."""
        idx = self.frame_index(torch.ones(1, dtype=torch.long, device=self.device))[:, 0]
        return self._ref["qpos"][idx, 7:]

    # ----------------------------------------------------------------------------- state
    def _read_state(self) -> State:
        s = self.backend.read()
        return State(body_pos=s.body_pos, body_quat=s.body_quat, body_lin_vel=s.body_lin_vel,
                     body_ang_vel=s.body_ang_vel, joint_pos=s.qpos[:, 7:], joint_vel=s.qvel[:, 6:],
                     joint_torque=s.joint_torque, action=self.action, last_action=self.last_action)

    @torch.inference_mode()
    def reset_to(self, ids: torch.Tensor, clips: torch.Tensor, frames: torch.Tensor) -> None:
        """Start environments ``ids`` at ``frames`` of ``clips`` in the reference state."""
        self.clip[ids], self.frame0[ids] = clips, frames
        self.episode_length_buf[ids] = 0
        self.episode_return[ids] = 0.0
        self.action[ids] = 0.0
        self.last_action[ids] = 0.0
        idx = self._starts[clips] + frames
        self.backend.set_state(ids, self._ref["qpos"][idx], self._ref["qvel"][idx])
        self._state = None

    def reset_envs(self, ids: torch.Tensor) -> None:
        """Reference-state initialisation: a uniformly random clip, a uniformly random frame that
        leaves at least one step to go."""
        if len(ids) == 0:
            return
        g = self._generator
        clips = torch.randint(self.library.num_clips, (len(ids),), generator=g, device=self.device)
        span = (self._lengths[clips] - 1).clamp(min=1)
        frames = (torch.rand(len(ids), generator=g, device=self.device) * span).long()
        self.reset_to(ids, clips, frames)

    # ----------------------------------------------------------------------------- VecEnv
    def _observations(self, state: State) -> TensorDict:
        now, future = self.reference()
        proprio = observations.proprioception(state)
        return TensorDict({
            "policy": torch.cat([proprio, observations.full_goal(state, future)], dim=-1),
            "student": torch.cat([proprio, observations.pelvis_goal(state, future)], dim=-1),
            REFERENCE_ACTION: (self.reference_joint_targets() - self._default) / self._scale,
        }, batch_size=[self.num_envs], device=self.device)

    @property
    def state(self) -> State:
        """The robots' state now."""
        if self._state is None:
            self._state = self._read_state()
        return self._state

    @torch.inference_mode()
    def get_observations(self) -> TensorDict:
        return self._observations(self.state)

    @torch.inference_mode()
    def step_targets(self, targets: torch.Tensor):
        """One control step with joint position targets (N, n) given directly (rad)."""
        self.backend.step(targets)
        self.episode_length_buf += 1
        self.common_step_counter += 1
        state = self._read_state()
        now, _ = self.reference()
        terms = {}
        reward = torch.zeros(self.num_envs, device=self.device)
        for name, term in self.cfg.rewards.items():
            fn = rewards.TERMS[name]
            value = fn(state, now) if term.k is None else fn(state, now, term.k)
            terms[name] = value
            reward += term.weight * value
        lost = terminations.tracking_lost(state, now, self.cfg.termination.body_error_m,
                                          self.cfg.termination.root_height_m)
        clip_end = self.frame0 + self.episode_length_buf >= self._lengths[self.clip] - 1
        time_out = (clip_end | (self.episode_length_buf >= self.max_episode_length)) & ~lost
        dones = lost | time_out
        self.episode_return += reward
        log = {f"/reward/{k}": v.mean() for k, v in terms.items()}
        log["/tracking/mean_body_error_m"] = terminations.mean_body_error(state, now).mean()
        log["/tracking/lost"] = lost.float().mean()
        extras = {"time_outs": time_out, "log": log}
        self._state = state
        if self.auto_reset:
            ids = dones.nonzero().flatten()
            if len(ids):
                self.finished.append((np.full(len(ids), self.common_step_counter),
                                      self.episode_return[ids].cpu().numpy(),
                                      self.episode_length_buf[ids].cpu().numpy(), lost[ids].cpu().numpy()))
                self.reset_envs(ids)
        self.last_action = self.action.clone()
        return self._observations(self.state), reward, dones, extras

    @torch.inference_mode()
    def step(self, actions: torch.Tensor):
        # a copy: rsl-rl stores ``actions`` after this call, and resets zero ``self.action`` in place
        self.action = actions.to(self.device, torch.float32, copy=True)
        return self.step_targets(self._default + self._scale * self.action)

    def episode_log(self) -> dict[str, np.ndarray]:
        """Every finished episode so far: ``step`` (control steps since creation at its end),
        ``return``, ``length`` (control steps) and ``lost`` (ended by losing track)."""
        if not self.finished:
            return {k: np.zeros(0) for k in ("step", "return", "length", "lost")}
        cols = [np.concatenate(c) for c in zip(*self.finished)]
        return dict(zip(("step", "return", "length", "lost"), cols))
