"""Retargeting one chunk with any method: targets, initial guess, solve, quality.

Methods (``conf/retarget/default.yaml``), the rows of the paper's Table 2:

* ``ik``: per-frame mink IK on uniformly scaled human keypoints (:mod:`pipeline.retarget.ik`);
* ``sink``: shape-adapted targets, fidelity terms only (keypoints, bones, smoothness);
* ``sink_feasibility``: + joint position box and velocity hinge;
* ``sink_feasibility_ground``: + grounding of the sole points on contact frames;
* ``physink``: + anti-skating and the one-sided ground-penetration term (all terms).

The PhySINK-family methods share the fidelity weights and add their physics terms on top.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pipeline.config import build
from pipeline.retarget.ik import IkSettings, MinkIk, qpos_to_trajectory
from pipeline.retarget.metrics import ClipQuality, FrameQuality, clip_quality
from pipeline.retarget.orientation import link_orientation_errors, rest_rotations
from pipeline.retarget.physink import Problem, SolverSettings, Weights, solve
from pipeline.retarget.trajectory import RobotTrajectory
from pipeline.retarget.twist import pelvis_twist, twisted
from pipeline.retarget.shape import RobotProportions, robot_proportions
from pipeline.retarget.targets import Targets, make_targets
from pipeline.robots.kinematics import Kinematics
from pipeline.robots.model import RobotModel
from pipeline.rotations import matrix_to_quat, quat_to_matrix


@dataclass(frozen=True)
class RetargetConfig:
    """``conf/retarget/default.yaml``."""

    method: str = "physink"
    evaluate: tuple[str, ...] = ("ik", "sink", "sink_feasibility", "sink_feasibility_ground", "physink")
    fidelity: dict[str, float] = field(default_factory=dict)
    methods: dict[str, dict[str, Any]] = field(default_factory=dict)
    solver: SolverSettings = field(default_factory=SolverSettings)
    ik: IkSettings = field(default_factory=IkSettings)
    ground_band: float = 0.025
    stance_blend_s: float | None = None
    max_eval_chunks: int | None = None

    def __post_init__(self) -> None:
        if self.stance_blend_s is not None and self.stance_blend_s < 0:
            raise ValueError(f"retarget.stance_blend_s must be >= 0 s or null, got {self.stance_blend_s}")
        if self.max_eval_chunks is not None and self.max_eval_chunks < 0:
            raise ValueError(f"retarget.max_eval_chunks must be >= 0 or null, got {self.max_eval_chunks}")

    def weights(self, method: str) -> Weights:
        if method not in self.methods:
            raise KeyError(f"unknown retargeting method {method!r}; configured: {sorted(self.methods)}")
        return build(Weights, {**self.fidelity, **self.methods[method]})


@dataclass
class RetargetResult:
    """A retargeted chunk, the shape-adapted targets its quality is measured against, its
    quality, the solver's seconds and iterations, how far the final exact joint-speed
    projection moved any joint (rad; 0 when it did not run) and how many (frame, region)
    contact pairs the contact continuation boosted (:func:`~pipeline.retarget.physink.enforce_contacts`)."""

    method: str
    trajectory: RobotTrajectory
    reference: Targets
    quality: ClipQuality
    frames: FrameQuality
    seconds: float
    iterations: int
    speed_projection_rad: float = 0.0
    boosted_contacts: int = 0


class Retargeter:
    """Everything one process needs to retarget chunks to one robot (built once, reused)."""

    def __init__(self, robot: RobotModel, config: RetargetConfig) -> None:
        self.robot, self.config = robot, config
        self.kin = Kinematics(robot)
        self.proportions: RobotProportions = robot_proportions(robot)
        self.rest_rotations = rest_rotations(robot, self.kin)
        self._ik: MinkIk | None = None

    def targets(self, joints: np.ndarray, foot_points: np.ndarray, contacts: np.ndarray,
                fps: float, uniform: bool = False) -> Targets:
        return make_targets(self.robot, self.proportions, joints, foot_points, contacts, fps,
                            self.config.ground_band, uniform=uniform, stance_blend_s=self.config.stance_blend_s)

    def start(self, targets: Targets) -> RobotTrajectory:
        """Initial guess: root at the human pelvis, in the pelvis frame; joints at the default pose."""
        frames = targets.num_frames
        joints = np.tile(self.robot.pose_vector(self.robot.config.default_pose), (frames, 1))
        pelvis = int(np.flatnonzero(self.robot.keypoint_smpl == 0)[0])
        return RobotTrajectory(targets.keypoints[:, pelvis].copy(), targets.root_rot.copy(), joints)

    def problem(self, method: str, targets: Targets) -> Problem:
        """The least-squares problem of ``method`` (any but ``ik``) on ``targets``: PhySINK's
        terms with the method's weights, on the targets turned within the robot's foot twist
        (:mod:`pipeline.retarget.twist`) when the method has ``twist``."""
        weights = self.config.weights(method)
        reachable = targets if not weights.twist else twisted(self.robot, targets, pelvis_twist(
            targets.root_rot, targets.foot_points, targets.contacts, self.proportions.foot_yaw, targets.fps))
        return Problem(self.robot, self.kin, reachable, weights, self.config.solver)

    def run(self, method: str, joints: np.ndarray, foot_points: np.ndarray, contacts: np.ndarray,
            fps: float, planted: np.ndarray | None = None, global_rot: np.ndarray | None = None) -> RetargetResult:
        """Retarget one chunk (shape-adapted joints are computed here) with ``method``;
        ``planted`` (T, 4): the independent planted labels its quality is also measured on;
        ``global_rot`` (T, 22, 4) wxyz: the human's canonical global joint rotations (SMPL
        sources), for the per-link orientation error."""
        clock = time.perf_counter()
        targets = self.targets(joints, foot_points, contacts, fps, uniform=method == "ik")
        if method == "ik":
            start = self.start(targets)
            if self._ik is None:
                self._ik = MinkIk(self.robot, self.config.ik)
            qpos = self._ik.solve(targets.keypoints, start.root_pos[0], matrix_to_quat(start.root_rot[0]))
            trajectory = RobotTrajectory(*qpos_to_trajectory(qpos))
            iterations = self.config.ik.iterations * targets.num_frames
            projection, boosted = 0.0, 0
        else:
            problem = self.problem(method, targets)
            trajectory, info = solve(problem, self.start(problem.targets))
            iterations, projection, boosted = info.iterations, info.speed_shift, info.boosted_contacts
        seconds = time.perf_counter() - clock
        # every method is measured against the shape-adapted targets, untouched (IK solved
        # unadapted ones, PhySINK twist-limited ones)
        reference = targets if method != "ik" else self.targets(joints, foot_points, contacts, fps)
        configurations = self.robot.configuration(trajectory.root_pos, trajectory.root_rot, trajectory.joints)
        points, rotations = self.kin.points_and_rotations(configurations, self.robot.orientation_joint)
        links = None
        if global_rot is not None and len(self.robot.orientation_joint):
            human = quat_to_matrix(np.asarray(global_rot, np.float64)[:, self.robot.orientation_smpl])
            links = link_orientation_errors(rotations, self.rest_rotations, human)
        quality, frames = clip_quality(self.robot, reference, points, trajectory.joints, trajectory.root_pos,
                                       planted, links)
        return RetargetResult(method, trajectory, reference, quality, frames, seconds, iterations, projection, boosted)
