"""PhySINK's contact continuation (pipeline.retarget.physink.enforce_contacts) on a real crouching
recording (CMU 02_10, where the H1-2's grounding term alone leaves labelled contacts lifted):
the lifted contacts come down, only on the chunks that had them, at little cost in fidelity."""

from dataclasses import replace

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.config import build, compose
from pipeline.curation.curate import curate_clip
from pipeline.curation.shards import curation_config
from pipeline.readers.options import ReadOptions
from pipeline.readers.positional import read_amc_motion
from pipeline.retarget.physink import PhysinkInfo, Problem, enforce_contacts, solve
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot


@pytest.fixture(scope="module")
def crouch_h1_2(motions_dir, skeleton_maps):
    cfg = compose(["dataset=shared"])
    motion = read_amc_motion(motions_dir / "cmu_asfamc" / "02_10.amc", "02_10", ReadOptions(skeleton_maps=skeleton_maps))
    chunks = [c for c in curate_clip(motion, curation_config(cfg, "cmu_asfamc")).chunks if c.kept]
    config = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    robot = load_robot(build(RobotConfig, OmegaConf.to_container(cfg.robots["h1_2"], resolve=True)))
    return chunks, Retargeter(robot, config)


def _problem(rt: Retargeter, chunk, rounds: int) -> Problem:
    """PhySINK's problem for ``chunk``, as :meth:`Retargeter.run` solves it, with ``rounds``
    contact rounds."""
    m = chunk.motion
    targets = rt.targets(m.joints.astype(np.float64), m.foot_points.astype(np.float64), chunk.labels, m.fps)
    problem = rt.problem("physink", targets)
    return Problem(rt.robot, rt.kin, problem.targets, problem.weights, replace(problem.settings, contact_rounds=rounds))


def test_lifted_contacts_come_down_on_a_real_crouch(crouch_h1_2):
    chunks, rt = crouch_h1_2
    slack = rt.config.solver.contact_slack_m
    lifted = {"off": 0, "on": 0}
    floating = {"off": 0, "on": 0}
    changed = 0
    for chunk in chunks:
        results = {}
        for name, rounds in (("off", 0), ("on", rt.config.solver.contact_rounds)):
            problem = _problem(rt, chunk, rounds)
            x, info = solve(problem, rt.start(problem.targets))
            height = rt.kin.points(rt.robot.configuration(x.root_pos, x.root_rot, x.joints))[:, rt.robot.foot_points, 2]
            contact = chunk.labels
            lifted[name] += int((contact & (height > slack)).sum())
            floating[name] += int((contact & (height > 0.01)).sum())
            results[name] = (x, info, problem)
        (x_off, info_off, problem_off), (x_on, info_on, _) = results["off"], results["on"]
        assert info_off.enforced_contacts == 0
        if not problem_off.lifted_contacts(x_off).any():  # nothing to enforce: the same solution, bit for bit
            assert info_on.enforced_contacts == 0 and np.array_equal(x_on.joints, x_off.joints)
            continue
        changed += 1
        assert info_on.enforced_contacts > 0
        # the pose moves only where it must: the keypoints stay within a centimetre on average
        points = [rt.kin.points(rt.robot.configuration(x.root_pos, x.root_rot, x.joints))[:, rt.robot.keypoint_points]
                  for x in (x_off, x_on)]
        assert np.linalg.norm(points[1] - points[0], axis=-1).mean() < 0.01
        assert np.all((x_on.joints >= rt.robot.lower) & (x_on.joints <= rt.robot.upper))
    # without it, 27 contact pairs of 3 chunks are lifted, 17 by over the paper's 1 cm; with it none
    assert changed > 0 and lifted["off"] > 0 and floating["off"] > 0
    assert lifted["on"] == 0 and floating["on"] == 0, (lifted, floating)


def test_without_the_ground_term_or_any_lifted_contact_nothing_changes(crouch_h1_2):
    chunks, rt = crouch_h1_2
    problem = _problem(rt, chunks[0], 2)
    start = rt.start(problem.targets)
    no_ground = Problem(rt.robot, rt.kin, problem.targets, replace(problem.weights, ground=0.0), problem.settings)
    info = PhysinkInfo()
    assert enforce_contacts(no_ground, start, info) is start and info.enforced_contacts == 0
    # every contact held at the floor: nothing is lifted, nothing moves
    x, _ = solve(problem, start)
    problem.targets.contacts[:] = False
    assert not problem.lifted_contacts(x).any() and enforce_contacts(problem, x, info) is x
