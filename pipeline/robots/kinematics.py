"""Positions and Jacobians of a robot's named points over whole trajectories, from Pinocchio.

Per frame, Pinocchio computes the joint placements and the stack of joint Jacobians in the world
frame (``computeJointJacobians``); the points and their Jacobians follow in numpy, vectorised
over frames and points: a point ``p`` on joint ``j`` has the world Jacobian
``J_lin - [p]x J_ang`` restricted to the joints that support ``j`` (Pinocchio's WORLD frame
Jacobian gives the velocity of the point at the world origin). Its columns are Pinocchio's
velocity coordinates (root linear and angular velocity in the root frame, then joint rates).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.robots.model import RobotModel


def _skew(v: np.ndarray) -> np.ndarray:
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


class Kinematics:
    """A reusable workspace (Pinocchio ``Data``) for one robot; not thread-safe."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.data = robot.model.createData()
        self._joints = [int(j) for j in np.unique(robot.point_joint)]
        self._slot = np.searchsorted(self._joints, robot.point_joint)

    def _placements(self, q: np.ndarray, jacobians: bool):
        """World placements (T, J, 4, 4) of the joints carrying points, and (optionally) the
        joint Jacobian stacks (T, 6, nv), one Pinocchio call per frame."""
        model, data, joints = self.robot.model, self.data, self._joints
        placements: list[np.ndarray] = []
        stacks: list[np.ndarray] = []
        oMi = data.oMi
        for config in q:
            if jacobians:
                pin.computeJointJacobians(model, data, config)
                stacks.append(data.J.copy())
            else:
                pin.forwardKinematics(model, data, config)
            placements.extend([oMi[j].np for j in joints])
        shape = (len(q), len(joints), 4, 4)
        return np.array(placements).reshape(shape), (np.array(stacks) if jacobians else None)

    def points(self, q: np.ndarray) -> np.ndarray:
        """World positions (T, P, 3) of every robot point for configurations (T, nq)."""
        placement, _ = self._placements(q, jacobians=False)
        return self._positions(placement)

    def _positions(self, placement: np.ndarray) -> np.ndarray:
        m = placement[:, self._slot]
        return np.einsum("tpij,pj->tpi", m[..., :3, :3], self.robot.point_offset) + m[..., :3, 3]

    def points_and_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (T, P, 3) and world Jacobians (T, P, 3, nv) of every robot point."""
        placement, jac = self._placements(q, jacobians=True)
        pos = self._positions(placement)
        lin = jac[:, None, :3, :] - _skew(pos) @ jac[:, None, 3:, :]
        return pos, lin * self.robot.point_support[None, :, None, :]
