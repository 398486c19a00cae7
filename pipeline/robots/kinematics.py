"""Positions and Jacobians of a robot's named points over whole trajectories, from Pinocchio.

Per configuration, one Pinocchio call fills a contiguous matrix that is read in one piece, and
the rest follows from it in numpy:

* joint placements from ``computeStaticRegressor``, whose (3, 4 (njoints - 1)) result is, joint
  by joint, ``[translation, rotation] / total mass`` of the joint frames in the world (the
  static regressor maps each body's first mass moments to the centre of mass; it is exactly the
  stack of placements, scaled). Reading it costs one copy, where reading ``data.oMi`` element by
  element costs a Python object per joint;
* the world-frame joint Jacobian stack (6, nv), Pinocchio's ``data.J``, follows from those
  placements in numpy, vectorised over frames (:meth:`Kinematics.joint_jacobians`): every joint
  below the free-flyer root has one degree of freedom (``load_robot`` refuses others), whose
  motion subspace is constant in its own frame (read once from ``computeJointJacobians``), so
  its column is that subspace moved to the world by its placement (a per-frame
  ``computeJointJacobians`` loop would be a second Pinocchio pass over the frames).

The points and their Jacobians follow in numpy, vectorised over frames and points: a point ``p``
on joint ``j`` has the world Jacobian ``J_lin - [p]x J_ang`` restricted to the joints that
support ``j`` (Pinocchio's WORLD Jacobian is the velocity of the point at the world origin). Its
columns are Pinocchio's velocity coordinates (root linear and angular velocity in the root
frame, then joint rates). World frame, Z-up, metres.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pipeline.rotations import cross, dot

if TYPE_CHECKING:  # model.py uses point_jacobians below
    from pipeline.robots.model import RobotModel


def point_jacobians(stacks: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World Jacobians (T, P, 3, c) of points (T, P, 3, world, m) from joint Jacobian stacks
    (T, 6, c) of the same T frames (Pinocchio's WORLD ``data.J``: the velocity of the point at
    the world origin, then the angular velocity): ``J_lin - p x J_ang = [I | -[p]x] J``, the
    points' (3, 6) levers stacked per frame, (3 P, 6), times the frame's stack: one product
    per frame (not per point, whose tiny products cost more in their loop than in arithmetic;
    with numpy's OpenBLAS the two give the same bits), in C order and the stacks' dtype. Not
    masked: a column off a point's chain is whatever the stack holds."""
    if len(stacks) != len(points):
        raise ValueError(f"point_jacobians: {len(points)} frames of points for {len(stacks)} joint stacks")
    p = points.astype(stacks.dtype)
    lever = np.zeros(p.shape[:2] + (3, 6), dtype=stacks.dtype)
    lever[..., 0, 0] = lever[..., 1, 1] = lever[..., 2, 2] = 1.0
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    lever[..., 0, 4], lever[..., 0, 5] = z, -y  # -[p]x: row i is -(p x e_k)_i for k = 0, 1, 2
    lever[..., 1, 3], lever[..., 1, 5] = -z, x
    lever[..., 2, 3], lever[..., 2, 4] = y, -x
    frames, count = p.shape[:2]
    return (lever.reshape(frames, 3 * count, 6) @ stacks).reshape(frames, count, 3, stacks.shape[-1])


class Kinematics:
    """A reusable workspace (Pinocchio ``Data``) for one robot; not thread-safe. It keeps the
    placements of the last configurations it was given and their points (read-only; callers
    get copies), so that a solver that evaluates a candidate's points and then linearises at
    the same candidate runs the placement pass and the points once."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.data = robot.model.createData()
        self.mass = float(pin.computeTotalMass(robot.model))
        if not self.mass > 0.0:
            raise ValueError(f"robot {robot.name}: the model has no mass; placements cannot be read")
        self._column = robot.point_joint - 1  # the regressor's joint blocks start at joint 1
        self._last: tuple[np.ndarray, np.ndarray] | None = None  # (configurations, placements)
        self._last_points: np.ndarray | None = None  # their points, once asked for
        self._subspace, self._velocity_index = self._joint_subspaces()

    def _placements(self, q: np.ndarray) -> np.ndarray:
        """World placements of every joint but the universe, as (T, 3, J, 4), read-only:
        ``[..., 0]`` the translation, ``[..., 1:]`` the rotation."""
        if self._last is None or not np.array_equal(self._last[0], q):  # unequal shapes are unequal
            self._last = (np.array(q, dtype=np.float64), self._placement_pass(q))
            self._last_points = None
        return self._last[1]

    def _kept(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The kept placements of ``q`` (:meth:`_placements`) and their points (T, P, 3),
        computed once per placement pass; both read-only (the public methods return copies)."""
        placement = self._placements(q)
        if self._last_points is None:
            self._last_points = self._positions(placement)
            self._last_points.flags.writeable = False
        return placement, self._last_points

    def _placement_pass(self, q: np.ndarray) -> np.ndarray:
        """:meth:`_placements` computed: one Pinocchio pass over the configurations."""
        model, data = self.robot.model, self.data
        out = np.empty((len(q), 3, model.njoints - 1, 4))
        flat = out.reshape(len(q), 3, -1)
        for t, config in enumerate(q):
            flat[t] = pin.computeStaticRegressor(model, data, config)
        out *= self.mass
        out.flags.writeable = False
        return out

    def _joint_subspaces(self) -> tuple[np.ndarray, np.ndarray]:
        """Each joint's motion subspace in its own frame (J - 1, 6) ([linear, angular] per unit
        rate) for the joints below the root (Pinocchio ids 2 ..), and their velocity indices:
        Pinocchio's world column ``(v, w)`` (``v`` the velocity of the point at the world
        origin) moved into the joint frame ``(R, o)``: ``(R^T (v + w x o), R^T w)``. A
        one-degree-of-freedom joint's is the same at every configuration."""
        model, data = self.robot.model, self.data
        q = pin.neutral(model)
        pin.computeJointJacobians(model, data, q)
        stack = np.array(data.J)
        subspace, index = [], []
        for joint in range(2, model.njoints):
            if model.nvs[joint] != 1:
                raise ValueError(f"robot {self.robot.name}: joint {model.names[joint]!r} has {model.nvs[joint]} "
                                 "degrees of freedom; only one-degree-of-freedom joints are supported below the root")
            column = stack[:, model.idx_vs[joint]]
            placement = data.oMi[joint]
            rotation, origin = np.array(placement.rotation), np.array(placement.translation)
            subspace.append(np.concatenate([rotation.T @ (column[:3] + cross(column[3:], origin)),
                                            rotation.T @ column[3:]]))
            index.append(model.idx_vs[joint])
        return np.array(subspace).reshape(-1, 6), np.array(index, dtype=int)

    def joint_jacobians(self, placement: np.ndarray) -> np.ndarray:
        """World joint Jacobian stacks (T, 6, nv), Pinocchio's ``data.J`` of
        ``computeJointJacobians`` (rows: the velocity of the point at the world origin, then
        the angular velocity; columns: the free-flyer's linear and angular velocity in the root
        frame, then the joint rates), from joint placements (T, 3, J, 4). The root's columns
        are ``[[R, [p]x R], [0, R]]``; a joint's, its subspace moved to the world: ``w = R
        s_w``, ``v = R s_v + o x w``."""
        frames = len(placement)
        origin = np.moveaxis(placement[..., 0], 1, 0)  # (3, T, J), component first
        rotation = np.moveaxis(placement[..., 1:], 1, 0)  # (3, T, J, 3): row, frame, joint, column
        stacks = np.zeros((frames, 6, self.robot.model.nv))
        root = rotation[:, :, 0]  # (3, T, 3)
        stacks[:, 0:3, 0:3] = stacks[:, 3:6, 3:6] = np.moveaxis(root, 0, 1)
        stacks[:, 0:3, 3:6] = np.moveaxis(cross(origin[:, :, 0, None], root, axis=0), 0, 1)  # [p]x R
        turned = rotation[:, :, 1:]
        w = dot(turned, self._subspace[:, 3:])  # (3, T, J - 1)
        v = dot(turned, self._subspace[:, :3]) + cross(origin[:, :, 1:], w, axis=0)
        stacks[:, 0:3, self._velocity_index] = np.moveaxis(v, 0, 1)
        stacks[:, 3:6, self._velocity_index] = np.moveaxis(w, 0, 1)
        return stacks

    def _positions(self, placement: np.ndarray) -> np.ndarray:
        """Points (T, P, 3) from joint placements (T, 3, J, 4)."""
        m = placement[:, :, self._column]  # (T, 3, P, 4)
        return np.einsum("tipj,pj->tpi", m[..., 1:], self.robot.point_offset) + np.moveaxis(m[..., 0], 1, 2)

    def points(self, q: np.ndarray) -> np.ndarray:
        """World positions (T, P, 3) of every robot point for configurations (T, nq)."""
        return self._kept(q)[1].copy()

    def points_and_rotations(self, q: np.ndarray, joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World positions (T, P, 3) of every robot point and world rotations (T, len(joints),
        3, 3) of the frames of Pinocchio ``joints`` (ids; a link's frame is its parent joint's up
        to a constant rotation), from one placement pass."""
        placement, points = self._kept(q)
        return points.copy(), np.swapaxes(placement[:, :, np.asarray(joints) - 1, 1:], 1, 2)

    def points_and_jacobians(self, q: np.ndarray, dtype: type = np.float64,
                             columns: np.ndarray | None = None,
                             root_rot: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Positions (T, P, 3, float64) and world Jacobians (T, P, 3, nv, ``dtype``) of every
        robot point; with ``columns`` (indices of velocity coordinates), only those columns
        (T, P, 3, len(columns)), in C order (``np.take``: fancy indexing on the last axis would
        give a strided layout that slows every product downstream). With ``root_rot`` (T, 3, 3),
        the root rotations of ``q``, the first three columns are derivatives with respect to the
        root's world-frame translation instead of Pinocchio's root-frame linear velocity
        (``v = R^T dp``: the columns times ``R^T``, applied to the (6, nv) joint stacks, before
        the points multiply them)."""
        support = self.robot.point_support if columns is None else np.take(self.robot.point_support, columns, axis=1)
        placement, points = self._kept(q)
        stacks = self.joint_jacobians(placement).astype(dtype)
        if root_rot is not None:
            stacks[..., 0:3] = stacks[..., 0:3] @ np.swapaxes(root_rot, 1, 2).astype(dtype)
        if columns is not None:
            stacks = np.take(stacks, columns, axis=-1)
        pos = points.copy()
        jac = point_jacobians(stacks, pos)
        jac *= support.astype(dtype)[None, :, None, :]  # a float mask multiplies twice as fast as a bool one
        return pos, jac
