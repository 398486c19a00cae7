"""The paper's IK baseline: per-frame inverse kinematics with mink (differential IK on MuJoCo).

Setting (the paper does not state one): position-only frame tasks on the robot's keypoints
(cost 1), a posture task towards the default pose (cost ``posture_cost``), and mink's
``ConfigurationLimit`` on the MJCF joint ranges scaled by ``limit_factor`` (98%, as for every
method); no velocity limit, no ground or contact terms. IK gets no shape adaptation: the human
skeleton is scaled uniformly by the robot/human leg-length ratio. Each frame starts from the
previous frame's solution and takes ``iterations`` IK steps of ``dt``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.robots.model import RobotModel
from pipeline.rotations import quat_to_matrix


@dataclass(frozen=True)
class IkSettings:
    posture_cost: float = 0.01
    iterations: int = 4
    dt: float = 0.1
    damping: float = 1e-3
    solver: str = "daqp"


class MinkIk:
    """mink IK for one robot: the MJCF with a site at every robot point (a stock MJCF works)."""

    def __init__(self, robot: RobotModel, settings: IkSettings) -> None:
        import mink
        import mujoco

        spec = mujoco.MjSpec.from_file(str(robot.path))
        for name, point in robot.config.points.items():
            spec.body(point.link).add_site(name=f"retarget_{name}", pos=list(point.offset))
        model = spec.compile()
        hinges = [model.joint(n).id for n in robot.joint_names]
        model.jnt_range[hinges] *= robot.config.limit_factor
        self.robot, self.settings, self.mink = robot, settings, mink
        self.model = model
        self.configuration = mink.Configuration(model)
        names = [robot.point_names[i] for i in robot.keypoint_points]
        self.tasks = [mink.FrameTask(f"retarget_{n}", "site", position_cost=1.0, orientation_cost=0.0)
                      for n in names]
        self.posture = mink.PostureTask(model, cost=settings.posture_cost)
        self.limits = [mink.ConfigurationLimit(model)]

    def solve(self, keypoints: np.ndarray, root_pos: np.ndarray, root_quat_wxyz: np.ndarray) -> np.ndarray:
        """MuJoCo ``qpos`` (T, nq) tracking keypoints (T, K, 3), starting at the given root."""
        mink, s = self.mink, self.settings
        q = np.zeros(self.model.nq)
        q[:3], q[3:7] = root_pos, root_quat_wxyz
        q[7:] = self.robot.pose_vector(self.robot.config.default_pose)
        self.configuration.update(q)
        self.posture.set_target(q.copy())
        out = np.empty((len(keypoints), self.model.nq))
        for t in range(len(keypoints)):
            for task, target in zip(self.tasks, keypoints[t]):
                task.set_target(mink.SE3.from_translation(target))
            for _ in range(s.iterations):
                velocity = mink.solve_ik(self.configuration, [*self.tasks, self.posture], s.dt,
                                         s.solver, damping=s.damping, limits=self.limits)
                self.configuration.integrate_inplace(velocity, s.dt)
            out[t] = self.configuration.q
        return out


def qpos_to_trajectory(qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Root positions, root rotation matrices and joint angles of MuJoCo ``qpos`` (wxyz)."""
    return qpos[:, :3].copy(), quat_to_matrix(qpos[:, 3:7]), qpos[:, 7:].copy()
