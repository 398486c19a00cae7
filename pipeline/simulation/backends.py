"""Backends that step ``N`` copies of a :class:`~pipeline.simulation.scene.Scene` in lock-step.

Both expose the same three operations on torch tensors, so the tracking environment does not
know which engine runs underneath:

* ``set_state(ids, qpos, qvel)``: put environments ``ids`` in a state (MuJoCo ``qpos``/``qvel``
  conventions: root position in the world, root quaternion wxyz, root linear velocity in the
  world frame, root angular velocity in the root frame, then hinge angles and rates);
* ``step(targets)``: hold the joint position targets (N, n) for ``decimation`` physics steps;
* ``read()``: the :class:`BodyState` after the last step.

:class:`CpuBackend` runs plain MuJoCo, one ``MjData`` per environment, on the calling thread.
:class:`WarpBackend` runs MuJoCo Warp (``mujoco_warp``), all environments in one batch on a GPU
(or, slowly, on the CPU for development), with the step captured as a CUDA graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from pipeline.simulation.scene import Scene


@dataclass
class BodyState:
    """State of every environment, world frame (Z-up, metres, seconds), quaternions wxyz."""

    body_pos: torch.Tensor  # (N, B, 3) origins of the tracked bodies
    body_quat: torch.Tensor  # (N, B, 4)
    body_lin_vel: torch.Tensor  # (N, B, 3) velocity of each body's origin
    body_ang_vel: torch.Tensor  # (N, B, 3)
    qpos: torch.Tensor  # (N, nq)
    qvel: torch.Tensor  # (N, nv)
    joint_torque: torch.Tensor  # (N, n) actuator torques of the last physics step


def body_velocities(xpos: torch.Tensor, cvel: torch.Tensor, com: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """World-frame linear velocity of body origins and angular velocity from MuJoCo's ``cvel``
    ((..., 6): angular then linear velocity of the point ``com``, the subtree centre of mass of
    the kinematic tree's root, in world-aligned axes): ``v(p) = v(c) + w x (p - c)``."""
    ang, lin = cvel[..., :3], cvel[..., 3:]
    return lin + torch.cross(ang, xpos - com, dim=-1), ang


class CpuBackend:
    """Plain MuJoCo on the CPU, environments stepped one after the other."""

    def __init__(self, scene: Scene, num_envs: int, decimation: int) -> None:
        import mujoco

        self._mujoco = mujoco
        self.scene = scene
        self.num_envs = num_envs
        self.decimation = decimation
        self.device = torch.device("cpu")
        self.datas = [mujoco.MjData(scene.model) for _ in range(num_envs)]
        self._bodies = scene.body_ids
        self._roots = scene.model.body_rootid[scene.body_ids]

    def set_state(self, ids: torch.Tensor, qpos: torch.Tensor, qvel: torch.Tensor) -> None:
        m = self.scene.model
        for row, i in enumerate(ids.tolist()):
            d = self.datas[i]
            self._mujoco.mj_resetData(m, d)
            d.qpos[:] = qpos[row].numpy()
            d.qvel[:] = qvel[row].numpy()
            d.ctrl[:] = d.qpos[7:]
            self._mujoco.mj_forward(m, d)

    def step(self, targets: torch.Tensor) -> None:
        m, mj = self.scene.model, self._mujoco
        ctrl = targets.detach().to(torch.float64).numpy()
        for d, u in zip(self.datas, ctrl):
            d.ctrl[:] = u
            mj.mj_step(m, d, nstep=self.decimation)
            # mj_step leaves the kinematics of the state before its last integration: refresh.
            mj.mj_kinematics(m, d)
            mj.mj_comPos(m, d)
            mj.mj_comVel(m, d)

    def read(self) -> BodyState:
        n, b = self.num_envs, len(self._bodies)
        m = self.scene.model
        xpos, xquat = np.empty((n, b, 3)), np.empty((n, b, 4))
        cvel, com = np.empty((n, b, 6)), np.empty((n, b, 3))
        qpos, qvel, torque = np.empty((n, m.nq)), np.empty((n, m.nv)), np.empty((n, m.nu))
        for i, d in enumerate(self.datas):
            xpos[i], xquat[i] = d.xpos[self._bodies], d.xquat[self._bodies]
            cvel[i], com[i] = d.cvel[self._bodies], d.subtree_com[self._roots]
            qpos[i], qvel[i], torque[i] = d.qpos, d.qvel, d.actuator_force
        t = {k: torch.from_numpy(v).float() for k, v in dict(xpos=xpos, xquat=xquat, cvel=cvel, com=com, qpos=qpos,
                                                             qvel=qvel, torque=torque).items()}
        lin, ang = body_velocities(t["xpos"], t["cvel"], t["com"])
        return BodyState(body_pos=t["xpos"], body_quat=t["xquat"], body_lin_vel=lin, body_ang_vel=ang,
                         qpos=t["qpos"], qvel=t["qvel"], joint_torque=t["torque"])


class WarpBackend:
    """MuJoCo Warp: all environments as the worlds of one batched model (``device``: a Warp
    device, ``cuda:0`` or ``cpu``). Contact and constraint buffers are sized per world."""

    def __init__(self, scene: Scene, num_envs: int, decimation: int, device: str = "cuda:0",
                 contacts_per_world: int = 64, constraints_per_world: int = 256) -> None:
        import mujoco_warp as mjw
        import warp as wp

        self._wp, self._mjw = wp, mjw
        self.scene = scene
        self.num_envs = num_envs
        self.decimation = decimation
        self._wp_device = wp.get_device(device)
        self.device = torch.device("cuda", self._wp_device.ordinal) if self._wp_device.is_cuda else torch.device("cpu")
        with wp.ScopedDevice(self._wp_device):
            self.m = mjw.put_model(scene.model)
            self.d = mjw.make_data(scene.model, nworld=num_envs, nconmax=contacts_per_world,
                                   njmax=constraints_per_world)
        self.t = {name: wp.to_torch(getattr(self.d, name)) for name in (
            "qpos", "qvel", "ctrl", "xpos", "xquat", "cvel", "subtree_com", "actuator_force", "qacc_warmstart")}
        self._bodies = torch.as_tensor(scene.body_ids, device=self.device)
        self._roots = torch.as_tensor(scene.model.body_rootid[scene.body_ids], device=self.device)
        self._graph = None

    def _advance(self) -> None:
        for _ in range(self.decimation):
            self._mjw.step(self.m, self.d)
        self._mjw.kinematics(self.m, self.d)
        self._mjw.com_pos(self.m, self.d)
        self._mjw.com_vel(self.m, self.d)

    def set_state(self, ids: torch.Tensor, qpos: torch.Tensor, qvel: torch.Tensor) -> None:
        ids = ids.to(self.device)
        self.t["qpos"][ids] = qpos.to(self.device, self.t["qpos"].dtype)
        self.t["qvel"][ids] = qvel.to(self.device, self.t["qvel"].dtype)
        self.t["ctrl"][ids] = self.t["qpos"][ids, 7:]
        self.t["qacc_warmstart"][ids] = 0.0
        with self._wp.ScopedDevice(self._wp_device):
            self._mjw.forward(self.m, self.d)

    def step(self, targets: torch.Tensor) -> None:
        self.t["ctrl"].copy_(targets.to(self.device, self.t["ctrl"].dtype))
        wp = self._wp
        with wp.ScopedDevice(self._wp_device):
            if not self._wp_device.is_cuda:
                self._advance()
                return
            if self._graph is None:
                self._advance()  # compiles every kernel before capture
                with wp.ScopedCapture() as capture:
                    self._advance()
                self._graph = capture.graph
            else:
                wp.capture_launch(self._graph)

    def read(self) -> BodyState:
        t = self.t
        xpos, xquat = t["xpos"][:, self._bodies], t["xquat"][:, self._bodies]
        cvel, com = t["cvel"][:, self._bodies], t["subtree_com"][:, self._roots]
        lin, ang = body_velocities(xpos, cvel, com)
        return BodyState(body_pos=xpos.clone(), body_quat=xquat.clone(), body_lin_vel=lin, body_ang_vel=ang,
                         qpos=t["qpos"].clone(), qvel=t["qvel"].clone(), joint_torque=t["actuator_force"].clone())


def make_backend(kind: str, scene: Scene, num_envs: int, decimation: int, device: str = "cpu"):
    """``kind`` ``cpu`` (plain MuJoCo) or ``warp`` (MuJoCo Warp on ``device``)."""
    if kind == "cpu":
        return CpuBackend(scene, num_envs, decimation)
    if kind == "warp":
        return WarpBackend(scene, num_envs, decimation, device=device)
    raise ValueError(f"unknown simulation backend {kind!r}; choose cpu or warp")
