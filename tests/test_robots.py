from pathlib import Path

import mujoco
import numpy as np
import pytest

from pipeline.config import build, compose
from pipeline.robots.config import RobotConfig
from pipeline.robots.kinematics import Kinematics, point_jacobians
from pipeline.robots.model import load_robot, mujoco_qpos
from pipeline.rotations import quat_normalize


@pytest.fixture(scope="module", params=["g1", "h1_2", "g1_29dof"])
def robot(request):
    cfg = compose([])
    return load_robot(build(RobotConfig, cfg.robots[request.param]))


def random_configurations(robot, count, rng):
    joints = rng.uniform(robot.lower, robot.upper, (count, robot.num_joints))
    quat = quat_normalize(rng.normal(size=(count, 4)))  # wxyz
    return np.concatenate([rng.normal(size=(count, 3)), quat[:, [1, 2, 3, 0]], joints], axis=1)


def test_every_mjcf_hinge_is_a_degree_of_freedom(robot):
    mj = mujoco.MjModel.from_xml_path(str(robot.path))
    hinges = [mj.joint(i).name for i in range(mj.njnt) if mj.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE]
    assert list(robot.joint_names) == hinges
    assert robot.num_joints == {"g1": 23, "h1_2": 27, "g1_29dof": 29}[robot.name]
    if robot.name == "g1":
        assert "waist_pitch_joint" in robot.joint_names  # the reference freezes it; we do not
    assert np.all(robot.lower < 0) and np.all(robot.upper > 0)
    ranges = mj.jnt_range[[mj.joint(n).id for n in robot.joint_names]]
    assert np.allclose(robot.lower, 0.98 * ranges[:, 0]) and np.allclose(robot.upper, 0.98 * ranges[:, 1])


def test_pinocchio_kinematics_match_mujoco(robot):
    mj = mujoco.MjModel.from_xml_path(str(robot.path))
    data = mujoco.MjData(mj)
    rng = np.random.default_rng(0)
    q = random_configurations(robot, 25, rng)
    kin = Kinematics(robot)
    points = kin.points(q)
    worst = 0.0
    for t in range(len(q)):
        data.qpos[:] = mujoco_qpos(q[t])
        mujoco.mj_kinematics(mj, data)
        for i, name in enumerate(robot.point_names):
            link = robot.config.points[name]
            body = mj.body(link.link).id
            expected = data.xpos[body] + data.xmat[body].reshape(3, 3) @ np.asarray(link.offset)
            worst = max(worst, np.abs(points[t, i] - expected).max())
    assert worst <= 1e-9


def test_the_kept_placements_never_answer_for_other_configurations(robot):
    """The workspace keeps the last configurations' placements: the same configurations again
    (a new array, equal values) reuse them, anything else, the same array changed in place
    included, is computed anew, and changing what it returned changes nothing it keeps."""
    rng = np.random.default_rng(1)
    first, second = random_configurations(robot, 6, rng), random_configurations(robot, 6, rng)
    kin, fresh = Kinematics(robot), lambda q: Kinematics(robot).points(q)
    passes = []
    run_pass = kin._placement_pass
    kin._placement_pass = lambda q: passes.append(len(q)) or run_pass(q)
    points = kin.points(first)
    assert np.array_equal(kin.points(first.copy()), points) and passes == [6]  # reused
    assert np.array_equal(kin.points(second), fresh(second))
    assert np.array_equal(kin.points(first), fresh(first)) and passes == [6, 6, 6]
    first[:, 7:] += 0.1  # in place
    assert np.array_equal(kin.points(first), fresh(first))
    assert not np.array_equal(kin.points(first), points)
    first[0, 7] += 1e-9  # a tiny step is another configuration too
    assert np.array_equal(kin.points(first), fresh(first)) and len(passes) == 5
    assert np.array_equal(kin.points(first[:3]), fresh(first[:3]))
    answer, rotations = kin.points_and_rotations(first, robot.orientation_joint)
    answer[...], rotations[...] = 0.0, 0.0  # what it returns is the caller's to change
    assert np.array_equal(kin.points(first), fresh(first))
    kin.points(first)[...] = 0.0
    kin.points_and_jacobians(first)[0][...] = 0.0
    assert np.array_equal(kin.points(first), fresh(first)) and len(passes) == 7  # first[:3], then first again


def test_point_jacobians_match_finite_differences(robot):
    import pinocchio as pin

    rng = np.random.default_rng(1)
    q = random_configurations(robot, 3, rng)
    kin = Kinematics(robot)
    pos, jac = kin.points_and_jacobians(q)
    eps = 1e-7
    for t in range(len(q)):
        numeric = np.empty_like(jac[t])
        for k in range(robot.model.nv):
            dv = np.zeros(robot.model.nv)
            dv[k] = eps
            plus = kin.points(pin.integrate(robot.model, q[t], dv)[None])[0]
            numeric[:, :, k] = (plus - pos[t]) / eps
        assert np.abs(numeric - jac[t]).max() < 1e-5
    # a subset of the columns (the solver's free variables) is those columns, in C order (a
    # strided copy would slow every product downstream)
    columns = np.arange(0, robot.model.nv, 2)
    sub_pos, sub = kin.points_and_jacobians(q, np.float32, columns)
    assert np.array_equal(sub_pos, pos) and sub.flags["C_CONTIGUOUS"] and sub.dtype == np.float32
    assert np.allclose(sub, jac[..., columns], atol=1e-5)
    # with the root rotations, the first three columns are d point / d (world root translation)
    from pipeline.rotations import quat_to_matrix, xyzw_to_wxyz

    _, world = kin.points_and_jacobians(q, root_rot=quat_to_matrix(xyzw_to_wxyz(q[:, 3:7])))
    for k in range(3):
        shifted = q.copy()
        shifted[:, k] += eps
        assert np.abs((kin.points(shifted) - pos) / eps - world[..., k]).max() < 1e-5
    assert np.array_equal(world[..., 3:], jac[..., 3:])
    # the points and the stacks are of the same frames: one frame of points is not broadcast
    with pytest.raises(ValueError, match="1 frames of points for 3 joint stacks"):
        point_jacobians(kin.joint_jacobians(kin._placements(q)), pos[:1])


def test_g1_layouts_23_and_29_carry_the_same_motion():
    """The 23-DoF G1 padded into the 29-DoF layout (wrists straight) moves every body the two
    models share as the 23-DoF model does: the legs exactly, the upper body within the two
    models' own difference (the 29-DoF torso link sits 1 cm lower on the waist: 0.044 m against
    0.035 + 0.019 m); back again, the wrists are dropped by name."""
    from pipeline.robots.layouts import convert_layout

    cfg = compose([])
    g1, g29 = (load_robot(build(RobotConfig, cfg.robots[name])) for name in ("g1", "g1_29dof"))
    rng = np.random.default_rng(0)
    q23 = random_configurations(g1, 10, rng)
    joints29, dropped = convert_layout(q23[:, 7:], g1.joint_names, g29.joint_names)
    assert dropped == () and joints29.shape == (10, 29)
    wrists = [n for n in g29.joint_names if "wrist" in n]
    assert len(wrists) == 6 and np.all(joints29[:, [g29.joint_names.index(n) for n in wrists]] == 0.0)
    models = [mujoco.MjModel.from_xml_path(str(r.path)) for r in (g1, g29)]
    data = [mujoco.MjData(m) for m in models]
    shared = [models[0].body(b).name for b in range(1, models[0].nbody)
              if mujoco.mj_name2id(models[1], mujoco.mjtObj.mjOBJ_BODY, models[0].body(b).name) >= 0]
    assert len(shared) >= 30
    legs = [i for i, n in enumerate(shared) if any(k in n for k in ("hip", "knee", "ankle"))]
    for t in range(10):
        positions = []
        for model, d, q in zip(models, data, (q23[t], np.concatenate([q23[t, :7], joints29[t]]))):
            d.qpos[:] = mujoco_qpos(q)
            mujoco.mj_kinematics(model, d)
            positions.append(np.array([d.xpos[model.body(n).id] for n in shared]))
        gap = np.linalg.norm(positions[0] - positions[1], axis=-1)
        assert len(legs) == 12 and gap[legs].max() < 1e-9 and gap.max() < 0.015
    back, dropped = convert_layout(joints29 + 0.1, g29.joint_names, g1.joint_names)
    assert set(dropped) == set(wrists) and np.allclose(back, q23[:, 7:] + 0.1)
    with pytest.raises(ValueError, match="already has"):
        convert_layout(q23[:, 7:], g1.joint_names, g29.joint_names, fill={"left_knee_joint": 0.3})


def test_a_joint_moves_a_point_exactly_where_point_moves_says(robot):
    """At random configurations (not the ones the model sampled), turning a joint moves some
    robot point if and only if ``point_moves`` marks it: the H1-2's elbow rolls and wrist
    pitches and yaws and the 29-DoF G1's wrists move none; every other joint moves one."""
    rng = np.random.default_rng(7)
    q = random_configurations(robot, 6, rng)
    kin = Kinematics(robot)
    base = kin.points(q)
    moves = robot.point_moves[:, 6:].any(axis=0)
    for j in range(robot.num_joints):
        turned = q.copy()
        turned[:, 7 + j] += 0.3
        shift = np.abs(kin.points(turned) - base).max()
        assert (shift > 1e-6) == moves[j], (robot.joint_names[j], shift)
    assert np.array_equal(robot.point_moves, robot.point_moves & robot.point_support)
    held = {"g1": [], "h1_2": [f"{s}_{j}_joint" for s in ("left", "right") for j in ("elbow_roll", "wrist_pitch", "wrist_yaw")],
            "g1_29dof": [f"{s}_wrist_{a}_joint" for s in ("left", "right") for a in ("roll", "pitch", "yaw")]}
    assert sorted(n for n, m in zip(robot.joint_names, moves) if not m) == sorted(held[robot.name])


def test_joint_jacobians_from_placements_are_pinocchio_s(robot):
    """The world joint Jacobian stacks built from the placements equal Pinocchio's
    ``computeJointJacobians`` at random configurations (every joint, the free-flyer's six
    columns included)."""
    import pinocchio as pin

    rng = np.random.default_rng(2)
    q = random_configurations(robot, 12, rng)
    kin = Kinematics(robot)
    ours = kin.joint_jacobians(kin._placements(q))
    data = robot.model.createData()
    for t in range(len(q)):
        pin.computeJointJacobians(robot.model, data, q[t])
        assert np.abs(ours[t] - data.J).max() < 1e-12


def _attached_arm(folder: Path) -> Path:
    """A torso with a free joint and a waist hinge, and an arm model (its own file, one hinge
    ``elbow``) attached to it with ``<model>`` and ``<attach>``; MuJoCo compiles it."""
    (folder / "arm").mkdir(parents=True)
    (folder / "arm" / "arm.xml").write_text(
        '<mujoco><worldbody><body name="forearm"><joint name="elbow" type="hinge" range="-1 1"/>'
        '<geom size="0.05" mass="1"/></body></worldbody></mujoco>')
    robot = folder / "robot.xml"
    robot.write_text(
        '<mujoco><asset><model name="arm" file="arm/arm.xml"/></asset><worldbody>'
        '<body name="torso"><freejoint/><geom size="0.1" mass="5"/>'
        '<body name="chest"><joint name="waist" type="hinge" range="-1 1"/><geom size="0.1" mass="1"/>'
        '<attach model="arm" body="forearm" prefix="left_"/></body></body></worldbody></mujoco>')
    assert mujoco.MjModel.from_xml_path(str(robot)).njnt == 3
    return robot


def _config(name: str, mjcf) -> RobotConfig:
    """A robot of ``mjcf`` with one point on its ``torso`` and nothing to retarget."""
    return build(RobotConfig, {"name": name, "mjcf": str(mjcf), "points": {"torso": {"link": "torso"}},
                               "keypoints": {}, "bones": [], "feet": {}, "velocity_limits": {"default": 10.0}})


@pytest.mark.parametrize("root", ["", '<body name="leg"><joint name="knee" type="hinge" range="-1 1"/>'
                                      '<geom size="0.05" mass="1"/></body>'])
def test_a_model_without_a_floating_base_is_refused_with_the_fix(tmp_path, root):
    """A robot whose root body is fixed to the world (no joint on it, as in many converted
    URDFs), with a hinged child or with no joint at all, is refused, naming its file and the
    fix."""
    robot = tmp_path / "fixed.xml"
    robot.write_text(f'<mujoco><worldbody><body name="torso"><geom size="0.1" mass="1"/>{root}</body>'
                     '</worldbody></mujoco>')
    with pytest.raises(ValueError, match=r"robot fixed: the root body of .*fixed\.xml has no free joint.*add "
                                         r"<freejoint/> to that body"):
        load_robot(_config("fixed", robot))


def test_a_model_whose_joints_pinocchio_does_not_read_is_refused(tmp_path):
    """Pinocchio's MJCF parser skips an attached model: its hinge would be missing from the
    retargeting and present in the simulation. Loading the robot is refused, naming the joint;
    the model's file list refuses the ``<model>`` element, naming the file."""
    from pipeline.robots.model_files import model_xml_files

    robot = _attached_arm(tmp_path)
    with pytest.raises(ValueError, match=r"robot armed: MuJoCo reads 2 joints below the root .*Pinocchio's MJCF "
                                         r"parser 1 \(MuJoCo's alone: \['left_elbow'\]; Pinocchio's alone: \[\]\)"):
        load_robot(_config("armed", robot))
    with pytest.raises(ValueError, match=r"it attaches the model file 'arm/arm\.xml' \(<model>, <attach>\)"):
        model_xml_files(robot)


_TORSO_AND_LEG = ('<body name="torso"><freejoint/><geom size="0.1" mass="5"/><body name="leg">'
                  '<joint name="knee" type="hinge"{range}/><geom size="0.05" mass="1"/></body></body>')
_DUMMY = ('<body name="dummy" pos="0 0 20"><inertial pos="0 0 0" mass="0.1" diaginertia="0.1 0.1 0.1"/>'
          '<joint name="not_used"/></body>')


@pytest.mark.parametrize("body, keyframe, problem", [
    # a vendor's dummy body beside the robot: Pinocchio's parser drops every tree but the first
    (_TORSO_AND_LEG.format(range=' range="-1 1"') + _DUMMY, "",
     r"MuJoCo reads 2 joints below the root .*parser 1 \(MuJoCo's alone: \['not_used'\].*bodies beside the "
     r"robot's root body"),
    # and with a keyframe for MuJoCo's configuration, the parser itself fails: named with the file
    (_TORSO_AND_LEG.format(range=' range="-1 1"') + _DUMMY,
     '<keyframe><key name="home" qpos="0 0 1 1 0 0 0 0 0"/></keyframe>',
     r"Pinocchio's MJCF parser cannot read \S+vendor\.xml: Keyframe size does not match model size"),
    (_TORSO_AND_LEG.format(range=""), "", r"every joint needs a range in the MJCF, and \['knee'\] in \S+vendor\.xml"),
])
def test_vendor_model_quirks_are_refused_naming_the_file_and_the_joints(tmp_path, body, keyframe, problem):
    """Models as vendors ship them, which MuJoCo compiles: each refusal names the robot, the file
    and what to change."""
    robot = tmp_path / "vendor.xml"
    robot.write_text(f"<mujoco><worldbody>{body}</worldbody>{keyframe}</mujoco>")
    mujoco.MjModel.from_xml_path(str(robot))
    with pytest.raises(ValueError, match=rf"robot vendor: {problem}"):
        load_robot(_config("vendor", robot))
