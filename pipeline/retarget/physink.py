"""PhySINK: physics-constrained retargeting of a whole chunk as one Levenberg-Marquardt problem.

Unknowns per frame ``t``: root position ``p_t`` (world, m), root orientation ``R_t`` (updated as
``R_t exp(delta_t)``, ``delta_t`` in the root frame) and the joint angles ``q_t`` (rad); ``m = 6 + n``
per frame, frame-major. Every residual touches at most three consecutive frames, so the
Gauss-Newton matrix is block-banded (bandwidth 2) and each step is one banded Cholesky solve
(:mod:`pipeline.retarget.banded`). Derivatives are Pinocchio's analytic point Jacobians
(:mod:`pipeline.robots.kinematics`).

Terms (weights in ``conf/retarget/``; ``w = 0`` removes a term). Non-smooth terms keep the
least-squares form: L1 and plain norms by iteratively reweighted least squares (IRLS, weights
from the current iterate), hinges by active sets.

=======================  ===================================================  ================
term                     residual                                              frames
=======================  ===================================================  ================
keypoint (global match)  robot point - human keypoint, L1 (IRLS)              t
bone_vector              robot bone - human bone (m)                          t
bone_direction           unit(robot bone) - unit(human bone)                  t
smooth_*                 second differences of p, log(R_t^T R_t+1) and q      t-1, t, t+1
feasibility_velocity     joint speed beyond ``limit_factor`` x v_max (hinge)   t, t+1
ground                   sole point height on the human's contact frames      t
skate                    sole point horizontal displacement on consecutive
                         contact frames, a plain norm (IRLS)                   t, t+1
penetration              sole point height below 0, every frame (hinge)        t
=======================  ===================================================  ================

Hinges (joint speed, penetration) contribute curvature from a margin before their threshold, so
that Gauss-Newton steps see them coming instead of jumping into them and being rejected.

Joint positions: with ``limits`` on, the iterate never leaves the box ``limit_factor`` x the MJCF
range: steps are projected onto it and variables held at a bound by the gradient are fixed for
the step (active set), so every output satisfies the limits exactly. Joint speeds: the hinge
does nearly all the work; a final projection (:func:`limit_speeds`) makes them exact too.

Departure from the paper: the smoothness term penalises second differences (accelerations) in
least squares, where the paper writes an L1 norm of third differences; a three-frame stencil
keeps the banded system narrow.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field

import numpy as np

from pipeline.retarget.banded import BlockBanded
from pipeline.retarget.targets import Targets
from pipeline.robots.kinematics import Kinematics
from pipeline.robots.model import RobotModel
from pipeline.rotations import matrix_to_quat, quat_to_rotvec, rotvec_to_matrix


@dataclass(frozen=True)
class Weights:
    keypoint: float = 1.0
    bone_vector: float = 1.0
    bone_direction: float = 0.3
    smooth_root: float = 1.0
    smooth_rotation: float = 0.1
    smooth_joint: float = 0.02
    feasibility_velocity: float = 0.0
    ground: float = 0.0
    skate: float = 0.0
    penetration: float = 0.0
    limits: bool = False


@dataclass(frozen=True)
class SolverSettings:
    max_iterations: int = 8
    warm_start_iterations: int = 2
    tolerance: float = 3e-3
    damping: float = 1e-3
    irls_epsilon_m: float = 0.01
    skate_epsilon_m: float = 0.002
    max_retries: int = 8
    max_step: float = 1.0
    hinge_margin: float = 0.1
    hinge_margin_m: float = 0.005


@dataclass
class RobotTrajectory:
    """Root positions (T, 3), root rotations (T, 3, 3) and joint angles (T, n)."""

    root_pos: np.ndarray
    root_rot: np.ndarray
    joints: np.ndarray

    def copy(self) -> RobotTrajectory:
        return RobotTrajectory(self.root_pos.copy(), self.root_rot.copy(), self.joints.copy())


@dataclass
class SolveInfo:
    iterations: int = 0
    cost: float = float("nan")
    seconds: float = 0.0
    history: list[float] = field(default_factory=list)


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    norm = np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)
    return v / norm, norm


@functools.lru_cache(maxsize=256)
def _second_difference(frames: int) -> np.ndarray:
    """(T-2, T) stencil [1, -2, 1]."""
    d = np.zeros((max(frames - 2, 0), frames))
    for t in range(frames - 2):
        d[t, t:t + 3] = (1.0, -2.0, 1.0)
    return d


class Problem:
    """The PhySINK objective of one chunk for one robot (residuals, Gauss-Newton system)."""

    def __init__(self, robot: RobotModel, kin: Kinematics, targets: Targets, weights: Weights,
                 settings: SolverSettings) -> None:
        self.robot, self.kin, self.targets = robot, kin, targets
        self.w, self.s = weights, settings
        self.frames = targets.num_frames
        self.n = robot.num_joints
        self.m = 6 + self.n
        self.dt = 1.0 / targets.fps
        c = targets.contacts
        self.ground_mask = c.astype(np.float64)  # (T, 4)
        self.skate_mask = (c[:-1] & c[1:]).astype(np.float64)  # (T-1, 4)
        self.vel_limit = robot.velocity_limit * self.dt  # rad per frame

    # ------------------------------------------------------------------ evaluation
    def _configuration(self, x: RobotTrajectory) -> np.ndarray:
        return self.robot.configuration(x.root_pos, x.root_rot, x.joints)

    def _per_frame(self, pos: np.ndarray, jac: np.ndarray | None, x: RobotTrajectory,
                   irls: dict[str, np.ndarray] | None):
        """Frame-local residuals (T, R) and Jacobians (T, R, m) (None when ``jac`` is None)."""
        r = self.robot
        tg = self.targets
        res, jacs = [], []

        def add(values: np.ndarray, weight: np.ndarray | float, dvalues: np.ndarray | None) -> None:
            sw = np.sqrt(weight)
            res.append((values * sw).reshape(self.frames, -1))
            if dvalues is not None:
                sw_j = sw[..., None] if np.ndim(sw) else sw
                jacs.append((dvalues * sw_j).reshape(self.frames, -1, self.m))

        kp = pos[:, r.keypoint_points] - tg.keypoints
        wk = self.w.keypoint * (irls["keypoint"] if irls else 1.0)
        if self.w.keypoint:
            add(kp, wk, None if jac is None else jac[:, r.keypoint_points])
        if self.w.bone_vector or self.w.bone_direction:
            a, b = r.bone_points[:, 0], r.bone_points[:, 1]
            bone = pos[:, b] - pos[:, a]
            dbone = None if jac is None else jac[:, b] - jac[:, a]
            if self.w.bone_vector:
                add(bone - tg.bones, self.w.bone_vector, dbone)
            if self.w.bone_direction:
                u, norm = _unit(bone)
                du = None
                if dbone is not None:
                    proj = (np.eye(3) - u[..., :, None] * u[..., None, :]) / norm[..., None]
                    du = proj @ dbone
                add(u - tg.bone_units, self.w.bone_direction, du)
        feet = pos[:, r.foot_points]  # (T, 4, 3)
        dfeet = None if jac is None else jac[:, r.foot_points]
        if self.w.ground:
            add(feet[..., 2], self.w.ground * self.ground_mask,
                None if dfeet is None else dfeet[..., 2, :])
        if self.w.penetration:
            below = np.minimum(feet[..., 2], 0.0)
            # curvature already within `hinge_margin_m` above the ground, so that a step cannot
            # cross into the hinge unseen (the residual itself is zero there)
            active = (feet[..., 2] < self.s.hinge_margin_m).astype(np.float64)
            add(below, self.w.penetration * active, None if dfeet is None else dfeet[..., 2, :])
        if not res:
            return np.zeros((self.frames, 0)), (None if jac is None else np.zeros((self.frames, 0, self.m)))
        residual = np.concatenate(res, axis=1)
        return residual, (np.concatenate(jacs, axis=1) if jac is not None else None)

    def _pairs(self, pos: np.ndarray, jac: np.ndarray | None, x: RobotTrajectory,
               irls: dict[str, np.ndarray] | None):
        """Residuals on consecutive frames: (T-1, R) with Jacobians on frame t and t+1."""
        res, ja, jb = [], [], []
        if self.w.skate:
            feet = pos[:, self.robot.foot_points, :2]  # (T, 4, 2)
            slide = feet[1:] - feet[:-1]
            weight = self.w.skate * self.skate_mask * (irls["skate"] if irls else 1.0)
            sw = np.sqrt(weight)[..., None]
            res.append((slide * sw).reshape(self.frames - 1, -1))
            if jac is not None:
                dfeet = jac[:, self.robot.foot_points, :2]
                ja.append((-dfeet[:-1] * sw[..., None]).reshape(self.frames - 1, -1, self.m))
                jb.append((dfeet[1:] * sw[..., None]).reshape(self.frames - 1, -1, self.m))
        if self.w.feasibility_velocity:
            dq = x.joints[1:] - x.joints[:-1]
            excess = dq - np.clip(dq, -self.vel_limit, self.vel_limit)
            # curvature from `hinge_margin` of the limit on (see the penetration term)
            active = (np.abs(dq) > (1.0 - self.s.hinge_margin) * self.vel_limit).astype(np.float64)
            sw = np.sqrt(self.w.feasibility_velocity) / self.dt  # residual in rad/s
            res.append(excess * sw)
            if jac is not None:
                sel = np.zeros((self.frames - 1, self.n, self.m))
                idx = np.arange(self.n)
                sel[:, idx, 6 + idx] = active * sw
                ja.append(-sel)
                jb.append(sel)
        if not res:
            return None, None, None
        return (np.concatenate(res, axis=1), None if jac is None else np.concatenate(ja, axis=1),
                None if jac is None else np.concatenate(jb, axis=1))

    def _smooth_residual(self, x: RobotTrajectory) -> np.ndarray:
        """Second differences (T-2, m): root position, rotation, joints (weighted)."""
        if self.frames < 3:
            return np.zeros((0, self.m))
        rel = np.swapaxes(x.root_rot[:-1], -1, -2) @ x.root_rot[1:]
        omega = quat_to_rotvec(matrix_to_quat(rel))  # (T-1, 3)
        acc = np.concatenate([
            x.root_pos[2:] - 2 * x.root_pos[1:-1] + x.root_pos[:-2],
            omega[1:] - omega[:-1],
            x.joints[2:] - 2 * x.joints[1:-1] + x.joints[:-2],
        ], axis=1)
        return acc * self._smooth_sqrt_weights()

    def _smooth_sqrt_weights(self) -> np.ndarray:
        return np.sqrt(np.concatenate([np.full(3, self.w.smooth_root), np.full(3, self.w.smooth_rotation),
                                       np.full(self.n, self.w.smooth_joint)]))

    def irls_weights(self, pos: np.ndarray) -> dict[str, np.ndarray]:
        """IRLS weights at the current iterate: L1 keypoints, plain-norm skating."""
        eps, eps_s = self.s.irls_epsilon_m, self.s.skate_epsilon_m
        kp = pos[:, self.robot.keypoint_points] - self.targets.keypoints
        feet = pos[:, self.robot.foot_points, :2]
        slide = np.linalg.norm(feet[1:] - feet[:-1], axis=-1)
        return {"keypoint": eps / np.sqrt(kp**2 + eps**2), "skate": eps_s / (slide + eps_s)}

    def cost(self, x: RobotTrajectory, irls: dict[str, np.ndarray]) -> float:
        pos = self.kin.points(self._configuration(x))
        frame, _ = self._per_frame(pos, None, x, irls)
        pair, _, _ = self._pairs(pos, None, x, irls)
        total = float(np.sum(frame**2)) + float(np.sum(self._smooth_residual(x) ** 2))
        return total + (float(np.sum(pair**2)) if pair is not None else 0.0)

    def linearize(self, x: RobotTrajectory, temporal: bool = True):
        """Cost, Gauss-Newton system (block-banded H, gradient g) and IRLS weights at ``x``."""
        pos, jac = self.kin.points_and_jacobians(self._configuration(x))
        # Pinocchio's root velocity is in the root frame; our root variable is the world-frame
        # translation (p <- p + dp, i.e. v = R^T dp), the rotation increment is local as in Pinocchio
        jac[..., 0:3] = jac[..., 0:3] @ np.swapaxes(x.root_rot, -1, -2)[:, None]
        irls = self.irls_weights(pos)
        frame_r, frame_j = self._per_frame(pos, jac, x, irls)
        system = BlockBanded(self.frames, self.m, 2 if temporal else 0)
        system.add_diagonal_blocks(np.swapaxes(frame_j, 1, 2) @ frame_j)
        grad = (np.swapaxes(frame_j, 1, 2) @ frame_r[..., None])[..., 0]
        cost = float(np.sum(frame_r**2))
        if temporal:
            pair_r, ja, jb = self._pairs(pos, jac, x, irls)
            if pair_r is not None:
                jat, jbt = np.swapaxes(ja, 1, 2), np.swapaxes(jb, 1, 2)
                system.blocks[0, :-1] += jat @ ja
                system.blocks[0, 1:] += jbt @ jb
                system.add_coupling(1, jat @ jb)
                grad[:-1] += (jat @ pair_r[..., None])[..., 0]
                grad[1:] += (jbt @ pair_r[..., None])[..., 0]
                cost += float(np.sum(pair_r**2))
            if self.frames >= 3:
                smooth = self._smooth_residual(x)
                cost += float(np.sum(smooth**2))
                weights = self._smooth_sqrt_weights() ** 2
                stencil = (1.0, -2.0, 1.0)
                for k in range(3):
                    for l in range(k, 3):
                        coeff = stencil[k] * stencil[l] * np.diag(weights)
                        system.blocks[l - k, k:self.frames - 2 + k] += coeff
                    grad[k:self.frames - 2 + k] += stencil[k] * smooth * self._smooth_sqrt_weights()
        return cost, system, grad.reshape(-1), irls

    # ------------------------------------------------------------------ updates
    def apply(self, x: RobotTrajectory, step: np.ndarray) -> RobotTrajectory:
        step = step.reshape(self.frames, self.m)
        out = RobotTrajectory(x.root_pos + step[:, 0:3], x.root_rot @ rotvec_to_matrix(step[:, 3:6]),
                              x.joints + step[:, 6:])
        if self.w.limits:
            out.joints = np.clip(out.joints, self.robot.lower, self.robot.upper)
        return out

    def fixed_mask(self, x: RobotTrajectory, grad: np.ndarray) -> np.ndarray:
        """Variables held at a joint bound by the gradient (active set), as a (T m,) mask."""
        mask = np.zeros((self.frames, self.m), dtype=bool)
        if self.w.limits:
            g = grad.reshape(self.frames, self.m)[:, 6:]
            tol = 1e-12
            mask[:, 6:] = ((x.joints <= self.robot.lower + tol) & (g > 0)) | \
                          ((x.joints >= self.robot.upper - tol) & (g < 0))
        return mask.reshape(-1)


def limit_speeds(joints: np.ndarray, limit: np.ndarray, sweeps: int = 200) -> np.ndarray:
    """Joint trajectories (T, n) with every frame-to-frame change within ``limit`` (n,) (rad
    per frame): alternating projections onto the pair constraints (each violating pair of
    neighbours moves towards each other by half the excess, even pairs then odd pairs), then, if
    anything is still violated, a forward rate-limiting pass, which is feasible by construction.
    Values only move between values already present, so a trajectory inside a box stays inside."""
    q = joints.copy()
    for _ in range(sweeps):
        changed = False
        for first in (0, 1):
            a, b = q[first:-1:2], q[first + 1::2]
            count = min(len(a), len(b))
            a, b = a[:count], b[:count]
            d = b - a
            excess = np.abs(d) - limit
            bad = excess > 0
            if bad.any():
                shift = np.where(bad, 0.5 * np.sign(d) * excess, 0.0)
                q[first:first + 2 * count:2] += shift
                q[first + 1:first + 1 + 2 * count:2] -= shift
                changed = True
        if not changed:
            return q
    for t in range(1, len(q)):
        q[t] = np.clip(q[t], q[t - 1] - limit, q[t - 1] + limit)
    return q


def solve(problem: Problem, start: RobotTrajectory) -> tuple[RobotTrajectory, SolveInfo]:
    """Levenberg-Marquardt from ``start``: a few frame-wise iterations (block-diagonal, the
    temporal terms off) as warm start, then the full banded problem until the relative cost
    decrease falls under the tolerance. Damping ``lambda * diag(H)`` grows tenfold per rejected
    step (up to ``max_retries``) and shrinks threefold per accepted one; no variable moves more
    than ``max_step`` per step."""
    clock = time.perf_counter()
    info = SolveInfo()
    x = start.copy()
    if problem.w.limits:
        x.joints = np.clip(x.joints, problem.robot.lower, problem.robot.upper)
    phases = [(False, problem.s.warm_start_iterations), (True, problem.s.max_iterations)]
    for temporal, iterations in phases:
        lam = problem.s.damping
        for _ in range(iterations):
            cost, system, grad, irls = problem.linearize(x, temporal)
            fixed = problem.fixed_mask(x, grad)
            diag = system.diagonal()
            accepted = False
            for _ in range(problem.s.max_retries):
                damping = lam * (diag + 1e-6)
                damping[fixed] = 1e12
                rhs = np.where(fixed, 0.0, -grad)
                step = system.solve(rhs, damping)
                largest = np.abs(step).max()
                if largest > problem.s.max_step:  # trust region on every variable (m, rad)
                    step *= problem.s.max_step / largest
                candidate = problem.apply(x, step)
                new_cost = problem.cost(candidate, irls)
                if new_cost < cost:
                    accepted = True
                    break
                lam *= 10.0
            info.iterations += 1
            info.history.append(cost)
            if not accepted:
                break
            x = candidate
            lam = max(lam / 3.0, 1e-7)
            if (cost - new_cost) < problem.s.tolerance * cost:
                break
    if problem.w.limits and problem.w.feasibility_velocity:
        # the speed hinge is a penalty: finish with an exact projection (rarely moves anything)
        x.joints = limit_speeds(x.joints, problem.vel_limit * (1.0 - 1e-9))
    info.cost = problem.cost(x, problem.irls_weights(problem.kin.points(problem._configuration(x))))
    info.seconds = time.perf_counter() - clock
    return x, info
