"""PhySINK's objective and solver: derivatives, the banded system, and each term doing its job."""

import dataclasses

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.config import build, compose
from pipeline.retarget import banded
from pipeline.retarget.banded import BLOCKED_HALF_BANDWIDTH, BlockBanded
from pipeline.retarget.levenberg_marquardt import Linearization
from pipeline.retarget.physink import Problem, SolverSettings, Weights, solve
from pipeline.retarget.trajectory import RobotTrajectory
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.retarget.targets import Targets
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot
from pipeline.rotations import rotvec_to_matrix
from tests.conftest import matched_targets


def _retargeter(name: str) -> Retargeter:
    cfg = compose([])
    robot = load_robot(build(RobotConfig, cfg.robots[name]))
    return Retargeter(robot, build(RetargetConfig, OmegaConf.to_container(cfg.retarget)))


@pytest.fixture(scope="module")
def g1():
    return _retargeter("g1")


@pytest.fixture(scope="module")
def h1_2():
    return _retargeter("h1_2")


def _standing(rt: Retargeter) -> tuple[Targets, RobotTrajectory]:
    """Targets of the robot's own default pose, held for 40 frames, feet planted."""
    robot, kin = rt.robot, rt.kin
    frames = 40
    joints = np.tile(robot.pose_vector(robot.config.default_pose), (frames, 1))
    pos = np.tile([0.0, 0.0, robot.config.default_root_height], (frames, 1))
    rot = np.tile(np.eye(3), (frames, 1, 1))
    points = kin.points(robot.configuration(pos, rot, joints))
    lift = points[:, robot.foot_points, 2].min()
    points[..., 2] -= lift  # soles on the ground
    pos[:, 2] -= lift
    targets = Targets(fps=30.0, joints=np.zeros((frames, 22, 3)), foot_points=np.zeros((frames, 4, 22, 3)),
                      contacts=np.ones((frames, 4), bool), root_rot=rot, **matched_targets(robot, points))
    return targets, RobotTrajectory(pos, rot, joints)


@pytest.fixture(scope="module")
def standing(g1):
    return _standing(g1)


def _perturbed(x: RobotTrajectory, rng, scale=0.05) -> RobotTrajectory:
    frames = len(x.joints)
    return RobotTrajectory(x.root_pos + rng.normal(0, scale, (frames, 3)),
                           x.root_rot @ rotvec_to_matrix(rng.normal(0, scale, (frames, 3))),
                           x.joints + rng.normal(0, scale, x.joints.shape))


TERMS = {
    "keypoint": Weights(keypoint=1, bone_vector=0, bone_direction=0, smooth_root=0, smooth_rotation=0, smooth_joint=0),
    "posture": Weights(keypoint=0, posture=1, bone_vector=0, bone_direction=0, smooth_root=0, smooth_rotation=0, smooth_joint=0),
    "bone_vector": Weights(keypoint=0, bone_vector=1, bone_direction=0, smooth_root=0, smooth_rotation=0, smooth_joint=0),
    "bone_direction": Weights(keypoint=0, bone_vector=0, bone_direction=1, smooth_root=0, smooth_rotation=0, smooth_joint=0),
    "smooth_root_and_joints": Weights(keypoint=0, bone_vector=0, bone_direction=0, smooth_root=1, smooth_rotation=0, smooth_joint=1),
    "smooth_rotation": Weights(keypoint=0, bone_vector=0, bone_direction=0, smooth_root=0, smooth_rotation=1, smooth_joint=0),
    "ground": Weights(keypoint=0, bone_vector=0, bone_direction=0, smooth_root=0, smooth_rotation=0, smooth_joint=0, ground=1),
    "penetration": Weights(keypoint=0, bone_vector=0, bone_direction=0, smooth_root=0, smooth_rotation=0, smooth_joint=0, penetration=1),
    "skate": Weights(keypoint=0, bone_vector=0, bone_direction=0, smooth_root=0, smooth_rotation=0, smooth_joint=0, skate=1),
    "feasibility_velocity": Weights(keypoint=0, bone_vector=0, bone_direction=0, smooth_root=0, smooth_rotation=0, smooth_joint=0, feasibility_velocity=1),
}


@pytest.mark.parametrize("temporal", [False, True], ids=["frame-wise", "banded"])
def test_a_linearisation_gives_the_frame_costs_exactly(g1, temporal):
    """The frame costs a linearisation returns (frame-wise iterations read them instead of a
    second kinematics pass) are bit for bit those recomputed at the same iterate with the same
    IRLS weights, with every term on, and they sum with the coupled terms to the cost."""
    targets, x0 = _standing(g1)
    x = _perturbed(x0, np.random.default_rng(7), 0.05)
    physink = build(RetargetConfig, OmegaConf.to_container(compose([]).retarget, resolve=True)).weights("physink")
    problem = Problem(g1.robot, g1.kin, targets, physink, SolverSettings())
    lin = problem.linearize(x, temporal)
    again = problem.frame_costs(x, lin.reweighting)
    assert lin.frame_costs.shape == (problem.frames,) and np.array_equal(lin.frame_costs, again)
    assert lin.frame_costs.sum() > 0
    assert np.isclose(lin.cost, problem.cost(x, lin.reweighting, temporal), rtol=1e-12)
    assert (lin.cost > lin.frame_costs.sum() * (1 + 1e-9)) == temporal  # the coupled terms add to it


@pytest.mark.parametrize("robot", ["g1", "h1_2"])
@pytest.mark.parametrize("term", sorted(TERMS))
def test_gradient_matches_finite_differences(request, robot, term):
    """The Gauss-Newton gradient J^T r of each term against central differences of its cost
    (on the H1-2 the solver's variables leave out the wrist yaws, which move no point)."""
    rt = request.getfixturevalue(robot)
    targets, x0 = _standing(rt)
    rng = np.random.default_rng(3)
    x = _perturbed(x0, rng, 0.05)
    if term == "feasibility_velocity":  # make joints move faster than allowed
        x.joints[1::2] += 0.5
    if term == "penetration":
        x.root_pos[:, 2] -= 0.03
    problem = Problem(rt.robot, rt.kin, targets, TERMS[term], SolverSettings())
    lin = problem.linearize(x)
    grad, irls = lin.grad, lin.reweighting
    rng_dir = np.random.default_rng(4)
    for _ in range(3):
        direction = rng_dir.normal(size=grad.shape)
        eps = 1e-6
        plus = problem.cost(problem.apply(x, eps * direction), irls)
        minus = problem.cost(problem.apply(x, -eps * direction), irls)
        numeric = (plus - minus) / (2 * eps)
        analytic = 2.0 * grad @ direction
        assert abs(numeric - analytic) <= 1e-4 * max(1.0, abs(numeric)), (term, numeric, analytic)


#: The hinges (penetration, joint speed) give curvature from a margin before their residual
#: starts, by design (the step sees the hinge coming), so their H is not J^T J of the residual.
SMOOTH_TERMS = sorted(set(TERMS) - {"penetration", "feasibility_velocity"})


@pytest.mark.parametrize("robot", ["g1", "h1_2"])
@pytest.mark.parametrize("term", SMOOTH_TERMS)
@pytest.mark.parametrize("temporal", [True, False], ids=["banded", "frame_wise"])
def test_gauss_newton_matrix_matches_finite_differences(request, robot, term, temporal):
    """The assembled banded H = J^T J of each term: d^T H d against |J d|^2 with J d from
    central differences of the term's residuals (IRLS weights held), along random directions;
    every frame and block diagonal enters (the direction moves every variable of every frame).
    Frame-wise (``temporal`` off) H holds the frame terms alone: a term that couples frames
    adds nothing to it."""
    rt = request.getfixturevalue(robot)
    targets, x0 = _standing(rt)
    x = _perturbed(x0, np.random.default_rng(5), 0.05)
    problem = Problem(rt.robot, rt.kin, targets, TERMS[term], SolverSettings())
    lin = problem.linearize(x, temporal)

    def residuals(step: np.ndarray) -> np.ndarray:
        it = problem.iterate(problem.apply(x, step), jacobians=False)
        blocks = problem.blocks(it, lin.reweighting, temporal).values()
        return np.concatenate([b.residual.ravel() for b in blocks] or [np.zeros(0)])

    rng = np.random.default_rng(6)
    for _ in range(3):
        direction = rng.normal(size=lin.grad.shape)
        eps = 1e-6
        jd = (residuals(eps * direction) - residuals(-eps * direction)) / (2 * eps)
        numeric, analytic = jd @ jd, direction @ lin.system.dense() @ direction
        assert abs(numeric - analytic) <= 1e-6 * max(1.0, numeric), (term, numeric, analytic)


def test_frame_wise_assembly_leaves_out_every_coupled_term(g1):
    """Assembled without ``temporal``, the terms that couple frames (the skate pairs, whose
    diagonal blocks otherwise join the frame product, the joint-speed hinge, the smoothness
    stencils) add nothing: the system and gradient are those of the frame terms alone."""
    from pipeline.retarget.normal_equations import assemble
    from pipeline.retarget.terms import FrameBlocks, VariableBlocks, irls_weights

    targets, x0 = _standing(g1)
    x = _perturbed(x0, np.random.default_rng(7), 0.05)
    x.joints[1::2] += 0.5  # joint speeds over their limits
    physink = build(RetargetConfig, OmegaConf.to_container(compose([]).retarget, resolve=True)).weights("physink")
    problem = Problem(g1.robot, g1.kin, targets, physink, SolverSettings())
    it = problem.iterate(x, jacobians=True)
    every = list(problem.blocks(it, irls_weights(problem, it), temporal=True).values())
    own = [b for b in every if isinstance(b, (FrameBlocks, VariableBlocks))]
    assert len(own) < len(every)
    frames, m = problem.frames, problem.vars_per_frame
    cost, system, grad = assemble(every, frames, m, 6, temporal=False)
    cost_own, system_own, grad_own = assemble(own, frames, m, 6, temporal=False)
    assert cost == cost_own and np.array_equal(grad, grad_own)
    assert np.array_equal(system.blocks, system_own.blocks)
    banded = assemble(every, frames, m, 6, temporal=True)
    assert not np.array_equal(banded[1].blocks[0], system.blocks[0])  # they do enter when temporal


def test_banded_solve_equals_dense():
    rng = np.random.default_rng(0)
    system = BlockBanded(frames=7, m=4, bandwidth=2)
    jac = rng.normal(size=(30, 28))
    jac[np.abs(np.subtract.outer(np.arange(30) // 5, np.arange(28) // 4)) > 1] = 0.0
    dense = jac.T @ jac
    for d in range(3):
        system.couple(d, 3)
        for t in range(7 - d):
            system.blocks[d, t] = dense[t * 4:(t + 1) * 4, (t + d) * 4:(t + d + 1) * 4]
    assert np.allclose(system.dense(), dense)
    rhs, damping = rng.normal(size=28), np.full(28, 0.1)
    assert np.allclose(system.factor(damping).solve(rhs), np.linalg.solve(dense + np.diag(damping), rhs))


def _solve(g1, targets, weights, start, **settings):
    problem = Problem(g1.robot, g1.kin, targets, weights,
                      dataclasses.replace(SolverSettings(), max_iterations=15, **settings))
    x, _ = solve(problem, start)
    points = g1.kin.points(g1.robot.configuration(x.root_pos, x.root_rot, x.joints))
    return x, points[:, g1.robot.foot_points]


def test_skating_term_removes_a_planted_foot_slide(g1, standing):
    targets, x0 = standing
    slide = np.linspace(0.0, 0.2, targets.num_frames)[:, None]  # the human drifts 20 cm while planted
    moved = dataclasses.replace(targets, keypoints=targets.keypoints + np.array([1.0, 0, 0]) * slide[:, :, None])
    _, loose = _solve(g1, moved, g1.config.weights("sink_feasibility_ground"), x0)
    _, held = _solve(g1, moved, g1.config.weights("physink"), x0)
    speed = lambda feet: np.linalg.norm(np.diff(feet[..., :2], axis=0), axis=-1) * 30.0  # noqa: E731
    assert np.median(speed(loose)) > 0.1  # without the term the feet follow the slide
    assert np.mean(speed(held) < 0.1) > 0.95


def test_penetration_term_lifts_a_sunk_foot(g1, standing):
    targets, x0 = standing
    sunk = dataclasses.replace(targets, keypoints=targets.keypoints - np.array([0, 0, 0.05]),
                               contacts=np.zeros_like(targets.contacts))  # no contact labels at all
    fidelity = g1.config.weights("sink")
    _, feet = _solve(g1, sunk, fidelity, x0)
    assert feet[..., 2].min() < -0.03  # fidelity alone follows the human into the floor
    _, feet = _solve(g1, sunk, dataclasses.replace(fidelity, penetration=100.0), x0)
    assert feet[..., 2].min() > -0.01


def test_grounding_pulls_floating_contacts_down(g1, standing):
    targets, x0 = standing
    floating = dataclasses.replace(targets, keypoints=targets.keypoints + np.array([0, 0, 0.04]))
    _, feet = _solve(g1, floating, g1.config.weights("sink"), x0)
    assert feet[..., 2].min() > 0.03
    _, feet = _solve(g1, floating, g1.config.weights("sink_feasibility_ground"), x0)
    assert np.abs(feet[..., 2]).max() < 0.01


def test_grounding_holds_touching_regions_that_are_not_planted(g1, standing):
    """A landing or lifting foot touches the floor without being planted (no contact label):
    a target sole within ``ground_touch_m`` of the floor is grounded all the same, one higher
    up is not, and with ``ground_touch_m=None`` only the labels count."""
    targets, x0 = standing
    weights = g1.config.weights("sink_feasibility_ground")

    def raised(height):
        lift = np.array([0, 0, height])
        return dataclasses.replace(targets, keypoints=targets.keypoints + lift,
                                   foot_points=targets.foot_points + lift, contacts=np.zeros_like(targets.contacts))

    assert SolverSettings().ground_touch_m > 0.015
    _, feet = _solve(g1, raised(0.015), weights, x0)
    assert np.abs(feet[..., 2]).max() < 0.005
    _, feet = _solve(g1, raised(0.015), weights, x0, ground_touch_m=None)
    assert feet[..., 2].min() > 0.012
    _, feet = _solve(g1, raised(0.03), weights, x0)
    assert feet[..., 2].min() > 0.025


def _beyond_the_limits(g1, standing) -> tuple[Targets, RobotTrajectory]:
    """Targets of the standing pose with the left knee and the waist pitch beyond their limits."""
    targets, x0 = standing
    robot = g1.robot
    beyond = x0.joints.copy()
    beyond[:, robot.joint_names.index("left_knee_joint")] = -0.6
    beyond[:, robot.joint_names.index("waist_pitch_joint")] = 0.9
    points = g1.kin.points(robot.configuration(x0.root_pos, x0.root_rot, beyond))
    return dataclasses.replace(targets, **matched_targets(robot, points)), x0


def test_joint_limits_hold_exactly(g1, standing):
    """Targets of a pose beyond the knee and waist limits: without limits the solution follows
    them out of range; with them every frame stays inside the 98% box."""
    demanding, x0 = _beyond_the_limits(g1, standing)
    robot = g1.robot
    free, _ = _solve(g1, demanding, g1.config.weights("sink"), x0)
    assert not np.all(free.joints >= robot.lower)
    held, _ = _solve(g1, demanding, g1.config.weights("physink"), x0)
    assert np.all(held.joints >= robot.lower) and np.all(held.joints <= robot.upper)


def test_pinned_bounds_give_steps_the_model_predicts(g1, standing):
    """On the same targets beyond the limits, PhySINK with ``pin_bounds`` (a step that crosses
    a joint bound moved to the minimiser with the joint fixed there) stays in the box as exactly, and
    its steps are the ones its Gauss-Newton model priced: far fewer are rejected than when
    the crossing joints are clipped (46 clipped, 0 pinned at this commit), and it ends at a
    lower cost under the same iteration cap."""
    demanding, x0 = _beyond_the_limits(g1, standing)
    robot, weights = g1.robot, g1.config.weights("physink")
    ends = {}
    for pin_bounds in (False, True):
        settings = dataclasses.replace(SolverSettings(), max_iterations=15, pin_bounds=pin_bounds)
        problem = Problem(robot, g1.kin, demanding, weights, settings)
        x, info = solve(problem, x0)
        assert np.all(x.joints >= robot.lower) and np.all(x.joints <= robot.upper)
        ends[pin_bounds] = (info.rejected, problem.cost(x, None))
    (clipped_rejected, clipped_cost), (pinned_rejected, pinned_cost) = ends[False], ends[True]
    assert clipped_rejected >= 10 and pinned_rejected <= clipped_rejected // 5
    assert pinned_cost < 0.9 * clipped_cost


def test_each_robot_decides_pin_bounds_unless_the_solver_setting_does(g1, h1_2):
    """``retarget.solver.pin_bounds`` is null by default: each robot's own ``pin_bounds``
    decides (the H1-2's config pins, the G1's clips) in the methods with the joint box, and the
    Levenberg-Marquardt settings the problem runs with carry it; a true or false given for the
    solver decides for every robot. Unresolved settings give no Levenberg-Marquardt settings."""
    assert g1.config.solver.pin_bounds is None
    for rt, own in ((g1, False), (h1_2, True)):
        targets, _ = _standing(rt)
        assert rt.robot.config.pin_bounds is own
        assert rt.problem("physink", targets).settings.lm().pin_bounds is own
        for given in (False, True):
            settings = dataclasses.replace(rt.config.solver, pin_bounds=given)
            problem = Problem(rt.robot, rt.kin, targets, rt.config.weights("physink"), settings)
            assert problem.settings.lm().pin_bounds is given
        assert rt.problem("sink", targets).settings.lm().pin_bounds is False  # no joint box: nothing to pin
    with pytest.raises(ValueError, match="resolves it"):
        g1.config.solver.lm()


def test_joints_that_move_no_point_are_left_out_of_the_solve_exactly(g1, h1_2):
    """The H1-2's elbow rolls, wrist pitches and yaws move no robot point (its wrist points sit
    at the wrist pitch origins, on the elbow roll axes) and the 29-DoF G1's wrists none: they are
    not solver variables. Solving the H1-2 for every joint gives the same trajectory, the arms
    following the targets and the held joints at the default pose, to round-off. Every joint of
    the 23-DoF G1 moves a point."""
    targets, x0 = _standing(h1_2)
    robot = h1_2.robot
    weights = h1_2.config.weights("physink")
    problem = Problem(robot, h1_2.kin, targets, weights, SolverSettings())
    held = sorted(set(robot.joint_names) - {robot.joint_names[j] for j in problem.free_joints})
    assert held == sorted(f"{side}_{joint}_joint" for side in ("left", "right")
                          for joint in ("elbow_roll", "wrist_pitch", "wrist_yaw"))
    assert problem.vars_per_frame == 6 + robot.num_joints - 6
    wrist = [robot.joint_names.index(n) for n in held]
    twisted = x0.joints.copy()
    twisted[:, wrist] += 0.7
    q = lambda joints: robot.configuration(x0.root_pos, x0.root_rot, joints)  # noqa: E731
    assert np.abs(h1_2.kin.points(q(twisted)) - h1_2.kin.points(q(x0.joints))).max() < 1e-12
    # the targets raise the arms; the start has the held joints off the default pose
    shoulder = [robot.joint_names.index(n) for n in ("left_shoulder_pitch_joint", "right_shoulder_pitch_joint")]
    raised = x0.joints.copy()
    raised[:, shoulder] -= 0.5
    points = h1_2.kin.points(q(raised))
    moved = dataclasses.replace(targets, **matched_targets(robot, points))
    start = RobotTrajectory(x0.root_pos, x0.root_rot, twisted)
    x, _ = solve(Problem(robot, h1_2.kin, moved, weights, problem.settings), start)
    every = Problem(robot, h1_2.kin, moved, weights, problem.settings, free_joints=np.arange(robot.num_joints))
    full, _ = solve(every, RobotTrajectory(x0.root_pos, x0.root_rot, x0.joints))
    assert np.abs(x.joints[:, shoulder] - x0.joints[:, shoulder]).min() > 0.3
    assert np.array_equal(x.joints[:, wrist], x0.joints[:, wrist])  # the default pose
    assert np.abs(full.joints - x.joints).max() < 1e-6 and np.abs(full.root_pos - x.root_pos).max() < 1e-6
    assert np.abs(full.root_rot - x.root_rot).max() < 1e-6
    # without the posture term nothing moves the held joints: they stay as the start has them
    # (clipped onto the joint box, as every start is)
    loose = dataclasses.replace(weights, posture=0.0)
    x_loose, _ = solve(Problem(robot, h1_2.kin, moved, loose, problem.settings), start)
    assert np.array_equal(x_loose.joints[:, wrist], np.clip(twisted, robot.lower, robot.upper)[:, wrist])
    assert not np.array_equal(x_loose.joints[:, wrist], x0.joints[:, wrist])
    with pytest.raises(ValueError, match="every joint that moves a point"):
        Problem(robot, h1_2.kin, moved, weights, problem.settings, free_joints=problem.free_joints[1:])
    g1_29 = _retargeter("g1_29dof")
    g1_29_problem = Problem(g1_29.robot, g1_29.kin, _standing(g1_29)[0], weights, SolverSettings())
    assert sorted(set(g1_29.robot.joint_names) - {g1_29.robot.joint_names[j] for j in g1_29_problem.free_joints}) \
        == sorted(f"{side}_wrist_{axis}_joint" for side in ("left", "right") for axis in ("roll", "pitch", "yaw"))
    g1_problem = Problem(g1.robot, g1.kin, _standing(g1)[0], weights, SolverSettings())
    assert len(g1_problem.free_joints) == g1.robot.num_joints


def test_speed_projection_is_exact_and_stays_in_the_box():
    from pipeline.retarget.physink import limit_speeds

    rng = np.random.default_rng(0)
    q = np.clip(np.cumsum(rng.normal(0, 0.2, (200, 5)), axis=0), -1.0, 1.0)
    limit = np.full(5, 0.05)
    out = limit_speeds(q, limit)
    assert np.all(np.abs(np.diff(out, axis=0)) <= limit + 1e-12)
    assert out.min() >= -1.0 and out.max() <= 1.0
    calm = np.linspace(0, 0.5, 50)[:, None] * np.ones(5)
    assert np.array_equal(limit_speeds(calm, limit), calm)  # feasible input is untouched


def test_the_band_is_as_wide_as_the_couplings(monkeypatch):
    """Couplings two frames apart that are diagonal (stencils) or near it (a 2 x 2 block) give a
    band of 2 m + 1, not 3 m - 1; the solve still equals the dense one. The adders declare the
    reach themselves, and the band follows the declarations, not the values. Stored wider (as a
    band just under LAPACK's blocked width is) it solves the same, and a damped matrix that is
    not positive definite is refused."""
    rng = np.random.default_rng(1)
    frames, m = 9, 5
    system = BlockBanded(frames, m, bandwidth=2)
    assert system.half_bandwidth() == m - 1  # nothing coupled yet: the diagonal blocks alone
    dense = np.zeros((frames * m, frames * m))
    for t in range(frames):
        a = rng.normal(size=(m, 2 * m))
        dense[t * m:(t + 1) * m, t * m:(t + 1) * m] += a @ a.T
    for t in range(frames - 1):  # a dense coupling of neighbours
        c = 0.1 * rng.normal(size=(m, m))
        dense[t * m:(t + 1) * m, (t + 1) * m:(t + 2) * m] += c
        dense[(t + 1) * m:(t + 2) * m, t * m:(t + 1) * m] += c.T
    for t in range(frames - 2):  # two apart: the diagonal and a 2 x 2 block on variables 1, 2
        c = np.diag(0.05 * rng.normal(size=m))
        c[1:3, 1:3] += 0.05 * rng.normal(size=(2, 2))
        dense[t * m:(t + 1) * m, (t + 2) * m:(t + 3) * m] += c
        dense[(t + 2) * m:(t + 3) * m, t * m:(t + 1) * m] += c.T
    system.blocks[0] = [dense[t * m:(t + 1) * m, t * m:(t + 1) * m] for t in range(frames)]
    system.add_block(1, slice(0, m), np.array([dense[t * m:(t + 1) * m, (t + 1) * m:(t + 2) * m]
                                               for t in range(frames - 1)]))
    assert system.half_bandwidth() == 2 * m - 1  # a dense coupling of neighbours
    two_apart = np.array([dense[t * m:(t + 1) * m, (t + 2) * m:(t + 3) * m] for t in range(frames - 2)])
    system.add_diagonal(2, slice(0, m), np.diagonal(two_apart, axis1=1, axis2=2))
    assert system.half_bandwidth() == 2 * m
    off_diagonal = two_apart - np.diagonal(two_apart, axis1=1, axis2=2)[..., None] * np.eye(m)
    system.add_block(2, slice(1, 3), off_diagonal[:, 1:3, 1:3])
    assert system.half_bandwidth() == 2 * m + 1
    assert np.allclose(system.dense(), dense)
    assert system.band().shape == (2 * m + 2, frames * m)
    rhs, damping = rng.normal(size=frames * m), np.full(frames * m, 0.5)
    expected = np.linalg.solve(dense + np.diag(damping), rhs)
    assert np.allclose(system.factor(damping).solve(rhs), expected)
    # stored wider than it is (zero rows below the band), as a band near LAPACK's blocked width
    monkeypatch.setattr(banded, "WIDEN_FROM", 0)
    monkeypatch.setattr(banded, "BLOCKED_HALF_BANDWIDTH", 3 * m)
    assert system.band().shape == (3 * m + 1, frames * m)
    assert np.allclose(system.factor(damping).solve(rhs), expected)
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        system.factor(np.full(frames * m, -1e3))


@pytest.mark.parametrize("on_factor", [True, False], ids=["on_the_factor", "eliminated"])
def test_fixing_variables_gives_the_constrained_minimiser(monkeypatch, on_factor):
    """A banded step with some variables fixed at given values is the damped model's
    minimiser over the others (the dense system solved with those columns moved to the
    right-hand side), on the factor it has or eliminated and factorised anew, and ``A s = rhs
    + mu`` with ``mu`` zero off the fixed variables; the frame-wise systems' fix is the same
    frame by frame."""
    from pipeline.retarget import banded_cholesky
    from pipeline.retarget.levenberg_marquardt import FrameSystems

    rng = np.random.default_rng(3)
    frames, m = 8, 5
    system = BlockBanded(frames, m, bandwidth=1)
    jac = rng.normal(size=(frames * m + 6, frames * m))
    jac[np.abs(np.subtract.outer(np.arange(len(jac)) // m, np.arange(frames * m) // m)) > 0] = 0.0
    jac[:frames * m] += np.eye(frames * m, k=m)  # couples neighbouring frames
    dense = jac.T @ jac
    system.couple(1, m - 1)
    for d in range(2):
        for t in range(frames - d):
            system.blocks[d, t] = dense[t * m:(t + 1) * m, (t + d) * m:(t + d + 1) * m]
    assert np.allclose(system.dense(), dense)
    damping = np.full(frames * m, 0.3)
    matrix = dense + np.diag(damping)
    rhs, values = rng.normal(size=frames * m), rng.normal(size=frames * m)
    fixed = np.zeros(frames * m, dtype=bool)
    fixed[[2, 3, 11, 24, 39]] = True
    monkeypatch.setattr(banded_cholesky, "FIX_ON_FACTOR", 5 if on_factor else 4)
    cholesky = system.factor(damping)
    step, mu = cholesky.fix(rhs, cholesky.solve(rhs), fixed, values)
    free = ~fixed
    expected = np.where(fixed, values, 0.0)
    expected[free] = np.linalg.solve(matrix[np.ix_(free, free)], rhs[free] - matrix[np.ix_(free, fixed)] @ values[fixed])
    assert step == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert np.all(mu[free] == 0.0) and matrix @ step == pytest.approx(rhs + mu, rel=1e-9, abs=1e-9)
    blocks = np.array([dense[t * m:(t + 1) * m, t * m:(t + 1) * m] + 0.3 * np.eye(m) for t in range(frames)])
    frame_systems = FrameSystems(blocks)
    frame_rhs, frame_values = rhs.reshape(frames, m), values.reshape(frames, m)
    frame_step, frame_mu = frame_systems.fix(frame_rhs, frame_systems.solve(frame_rhs), fixed.reshape(frames, m),
                                             frame_values)
    for t, free_t in enumerate(free.reshape(frames, m)):
        fixed_t = ~free_t
        want = np.where(fixed_t, frame_values[t], 0.0)
        want[free_t] = np.linalg.solve(blocks[t][np.ix_(free_t, free_t)],
                                       frame_rhs[t][free_t] - blocks[t][np.ix_(free_t, fixed_t)] @ frame_values[t][fixed_t])
        assert frame_step[t] == pytest.approx(want, rel=1e-9, abs=1e-12)
        assert blocks[t] @ frame_step[t] == pytest.approx(frame_rhs[t] + frame_mu[t], rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("robot", ["g1", "h1_2"])
def test_the_assembled_band_solves_as_the_dense_system(request, robot):
    """PhySINK's own Gauss-Newton system, every term on and every hinge active (joints faster
    than their limits, soles below the ground): the terms declare every coupling they add, so
    the band LAPACK factorises holds all of ``H`` and its solve equals the dense one. A term
    that wrote a coupling without declaring it would be left out of the band, not of ``dense``.
    Both bands are narrower than LAPACK's blocked one and stored that wide (zero rows below)."""
    rt = request.getfixturevalue(robot)
    targets, x0 = _standing(rt)
    x = _perturbed(x0, np.random.default_rng(11), 0.05)
    x.joints[1::2] += 0.5
    x.root_pos[:, 2] -= 0.03
    physink = build(RetargetConfig, OmegaConf.to_container(compose([]).retarget, resolve=True)).weights("physink")
    problem = Problem(rt.robot, rt.kin, targets, physink, SolverSettings())
    system = problem.linearize(x).system
    m = problem.vars_per_frame
    assert system.half_bandwidth() == 2 * m + 2  # the root rotation's stencil reaches 2 beyond 2 m
    # both robots' bands (56 and 60) are stored and factorised as wide as LAPACK's blocked code
    assert system.band().shape == (BLOCKED_HALF_BANDWIDTH + 1, system.frames * m)
    dense = system.dense()
    assert np.abs(dense[:m, 2 * m:3 * m]).max() > 0 and np.abs(dense[:m, m:2 * m]).max() > 0
    rng = np.random.default_rng(12)
    rhs, damping = rng.normal(size=len(dense)), 1e-3 * (np.diag(dense) + 1e-6)
    expected = np.linalg.solve(dense + np.diag(damping), rhs)
    assert np.allclose(system.factor(damping).solve(rhs), expected, rtol=1e-7, atol=1e-9 * np.abs(expected).max())


class _Rosenbrock:
    """A two-residual problem (10 (x1 - x0^2), 1 - x0) over one frame whose full Gauss-Newton
    steps from far out overshoot: the curvature the linear model misses."""

    frames, vars_per_frame = 1, 2

    def residual(self, x):
        return np.array([10.0 * (x[1] - x[0] ** 2), 1.0 - x[0]])

    def linearize(self, x, temporal):
        jac = np.array([[-20.0 * x[0], 10.0], [-1.0, 0.0]])
        system = BlockBanded(1, 2, 0)
        system.blocks[0, 0] = jac.T @ jac
        r = self.residual(x)
        return Linearization(float(r @ r), system, jac.T @ r, None, np.array([r @ r]))

    def cost(self, x, reweighting, temporal):
        r = self.residual(x)
        return float(r @ r)

    def apply(self, x, step):
        return x + step

    def step_bounds(self, x):
        return np.full(2, -np.inf), np.full(2, np.inf)


class _Linear(_Rosenbrock):
    """Linear residuals A x - b: the Gauss-Newton model is exact, so every gain ratio is 1."""

    matrix = np.array([[2.0, 1.0], [0.5, -3.0], [1.0, 1.0]])
    target = np.array([1.0, -2.0, 0.5])

    def residual(self, x):
        return self.matrix @ x - self.target

    def linearize(self, x, temporal):
        system = BlockBanded(1, 2, 0)
        system.blocks[0, 0] = self.matrix.T @ self.matrix
        r = self.residual(x)
        return Linearization(float(r @ r), system, self.matrix.T @ r, None, np.array([r @ r]))


def test_gain_ratio_is_one_where_the_model_is_exact():
    """The predicted decrease -(2 g.s + s.H s) equals the actual one for linear residuals."""
    from pipeline.retarget.levenberg_marquardt import LmSettings, SolveInfo, _step

    for damping in (1e-6, 1e-2, 1.0):
        _, cost, new_cost, lam, ratio, _ = _step(_Linear(), np.array([3.0, -1.0]), damping,
                                                 LmSettings(max_step=100.0), True, SolveInfo())
        assert new_cost < cost and lam == damping and ratio == pytest.approx(1.0, abs=1e-9)


class _LinearWithABound(_Linear):
    """Linear residuals with the second variable on its upper bound, where its gradient at the
    test's start (3, -1) is negative: held there (active set)."""

    def step_bounds(self, x):
        return np.full(2, -np.inf), np.array([np.inf, 0.0])


@pytest.mark.parametrize("problem", [_Linear(), _LinearWithABound()], ids=["free", "held"])
@pytest.mark.parametrize("shortened", [1.0, 0.7, 0.3], ids=["full", "trust_region_0.7", "trust_region_0.3"])
def test_the_predicted_decrease_is_the_model_s_without_a_product_with_h(problem, shortened):
    """The step's s.H s, read off the solve (s.rhs - s.D s), is the dense matrix's, for a full
    step, steps the trust region shortened (to ``shortened`` of the full step's largest
    variable) and with a variable held at a bound (damped by 1e12, right-hand side zero): for
    linear residuals the gain ratio is then 1."""
    from pipeline.retarget.levenberg_marquardt import LmSettings, SolveInfo, _step

    x = np.array([3.0, -1.0])
    full, *_ = _step(problem, x, 1e-2, LmSettings(max_step=100.0), True, SolveInfo())
    max_step = 100.0 if shortened == 1.0 else shortened * np.abs(full - x).max()
    candidate, cost, new_cost, _, ratio, _ = _step(problem, x, 1e-2, LmSettings(max_step=max_step), True, SolveInfo())
    step = candidate - x
    assert np.abs(step).max() == pytest.approx(min(max_step, np.abs(full - x).max()), rel=1e-12)
    if isinstance(problem, _LinearWithABound):
        assert abs(step[1]) < 1e-9
    lin = problem.linearize(x, True)
    predicted = -(2.0 * lin.grad @ step + step @ lin.system.dense() @ step)
    assert cost - new_cost == pytest.approx(predicted, rel=1e-9)
    assert ratio == pytest.approx(1.0, abs=1e-9)


class _LinearInABox(_Linear):
    """Linear residuals with the second variable boxed in just past the start, where the
    unconstrained step would carry it further (``apply`` projects onto the box)."""

    lower, upper = np.array([-np.inf, -1.5]), np.array([np.inf, -0.9])

    def apply(self, x, step):
        return np.clip(x + step, self.lower, self.upper)

    def step_bounds(self, x):
        return self.lower - x, self.upper - x


def test_a_step_that_crosses_a_bound_is_the_minimiser_with_the_variable_fixed_there():
    """From (3, -1) the damped Gauss-Newton step of the boxed linear problem carries the second
    variable to about +0.65, past its bound -0.9. With ``pin_bounds`` the step puts it on the
    bound and the first variable at the minimiser of the damped model given that (the dense
    system solved with the second variable fixed), and the gain ratio is 1, since the model
    is exact and describes the step taken; clipped instead, the first variable keeps the value
    it had for a second variable that never got there, and the ratio is off."""
    from pipeline.retarget.levenberg_marquardt import LmSettings, SolveInfo, _step

    problem, x, lam = _LinearInABox(), np.array([3.0, -1.0]), 1e-2
    lin = problem.linearize(x, True)
    hessian, grad = lin.system.blocks[0, 0], lin.grad
    damped = hessian + np.diag(lam * (np.diag(hessian) + 1e-6))
    free = np.linalg.solve(damped, -grad)
    assert x[1] + free[1] > problem.upper[1] + 0.05  # the unconstrained step crosses the bound
    pinned = problem.upper[1] - x[1]
    first = (-grad[0] - damped[0, 1] * pinned) / damped[0, 0]
    settings = LmSettings(max_step=100.0, pin_bounds=True)
    candidate, cost, new_cost, _, ratio, held = _step(problem, x, lam, settings, True, SolveInfo())
    assert candidate == pytest.approx(x + np.array([first, pinned]), rel=1e-9)
    assert new_cost < cost and ratio == pytest.approx(1.0, abs=1e-9)  # fixed exactly
    # the model's gradient at the step points out of the box there: the next step holds it
    assert held.tolist() == [False, True]
    clipped, *_, clipped_ratio, clipped_held = _step(problem, x, lam, dataclasses.replace(settings, pin_bounds=False),
                                                     True, SolveInfo())
    assert clipped_held is None
    assert clipped == pytest.approx(np.array([x[0] + free[0], problem.upper[1]]), rel=1e-9)
    assert clipped_ratio < 0.9  # the model predicted the decrease of a step not taken


class _CoupledOnABound(_Linear):
    """Linear residuals whose Gauss-Newton matrix couples the variables strongly (``scale**2``
    [[1, 0.9], [0.9, 1]]), the second on its upper bound at the start (0, 0), where its
    gradient (``scale**2`` 0.5) points into the box but the step (the first variable's
    gradient is ``scale**2``) carries it out."""

    def __init__(self, scale: float = 1.0) -> None:
        self.matrix = scale * np.array([[1.0, 0.9], [0.0, np.sqrt(0.19)]])
        self.target = -np.linalg.solve(self.matrix.T, scale**2 * np.array([1.0, 0.5]))

    def apply(self, x, step):
        return np.minimum(x + step, [np.inf, 0.0])

    def step_bounds(self, x):
        return np.full(2, -np.inf), np.array([np.inf, 0.0]) - x


@pytest.mark.parametrize("scale", [1.0, 100.0])
def test_a_variable_the_last_step_left_on_its_bound_is_held_at_once(monkeypatch, scale):
    """On a bound with its gradient pointing in, a variable is free, and the step carries it out:
    it is fixed at the bound after the solve (one fix). Passed as held (what the step that left
    it there reports, where its model's gradient pointed out) it is held from the start: the
    same step, no fix, also where the matrix is large enough (``scale`` 100) that the damping
    that holds it leaves it a step past the bound's slack, which is not a crossing. A variable
    passed as held that is on no bound stays free."""
    from pipeline.retarget import banded_cholesky
    from pipeline.retarget.levenberg_marquardt import BOUND_SLACK, PIN, LmSettings, SolveInfo, _step

    problem, x = _CoupledOnABound(scale), np.zeros(2)
    assert problem.linearize(x, True).grad == pytest.approx(scale**2 * np.array([1.0, 0.5]))
    fixes = []
    fix = banded_cholesky.BandedCholesky.fix
    monkeypatch.setattr(banded_cholesky.BandedCholesky, "fix", lambda self, *a: fixes.append(1) or fix(self, *a))
    settings = LmSettings(max_step=100.0, pin_bounds=True)
    fixed = _step(problem, x, 1e-3, settings, True, SolveInfo())
    assert len(fixes) == 1 and fixed.candidate[1] == 0.0 and fixed.held.tolist() == [False, True]
    held = _step(problem, x, 1e-3, settings, True, SolveInfo(), held=np.array([False, True]))
    # held by the damping PIN, the variable's solved step is about H / PIN of the others' (not
    # exactly zero, as a fixed one's is): the same step to that, and a gain ratio of 1 to that
    pin_error = 1e-11 * scale**2
    assert len(fixes) == 1 and held.candidate == pytest.approx(fixed.candidate, rel=1e-9, abs=pin_error)
    assert held.ratio == pytest.approx(1.0, abs=pin_error)
    hessian, grad = problem.linearize(x, True).system.blocks[0, 0], problem.linearize(x, True).grad
    damped = hessian + np.diag([1e-3 * (hessian[0, 0] + 1e-6), PIN])
    solved = np.linalg.solve(damped, [-grad[0], 0.0])
    assert (solved[1] > BOUND_SLACK) == (scale > 1.0)  # at scale 100 past the slack, not fixed
    unbounded = _step(problem, x, 1e-3, settings, True, SolveInfo(), held=np.array([True, True]))
    assert unbounded.candidate == pytest.approx(held.candidate, rel=1e-12)


def test_banded_iterations_pass_each_step_s_held_variables_to_the_next(monkeypatch):
    """:func:`banded` hands every step the variables the step before it left held, and the first
    step none."""
    from pipeline.retarget import levenberg_marquardt as lm

    calls = []
    step = lm._step

    def recorded(problem, x, lam, settings, temporal, info, held=None):
        out = step(problem, x, lam, settings, temporal, info, held)
        calls.append((held, out.held))
        return out

    monkeypatch.setattr(lm, "_step", recorded)
    lm.banded(_CoupledOnABound(), np.zeros(2), 3, lm.LmSettings(max_step=100.0, pin_bounds=True, tolerance=0.0,
                                                               predict_ratio=None), lm.SolveInfo())
    assert len(calls) >= 2 and calls[0][0] is None
    for (_, returned), (given, _) in zip(calls, calls[1:]):
        assert given is returned


@pytest.mark.parametrize("backtracks", [0, 1])
def test_a_rejected_step_is_halved_before_the_damping_grows(backtracks):
    """From (-0.5, 1.5) at damping 1e-4 the full Gauss-Newton step of the Rosenbrock residuals
    raises the cost and its half lowers it: with one backtrack the half step is taken (no new
    solve) and the damping to go on from doubles; without, the damping grows tenfold and the
    step is solved anew."""
    from pipeline.retarget.levenberg_marquardt import LmSettings, SolveInfo, _step

    problem, x, lam = _Rosenbrock(), np.array([-0.5, 1.5]), 1e-4
    lin = problem.linearize(x, True)
    cost, system, grad = lin.cost, lin.system, lin.grad
    hessian = system.blocks[0, 0]

    def lm_step(damping):
        return np.linalg.solve(hessian + np.diag(damping * (np.diag(hessian) + 1e-6)), -grad)

    full = lm_step(lam)
    assert problem.cost(x + full, None, True) > cost > problem.cost(x + 0.5 * full, None, True)
    info = SolveInfo()
    candidate, _, new_cost, lam_next, ratio, _ = _step(problem, x, lam,
                                                       LmSettings(max_step=10.0, backtracks=backtracks), True, info)
    if backtracks:
        assert info.rejected == 1
        assert candidate == pytest.approx(x + 0.5 * full) and lam_next == pytest.approx(2 * lam)
        predicted = -(grad @ full + 0.25 * full @ hessian @ full)
        assert ratio == pytest.approx((cost - new_cost) / predicted)
    else:  # each rejection a tenfold damping and a new solve, until one decreases the cost
        assert info.rejected >= 1 and lam_next == pytest.approx(lam * 10.0**info.rejected)
        assert candidate == pytest.approx(x + lm_step(lam_next))


@pytest.mark.parametrize("backtracks", [0, 1])
def test_levenberg_marquardt_reaches_the_minimum_with_and_without_backtracking(backtracks):
    """Halving a rejected step before raising the damping changes the path, not the minimum."""
    from pipeline.retarget.levenberg_marquardt import LmSettings, SolveInfo, banded

    info = SolveInfo()
    settings = LmSettings(damping=1e-4, max_step=10.0, tolerance=1e-12, backtracks=backtracks)
    x = banded(_Rosenbrock(), np.array([-1.5, 2.5]), 200, settings, info)
    assert np.allclose(x, [1.0, 1.0], atol=1e-5)
    assert info.rejected > 0  # the overshooting steps were there to handle


def test_the_next_decrease_is_predicted_from_the_last_two_where_the_model_held():
    """Linear convergence at the rate d / d_prev predicts d^2 / d_prev next: under the
    tolerance it stops, but only after a step whose gain ratio is within 1 - ``predict_ratio``
    of 1,
    never without an earlier decrease, and never with the prediction off."""
    from pipeline.retarget.levenberg_marquardt import LmSettings, next_decrease_is_small

    settings = LmSettings(tolerance=3e-3, predict_ratio=0.97)
    assert next_decrease_is_small(0.5, 0.03, 1.0, settings)  # next about 0.0018
    assert not next_decrease_is_small(0.5, 0.05, 1.0, settings)  # next about 0.005
    assert next_decrease_is_small(0.5, 0.03, 1.02, settings)
    assert not next_decrease_is_small(0.5, 0.03, 0.9, settings)  # the model missed the cost,
    assert not next_decrease_is_small(0.5, 0.03, 1.2, settings)  # either way
    assert not next_decrease_is_small(None, 0.001, 1.0, settings)
    assert not next_decrease_is_small(0.5, 0.03, 1.0, LmSettings(tolerance=3e-3, predict_ratio=None))


class _NonzeroResidual(_Rosenbrock):
    """Residuals (x0 - 1, 0.1 x0^2, x1 - 2), which do not vanish at the minimum: from (-3, 0)
    the relative decreases are about 0.98, 0.98, 0.024 and 8e-6, at gain ratios 1.06, 0.985,
    0.98 and 0.98 (Gauss-Newton converges linearly there, at a rate the third step already
    overestimates)."""

    def residual(self, x):
        return np.array([x[0] - 1.0, 0.1 * x[0] ** 2, x[1] - 2.0])

    def linearize(self, x, temporal):
        jac = np.array([[1.0, 0.0], [0.2 * x[0], 0.0], [0.0, 1.0]])
        system = BlockBanded(1, 2, 0)
        system.blocks[0, 0] = jac.T @ jac
        r = self.residual(x)
        return Linearization(float(r @ r), system, jac.T @ r, None, np.array([r @ r]))


def _banded_run(problem, tolerance, predict_ratio):
    """``banded`` on ``problem`` from (-3, 0): the solution, its ``SolveInfo`` and the relative
    cost decrease of each step (of :class:`_NonzeroResidual`'s cost, the last step's included)."""
    from pipeline.retarget.levenberg_marquardt import LmSettings, SolveInfo, banded

    info = SolveInfo()
    x = banded(problem, np.array([-3.0, 0.0]), 50,
               LmSettings(max_step=10.0, tolerance=tolerance, predict_ratio=predict_ratio), info)
    costs = info.history + [_NonzeroResidual().cost(x, None, True)]
    return x, info, [(a - b) / a for a, b in zip(costs[:-1], costs[1:])]


def test_banded_iterations_stop_one_step_early_when_the_next_gain_is_predicted_small():
    """The predicted stop ends the phase one iteration before the plain tolerance test does,
    where the step it leaves out gains under the tolerance, at the same minimum to the
    tolerance's precision; with a gain-ratio threshold the steps do not reach, it does not."""
    tolerance = 1e-3
    plain_x, plain, decreases = _banded_run(_NonzeroResidual(), tolerance, None)
    early_x, early, _ = _banded_run(_NonzeroResidual(), tolerance, 0.97)
    strict_x, strict, _ = _banded_run(_NonzeroResidual(), tolerance, 0.99)
    assert early.iterations == plain.iterations - 1 and strict.iterations == plain.iterations
    last, before = decreases[early.iterations - 1], decreases[early.iterations - 2]
    assert last > tolerance and last**2 / before < tolerance  # the plain test would go on; the prediction stops
    assert decreases[early.iterations] <= last**2 / before  # and the step it leaves out gains no more than predicted
    assert np.array_equal(strict_x, plain_x) and np.allclose(early_x, plain_x, atol=1e-2)


class _RejectsOneCandidate(_NonzeroResidual):
    """:class:`_NonzeroResidual` whose ``rejected``-th cost evaluation (1-based; only candidates'
    costs are evaluated) reads far too high, so that candidate is rejected and its step halved."""

    def __init__(self, rejected: int):
        self.rejected, self.evaluations = rejected, 0

    def cost(self, x, reweighting, temporal):
        self.evaluations += 1
        return super().cost(x, reweighting, temporal) + (1e6 if self.evaluations == self.rejected else 0.0)


def test_no_next_decrease_is_predicted_from_or_right_after_a_halved_step():
    """A halved step's decrease says how short it was: the phase predicts nothing from it, nor
    from the whole step after it, and runs as the plain tolerance test does, although both
    predictions would have stopped it early; after two whole steps it predicts again."""
    tolerance = 2.5e-3

    def run(rejected, predict_ratio):
        return _banded_run(_RejectsOneCandidate(rejected), tolerance, predict_ratio)

    plain_x, plain, decreases = run(3, None)  # the third step's first candidate is rejected
    early_x, early, _ = run(3, 0.97)
    assert plain.rejected == early.rejected == 1 and plain.iterations == 5
    whole, halved, after = decreases[1:4]
    assert halved > tolerance and halved**2 / whole < tolerance  # a prediction from the halved step stops
    assert after > tolerance and after**2 / halved < tolerance  # one from the step after it too
    assert early.iterations == plain.iterations and np.array_equal(early_x, plain_x)
    _, plain, _ = run(2, None)  # the second step is halved: steps 3 and 4 are whole
    _, early, _ = run(2, 0.97)
    assert early.rejected == 1 and early.iterations == plain.iterations - 1 == 4


def test_damping_follows_nielsen_s_rule():
    """A third after a step the model predicted (gain ratio 1, or better), unchanged at ratio
    1/2, double at 0; a huge ratio (a vanishing prediction) is a third, not an overflow."""
    from pipeline.retarget.levenberg_marquardt import damping_factor

    assert damping_factor(1.0) == pytest.approx(1.0 / 3.0)
    assert damping_factor(2.0) == pytest.approx(1.0 / 3.0)
    assert damping_factor(0.5) == pytest.approx(1.0)
    assert damping_factor(0.0) == pytest.approx(2.0)
    assert damping_factor(1e300) == pytest.approx(1.0 / 3.0)
