"""PhySINK: physics-constrained retargeting of a whole chunk as one least-squares problem.

Unknowns per frame ``t``: root position ``p_t`` (world, m), root orientation ``R_t`` (updated as
``R_t exp(delta_t)``, ``delta_t`` in the root frame) and the angles ``q_t`` (rad) of the
``free_joints``; ``vars_per_frame = 6 + len(free_joints)``, frame-major. The free joints are those
that move some robot point (``RobotModel.point_moves``). A joint that moves none (the H1-2's
elbow rolls, wrist pitches and yaws, whose axes run through the wrist points or lie beyond
them; the 29-DoF G1's wrists; the fingers of a robot hand) is seen only by the posture,
smoothness and speed terms, whose optimum is the constant default pose: :func:`solve` holds it
there (with a zero posture weight, where it starts), and the solve is smaller (the banded
Cholesky costs ``vars_per_frame**3`` per frame). The objective is the list of terms in
:mod:`pipeline.retarget.terms` with the :class:`Weights` below (a zero weight removes a term);
every residual touches at most three consecutive frames, so the Gauss-Newton matrix is
block-banded (:mod:`pipeline.retarget.normal_equations`) and each step is one banded Cholesky
solve. The minimiser is :mod:`pipeline.retarget.levenberg_marquardt`; derivatives are Pinocchio's
(:mod:`pipeline.robots.kinematics`).

Contacts: the ground term is a penalty, so where it loses to the fidelity terms a labelled
contact can stay lifted. After the banded iterations, :func:`enforce_contacts` raises the
ground weight on exactly those (frame, region) pairs whose sole point is still above
``contact_slack_m`` and iterates again (a penalty continuation, at most ``contact_rounds``
times); chunks whose contacts all touch are not changed.

Joint positions: with ``limits`` on, the iterate never leaves the box ``limit_factor`` x the MJCF
range: variables held at a bound by the gradient are fixed for the step (active set), steps
are projected onto the box, so every output satisfies the limits exactly. With the solver's
``pin_bounds``, a step that would carry joints past their bounds is moved to the minimiser
with them fixed there (:func:`~pipeline.retarget.levenberg_marquardt.bounded_solve`): the rest
of the body makes up for them, where clipping leaves a change the Gauss-Newton model never saw.
Joint speeds: the hinge term does nearly all the work; a final projection
(:func:`limit_speeds`) makes them exact, and :class:`SolveInfo` records how far it and the box
moved the solution.
"""

from __future__ import annotations

import copy
import functools
import time
from dataclasses import dataclass, replace

import numpy as np

from pipeline.retarget.levenberg_marquardt import Linearization, LmSettings, SolveInfo, banded, frame_wise
from pipeline.retarget.normal_equations import assemble, cost
from pipeline.retarget.targets import Targets
from pipeline.retarget.terms import TERMS, Blocks, irls_weights
from pipeline.retarget.trajectory import RobotTrajectory
from pipeline.robots.kinematics import Kinematics
from pipeline.robots.model import RobotModel
from pipeline.rotations import rotvec_to_matrix


@dataclass(frozen=True)
class Weights:
    """Weights of the terms of :mod:`pipeline.retarget.terms` (``limits``: the joint box;
    ``twist``: targets kept within the robot's foot twist, :mod:`pipeline.retarget.twist`)."""

    keypoint: float = 1.0
    posture: float = 0.0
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
    twist: bool = False


@dataclass(frozen=True)
class SolverSettings:
    """``frame_iterations`` frame-wise iterations (the temporal terms off), then up to
    ``max_iterations`` on the whole trajectory (see :mod:`pipeline.retarget.levenberg_marquardt`
    for the damping, trust region, tolerance and predicted stop). IRLS epsilons (m) and hinge margins: see
    :mod:`pipeline.retarget.terms`. ``ground_touch_m``: the grounding term also holds a region
    whose target sole's lowest point is within this height (m) of the floor (``None``: only
    the planted contact labels). ``contact_rounds``, ``contact_iterations``,
    ``contact_slack_m`` and ``contact_boost``: :func:`enforce_contacts`. ``pin_bounds``: steps
    that cross a joint bound are moved to the minimiser with those joints fixed at it (the
    module's docstring); ``None``: as the robot's config says (``RobotConfig.pin_bounds``, which
    :class:`Problem` reads)."""

    max_iterations: int = 8
    frame_iterations: int = 2
    tolerance: float = 3e-3
    predict_ratio: float | None = 0.97
    damping: float = 1e-3
    irls_epsilon_m: float = 0.01
    skate_epsilon_m: float = 0.002
    max_retries: int = 8
    backtracks: int = 1
    max_step: float = 1.0
    hinge_margin: float = 0.1
    hinge_margin_m: float = 0.005
    ground_touch_m: float | None = 0.0175
    contact_rounds: int = 2
    contact_iterations: int = 2
    contact_slack_m: float = 0.0075
    contact_boost: float = 30.0
    pin_bounds: bool | None = None

    def lm(self) -> LmSettings:
        if self.pin_bounds is None:
            raise ValueError("solver.pin_bounds is None: a Problem resolves it from its robot's config first")
        return LmSettings(damping=self.damping, max_retries=self.max_retries, backtracks=self.backtracks,
                          max_step=self.max_step, tolerance=self.tolerance, predict_ratio=self.predict_ratio,
                          pin_bounds=self.pin_bounds)


@dataclass(frozen=True)
class Iterate:
    """An iterate and the kinematics the terms read: robot points (T, P, 3) and, when
    linearising, their Jacobians (T, P, 3, vars_per_frame) in the solver's variables. Jacobians
    are float32 (residuals, costs and the solve stay float64): the Gauss-Newton matrix needs no
    more than 7 digits, and the products run twice as fast."""

    x: RobotTrajectory
    points: np.ndarray
    jacobians: np.ndarray | None
    bone_points: np.ndarray  # (B, 2) point indices of each bone's ends

    @functools.cached_property
    def bones(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Robot bone vectors (T, B, 3) and their Jacobians (T, B, 3, vars_per_frame)."""
        a, b = self.bone_points[:, 0], self.bone_points[:, 1]
        jac = None if self.jacobians is None else self.jacobians[:, b] - self.jacobians[:, a]
        return self.points[:, b] - self.points[:, a], jac


class Problem:
    """The PhySINK objective of one chunk for one robot."""

    def __init__(self, robot: RobotModel, kin: Kinematics, targets: Targets, weights: Weights,
                 settings: SolverSettings, free_joints: np.ndarray | None = None) -> None:
        """``free_joints``: indices of the joints solved for (default: those that move a point,
        ``RobotModel.point_moves``; any other set must include them). ``settings.pin_bounds``
        ``None`` becomes the robot's ``pin_bounds`` where ``weights.limits`` is on (and
        ``False`` where it is off: no box, nothing to pin)."""
        if settings.pin_bounds is None:  # without the joint box there is nothing to pin
            settings = replace(settings, pin_bounds=robot.config.pin_bounds and weights.limits)
        self.robot, self.kin, self.targets = robot, kin, targets
        self.weights, self.settings = weights, settings
        self.frames = targets.num_frames
        moving = np.flatnonzero(robot.point_moves[:, 6:].any(axis=0))
        self.free_joints = moving if free_joints is None else np.asarray(free_joints, dtype=int)
        if not (np.array_equal(self.free_joints, np.unique(self.free_joints))
                and np.isin(moving, self.free_joints).all()):
            raise ValueError(f"robot {robot.name}: free_joints must be sorted, unique indices that include "
                             f"every joint that moves a point ({moving.tolist()})")
        self.columns = np.concatenate([np.arange(6), 6 + self.free_joints])  # of Pinocchio's nv
        self.num_free_joints = len(self.free_joints)
        self.vars_per_frame = 6 + self.num_free_joints
        self.dt = 1.0 / targets.fps
        contacts = targets.contacts
        # grounded regions (T, 4): the planted ones and, with ``ground_touch_m``, those whose
        # target sole touches the floor (landing and lifting feet, which are not planted)
        grounded = contacts.copy()
        if settings.ground_touch_m is not None:
            grounded |= targets.foot_points[..., 2].min(axis=-1) <= settings.ground_touch_m
        self.ground_weights = grounded.astype(np.float64)  # (T, 4); enforce_contacts boosts some
        self.skate_pairs = (contacts[:-1] | contacts[1:]).astype(np.float64)  # (T-1, 4)
        self.velocity_limit_per_frame = robot.velocity_limit * self.dt  # rad per frame, every joint
        self.default_pose = robot.pose_vector(robot.config.default_pose)
        # the variables the sole points depend on (the root and the legs): the skate term's columns
        support = np.flatnonzero(robot.point_support[robot.foot_points][:, self.columns].any(axis=0))
        self.foot_columns = slice(0, int(support.max()) + 1)

    # ------------------------------------------------------------------ evaluation
    def iterate(self, x: RobotTrajectory, jacobians: bool) -> Iterate:
        q = self.robot.configuration(x.root_pos, x.root_rot, x.joints)
        if not jacobians:
            return Iterate(x, self.kin.points(q), None, self.robot.bone_points)
        # the root variable is the world-frame translation (p <- p + dp); the rotation increment
        # is local, as Pinocchio's
        points, jac = self.kin.points_and_jacobians(q, np.float32, self.columns, x.root_rot)
        return Iterate(x, points, jac, self.robot.bone_points)

    def lifted_contacts(self, x: RobotTrajectory) -> np.ndarray:
        """(T, 4) bool: the contact-labelled regions whose sole point is higher than
        ``settings.contact_slack_m`` above the ground (z = 0) at ``x``."""
        z = self.iterate(x, jacobians=False).points[:, self.robot.foot_points, 2]
        return self.targets.contacts & (z > self.settings.contact_slack_m)

    def with_ground_weights(self, ground_weights: np.ndarray) -> Problem:
        """The same problem (a shallow copy: everything else shared, read-only) with the
        grounding term's per-(frame, region) weights ``ground_weights`` (T, 4), copied."""
        other = copy.copy(self)
        other.ground_weights = np.array(ground_weights, dtype=np.float64)
        return other

    def free(self, joints: np.ndarray) -> np.ndarray:
        """The free joints' columns (..., num_free_joints) of per-joint values (..., n)."""
        return joints[..., self.free_joints]

    def blocks(self, it: Iterate, irls: dict[str, np.ndarray], temporal: bool) -> dict[str, Blocks]:
        """Every weighted term's residuals and Jacobian blocks at ``it``, by term name (the
        frame terms alone without ``temporal``)."""
        out = {}
        for name, term in TERMS.items():
            if not temporal and name in _TEMPORAL:
                continue
            b = term(self, it, irls)
            if b is not None:
                out[name] = b
        return out

    def linearize(self, x: RobotTrajectory, temporal: bool = True) -> Linearization:
        """Cost, banded Gauss-Newton system, gradient, the IRLS weights and the frame terms'
        costs frame by frame at ``x``, from one kinematics pass."""
        it = self.iterate(x, jacobians=True)
        irls = irls_weights(self, it)
        blocks = self.blocks(it, irls, temporal)
        total, system, grad = assemble(list(blocks.values()), self.frames, self.vars_per_frame, 6, temporal)
        return Linearization(total, system, grad, irls, self._frame_costs(blocks))

    def cost(self, x: RobotTrajectory, irls: dict[str, np.ndarray] | None, temporal: bool = True) -> float:
        """The cost at ``x`` with the IRLS weights ``irls`` (None: those at ``x`` itself)."""
        it = self.iterate(x, jacobians=False)
        return cost(list(self.blocks(it, irls_weights(self, it) if irls is None else irls, temporal).values()))

    def frame_costs(self, x: RobotTrajectory, irls: dict[str, np.ndarray]) -> np.ndarray:
        """Cost (T,) of the frame terms, frame by frame."""
        return self._frame_costs(self.blocks(self.iterate(x, jacobians=False), irls, temporal=False))

    def _frame_costs(self, blocks: dict[str, Blocks]) -> np.ndarray:
        """The frame terms' part of ``blocks``, summed frame by frame (T,)."""
        return sum((np.sum(b.residual**2, axis=1) for name, b in blocks.items() if name not in _TEMPORAL),
                   np.zeros(self.frames))

    def select(self, x: RobotTrajectory, candidate: RobotTrajectory, frames: np.ndarray) -> RobotTrajectory:
        """``candidate`` on ``frames`` (T,) bool, ``x`` elsewhere."""
        return RobotTrajectory(np.where(frames[:, None], candidate.root_pos, x.root_pos),
                               np.where(frames[:, None, None], candidate.root_rot, x.root_rot),
                               np.where(frames[:, None], candidate.joints, x.joints))

    # ------------------------------------------------------------------ updates
    def apply(self, x: RobotTrajectory, step: np.ndarray) -> RobotTrajectory:
        step = step.reshape(self.frames, self.vars_per_frame)
        joints = x.joints.copy()
        joints[:, self.free_joints] += step[:, 6:]
        out = RobotTrajectory(x.root_pos + step[:, 0:3], x.root_rot @ rotvec_to_matrix(step[:, 3:6]), joints)
        if self.weights.limits:
            out.joints = np.clip(out.joints, self.robot.lower, self.robot.upper)
        return out

    def step_bounds(self, x: RobotTrajectory) -> tuple[np.ndarray, np.ndarray]:
        """How far each variable may move from ``x`` (lower and upper, (T m,) each, rad for the
        joints): to the joint box with ``limits`` on, unbounded otherwise and for the root. The
        Levenberg-Marquardt loop fixes the variables on a bound whose gradient points out
        (:func:`~pipeline.retarget.levenberg_marquardt.held_at_bounds`)."""
        low = np.full((self.frames, self.vars_per_frame), -np.inf)
        high = np.full((self.frames, self.vars_per_frame), np.inf)
        if self.weights.limits:
            joints = self.free(x.joints)
            low[:, 6:] = self.free(self.robot.lower) - joints
            high[:, 6:] = self.free(self.robot.upper) - joints
        return low.reshape(-1), high.reshape(-1)


#: Terms that couple frames (left out of the frame-wise iterations).
_TEMPORAL = frozenset({"skate", "joint_speed", "smoothness", "smooth_rotation"})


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


@dataclass
class PhysinkInfo(SolveInfo):
    """The solve's bookkeeping plus how far the final projections moved the joints (rad):
    ``box_shift`` (clipping the start onto the joint box) and ``speed_shift`` (the exact joint
    speed projection at the end), each the largest change of any joint at any frame; and
    ``boosted_contacts``, the (frame, region) pairs whose ground weight :func:`enforce_contacts`
    boosted. ``history`` holds the cost each iteration started from, under the weights that
    iteration used."""

    box_shift: float = 0.0
    speed_shift: float = 0.0
    boosted_contacts: int = 0


def enforce_contacts(problem: Problem, x: RobotTrajectory, info: PhysinkInfo) -> RobotTrajectory:
    """Penalty continuation on the contact labels: while some labelled contact's sole point is
    more than ``settings.contact_slack_m`` (m, world z) above the ground
    (:meth:`Problem.lifted_contacts`), multiply the ground weight of exactly those (frame,
    region) pairs by ``settings.contact_boost`` (compounding: a pair lifted in both of two
    rounds ends at the boost squared) and run up to ``settings.contact_iterations`` banded
    iterations again from ``x``, at most ``settings.contact_rounds`` times. Every method with
    the grounding term runs it. Without the ground term, or with no contact lifted, ``x`` is
    returned as it is."""
    settings = problem.settings
    if not problem.weights.ground:
        return x
    weights = problem.ground_weights
    boosted = np.zeros(weights.shape, dtype=bool)
    for _ in range(settings.contact_rounds):
        lifted = problem.lifted_contacts(x)
        if not lifted.any():
            break
        weights = weights * np.where(lifted, settings.contact_boost, 1.0)
        boosted |= lifted
        x = banded(problem.with_ground_weights(weights), x, settings.contact_iterations, settings.lm(), info)
    info.boosted_contacts = int(boosted.sum())
    return x


def solve(problem: Problem, start: RobotTrajectory) -> tuple[RobotTrajectory, PhysinkInfo]:
    """PhySINK from ``start``: frame-wise iterations, the banded iterations, the contact
    continuation (:func:`enforce_contacts`) and, with the speed limits on, the exact joint-speed
    projection. The joints that are not free are set to the
    default pose when the posture term is on (their optimum) and kept as ``start`` has them
    otherwise (no term moves them)."""
    clock = time.perf_counter()
    x = start.copy()
    info = PhysinkInfo()
    weights, settings = problem.weights, problem.settings
    if weights.posture:
        held = np.setdiff1d(np.arange(problem.robot.num_joints), problem.free_joints)
        x.joints[:, held] = problem.default_pose[held]
    if weights.limits:
        clipped = np.clip(x.joints, problem.robot.lower, problem.robot.upper)
        info.box_shift = float(np.abs(clipped - x.joints).max(initial=0.0))
        x.joints = clipped
    x = frame_wise(problem, x, settings.frame_iterations, settings.lm(), info)
    x = banded(problem, x, settings.max_iterations, settings.lm(), info)
    x = enforce_contacts(problem, x, info)
    if weights.limits and weights.feasibility_velocity:
        projected = limit_speeds(x.joints, problem.velocity_limit_per_frame * (1.0 - 1e-9))
        info.speed_shift = float(np.abs(projected - x.joints).max(initial=0.0))
        x.joints = projected
    info.seconds = time.perf_counter() - clock
    return x, info
