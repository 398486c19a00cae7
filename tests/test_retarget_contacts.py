"""PhySINK's contact continuation (pipeline.retarget.physink.enforce_contacts) on a real crouching
recording (CMU 02_10, where the H1-2's grounding term alone leaves labelled contacts lifted):
the boost falls on exactly the lifted pairs, they come down, a chunk with none lifted is left
as it is, and the keypoints hardly move."""

from dataclasses import replace

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.config import build, compose
from pipeline.curation.curate import curate_clip
from pipeline.curation.shards import curation_config
from pipeline.readers.options import ReadOptions
from pipeline.readers.positional import read_amc_motion
from pipeline.retarget import physink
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


def _with_rounds(problem: Problem, rounds: int) -> Problem:
    return Problem(problem.robot, problem.kin, problem.targets, problem.weights,
                   replace(problem.settings, contact_rounds=rounds))


def _problem(rt: Retargeter, chunk, rounds: int) -> Problem:
    """PhySINK's problem for ``chunk``, as :meth:`Retargeter.run` solves it, with ``rounds``
    contact rounds."""
    m = chunk.motion
    targets = rt.targets(m.joints.astype(np.float64), m.foot_points.astype(np.float64), chunk.labels, m.fps)
    return _with_rounds(rt.problem("physink", targets), rounds)


def _points(rt: Retargeter, x) -> np.ndarray:
    return rt.kin.points(rt.robot.configuration(x.root_pos, x.root_rot, x.joints))


def test_the_boost_falls_on_exactly_the_lifted_contacts_and_brings_them_down(crouch_h1_2, monkeypatch):
    chunks, rt = crouch_h1_2
    settings = rt.config.solver
    used = []  # the ground weights of every banded call the continuation makes
    banded = physink.banded

    def recording(problem, x, *args):
        used.append(problem.ground_weights.copy())
        return banded(problem, x, *args)

    monkeypatch.setattr(physink, "banded", recording)
    acted = 0
    for chunk in chunks:
        problem = _problem(rt, chunk, settings.contact_rounds)
        start, _ = solve(_with_rounds(problem, 0), rt.start(problem.targets))  # the solve without it
        lifted = problem.lifted_contacts(start)
        used.clear()
        info = PhysinkInfo()
        x = enforce_contacts(problem, start, info)
        if not lifted.any():
            assert x is start and not used and info.boosted_contacts == 0
            continue
        acted += 1
        expected = problem.ground_weights * np.where(lifted, settings.contact_boost, 1.0)
        assert np.array_equal(used[0], expected)  # the first round: the lifted pairs, nothing else
        for before, after in zip(used, used[1:]):
            changed = after != before
            assert np.all(after[changed] == before[changed] * settings.contact_boost)
        assert not problem.lifted_contacts(x).any()
        assert not (chunk.labels & (_points(rt, x)[:, rt.robot.foot_points, 2] > 0.01)).any()
        assert info.boosted_contacts >= int(lifted.sum())
        kp = rt.robot.keypoint_points
        assert np.linalg.norm(_points(rt, x)[:, kp] - _points(rt, start)[:, kp], axis=-1).mean() < 0.01
    assert 0 < acted < len(chunks)


def test_the_solve_with_it_leaves_no_contact_floating_where_without_it_some_do(crouch_h1_2):
    """PhySINK as configured against the same without the continuation: over 1 cm up on a
    labelled contact frame (the paper's floating) on some pairs without it, on none with it;
    a chunk it does not act on is solved bit for bit the same."""
    chunks, rt = crouch_h1_2
    floating = {0: 0, rt.config.solver.contact_rounds: 0}
    for chunk in chunks:
        solved = {}
        for rounds in floating:
            problem = _problem(rt, chunk, rounds)
            solved[rounds] = solve(problem, rt.start(problem.targets))
            height = _points(rt, solved[rounds][0])[:, rt.robot.foot_points, 2]
            floating[rounds] += int((chunk.labels & (height > 0.01)).sum())
        (x_off, _), (x_on, info) = solved.values()
        if info.boosted_contacts == 0:
            assert all(np.array_equal(a, b) for a, b in
                       ((x_on.joints, x_off.joints), (x_on.root_pos, x_off.root_pos), (x_on.root_rot, x_off.root_rot)))
    assert floating[0] > 0 and floating[rt.config.solver.contact_rounds] == 0, floating


def test_without_the_ground_term_or_any_contact_nothing_changes(crouch_h1_2):
    chunks, rt = crouch_h1_2
    problem = _problem(rt, chunks[0], 2)
    start = rt.start(problem.targets)
    info = PhysinkInfo()
    no_ground = Problem(rt.robot, rt.kin, problem.targets, replace(problem.weights, ground=0.0), problem.settings)
    assert enforce_contacts(no_ground, start, info) is start and info.boosted_contacts == 0
    # the same targets without contact labels: nothing can be lifted, nothing moves
    unlabelled = replace(problem.targets, contacts=np.zeros_like(problem.targets.contacts))
    no_contacts = Problem(rt.robot, rt.kin, unlabelled, problem.weights, problem.settings)
    x, _ = solve(no_contacts, start)
    assert problem.lifted_contacts(x).any()  # with the labels, this solution has lifted contacts
    assert enforce_contacts(no_contacts, x, info) is x and info.boosted_contacts == 0
