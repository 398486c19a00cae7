"""The profile benchmark's account of rejected Levenberg-Marquardt candidates."""

import dataclasses

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.bench.profile import rejected_candidates
from pipeline.config import build, compose
from pipeline.retarget.physink import Problem, solve
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.retarget.targets import Targets
from pipeline.retarget.trajectory import RobotTrajectory
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot
from tests.conftest import matched_targets


def _too_fast(rt: Retargeter, frames: int = 60) -> tuple[Targets, RobotTrajectory]:
    """Targets of the robot's own motion with every joint swinging by 0.5 rad at 4 Hz (up to
    12.2 rad/s from frame to frame, beyond the 8.8 rad/s limits of the H1-2's ankles and
    shoulder pitch and roll, ``conf/robot/h1_2.yaml``), no contact labels: the fidelity terms ask
    for speeds the joint-speed hinges forbid. Also the start (default pose)."""
    robot, kin = rt.robot, rt.kin
    default = robot.pose_vector(robot.config.default_pose)
    swing = 0.5 * np.sin(2 * np.pi * 4.0 * np.arange(frames) / 30.0)
    joints = np.clip(default + swing[:, None], robot.lower, robot.upper)
    pos = np.tile([0.0, 0.0, robot.config.default_root_height], (frames, 1))
    rot = np.tile(np.eye(3), (frames, 1, 1))
    points = kin.points(robot.configuration(pos, rot, joints))
    targets = Targets(fps=30.0, joints=np.zeros((frames, 22, 3)), foot_points=np.zeros((frames, 4, 22, 3)),
                      contacts=np.zeros((frames, 4), bool), root_rot=rot, **matched_targets(robot, points))
    return targets, RobotTrajectory(pos, rot, np.tile(default, (frames, 1)))


def test_rejected_candidates_are_the_solvers_own_rejections_and_name_the_rising_term():
    cfg = compose([])
    rt = Retargeter(load_robot(build(RobotConfig, cfg.robots.h1_2)),
                    build(RetargetConfig, OmegaConf.to_container(cfg.retarget)))
    targets, start = _too_fast(rt)
    settings = dataclasses.replace(rt.config.solver, frame_iterations=0, contact_rounds=0)  # banded steps only
    problem = Problem(rt.robot, rt.kin, targets, rt.config.weights("physink"), settings)
    plain = (Problem.cost, Problem.linearize)
    with rejected_candidates() as found:
        x, info = solve(problem, start)
    assert (Problem.cost, Problem.linearize) == plain  # the instrumentation is gone afterwards
    assert found["rejected"] == info.rejected > 0  # the loop's own count of rejected candidates
    assert 0 < found["accepted"] <= info.iterations
    rises = found["rises"]
    assert rises["joint_speed"] > 0.0  # the hinges the model did not see coming
    assert sum(found["largest_rise"].values()) == found["rejected"]  # one leading term per rejected candidate
    again, _ = solve(problem, start)
    assert np.array_equal(again.joints, x.joints)  # counting changes nothing the solver does


def test_rejected_candidates_restore_the_solver_when_the_solve_fails():
    plain = (Problem.cost, Problem.linearize)
    with pytest.raises(RuntimeError, match="stop"):
        with rejected_candidates():
            raise RuntimeError("stop")
    assert (Problem.cost, Problem.linearize) == plain
