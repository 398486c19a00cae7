"""Policy learning and evaluation: split, categories, success rates, rewards, the environment and
the CPU demo's learning check, on G1 (../shared/robots) tracking synthetic motions retargeted
by PhySINK."""

import json

import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf

from pipeline.config import build, compose
from pipeline.curation.curate import CurationConfig, curate_clip
from pipeline.foot_geometry import SoleModel
from pipeline.learning.config import TrainConfig
from pipeline.learning.evaluate import (
    clip_outcome, evaluate_clips, pd_replay, policy_controller, success_rates,
)
from pipeline.learning.mdp import Reference, State, rewards
from pipeline.learning.motion_library import MotionLibrary, build_library, clip_table, standing_library
from pipeline.learning.split import CategoryThresholds, categorize, is_test_clip, motion_features
from pipeline.learning.train import load_policy, make_env, save_checkpoint, train_policy, training_clips
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot
from pipeline.rotations import matrix_to_quat
from pipeline.synthetic import SyntheticConfig, clip_specs, generate

torch.set_num_threads(1)


# --------------------------------------------------------------------------------- split
def test_split_is_stable_about_ten_percent_and_independent_of_other_sources():
    # golden assignments (sha256 of "<source>/<clip id>", first 8 bytes < 10% of 2**64): a change
    # of the split rule, or of what it hashes, moves clips between train and test and fails here
    held = [("synthetic", "walk_002_clean"), ("synthetic", "kick_000_clean"), ("synthetic", "reach_000_clean"),
            ("synthetic", "jump_002_jitter")]
    kept = [("synthetic", "walk_000_clean"), ("synthetic", "walk_002_jitter"), ("cmu_bvh", "131_01"),
            ("cmu_bvh", "01_01"), ("humanml3d", "new_joints_012314")]
    assert [is_test_clip(*c) for c in held] == [True] * len(held)
    assert [is_test_clip(*c) for c in kept] == [False] * len(kept)
    assert is_test_clip("other_source", "walk_002_clean") is False  # the source is part of the name
    names = [f"clip_{i:05d}" for i in range(5000)]
    assert 0.08 < np.mean([is_test_clip("amass", n) for n in names]) < 0.12
    assert [is_test_clip("amass", n, 0.0) for n in names[:100]] == [False] * 100
    assert all(is_test_clip("amass", n, 1.0) for n in names[:100])


# --------------------------------------------------------------------------------- categories
def _trajectory(kind: str, seconds: float = 4.0, fps: float = 50.0):
    """A hand-made root trajectory (positions, rotations) and foot heights."""
    t = np.arange(int(seconds * fps) + 1) / fps
    pos = np.zeros((len(t), 3))
    pos[:, 2] = 0.79
    yaw = np.zeros(len(t))
    feet = np.zeros((len(t), 2))
    if kind == "walk":
        pos[:, 0] = 1.0 * t
        feet[:, 0] = 0.1 * np.clip(np.sin(2 * np.pi * t), 0, None)
    elif kind == "squat":
        pos[:, 2] -= 0.1 * (1 - np.cos(np.pi * t))
    elif kind == "turn":
        yaw = np.pi / 2 * t / seconds
    elif kind == "kick":
        feet[:, 1] = 0.4 * np.clip(np.sin(np.pi * t / 2), 0, None)
    elif kind == "sway":  # stationary: small pelvis motion, feet planted
        pos[:, 0] = 0.02 * np.sin(2 * np.pi * t)
        pos[:, 2] += 0.01 * np.sin(2 * np.pi * t)
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.zeros((len(t), 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, -s, s, c, 1.0
    return pos, rot, feet, fps


@pytest.mark.parametrize("kind, category", [("walk", "horizontal"), ("squat", "vertical"), ("turn", "angular"),
                                            ("kick", "angular"), ("sway", "stationary")])
def test_categories_of_hand_made_trajectories(kind, category):
    assert categorize(motion_features(*_trajectory(kind)), CategoryThresholds()) == category


def test_category_thresholds_decide():
    walk = motion_features(*_trajectory("walk"))
    assert walk["horizontal_speed"] == pytest.approx(1.0, rel=1e-6)
    assert categorize(walk, CategoryThresholds(horizontal_speed=1.5)) == "stationary"  # its feet lift 0.1 m only
    turn = motion_features(*_trajectory("turn"))
    assert turn["yaw_change_deg"] == pytest.approx(90.0, rel=1e-6)
    assert categorize(turn, CategoryThresholds(angular_yaw_deg=100.0)) == "stationary"


# --------------------------------------------------------------------------------- success
def test_clip_outcome_and_success_rates_on_hand_made_error_curves():
    steady = np.full(100, 0.05)
    late_fall = np.concatenate([np.full(80, 0.1), np.linspace(0.1, 0.8, 20)])
    strict, loose = clip_outcome(late_fall, (0.15, 0.5))
    first_over = int(np.flatnonzero(late_fall >= 0.15)[0])
    assert strict == {"threshold_m": 0.15, "failure_step": first_over, "success": False}
    assert loose["success"] is False and loose["failure_step"] > first_over
    assert clip_outcome(steady, (0.15, 0.5))[0] == {"threshold_m": 0.15, "failure_step": -1, "success": True}
    assert clip_outcome(np.array([0.149, 0.15]), (0.15,))[0]["success"] is False  # reaching it fails

    rows = []
    for category, curves in {"stationary": [steady, steady, late_fall], "horizontal": [late_fall],
                             "vertical": [np.full(10, 0.3)]}.items():
        for curve in curves:
            rows += [{"category": category, **o} for o in clip_outcome(curve, (0.15, 0.5))]
    rates = success_rates(pd.DataFrame(rows), (0.15, 0.5))
    assert rates["15cm"] == {"total": 40.0, "stationary": pytest.approx(200 / 3), "angular": None,
                             "vertical": 0.0, "horizontal": 0.0}
    assert rates["50cm"]["total"] == 60.0 and rates["50cm"]["vertical"] == 100.0
    # any thresholds fit the long table: a third one adds rows, not columns
    assert set(success_rates(pd.DataFrame([{"category": "stationary", **o} for o in clip_outcome(
        steady, (0.03, 0.15, 0.5))]), (0.03, 0.15, 0.5))) == {"3cm", "15cm", "50cm"}


# --------------------------------------------------------------------------------- rewards
def _state_and_reference(n=2, bodies=3, joints=4):
    g = torch.Generator().manual_seed(0)
    quat = torch.nn.functional.normalize(torch.randn(n, bodies, 4, generator=g), dim=-1)
    state = State(body_pos=torch.randn(n, bodies, 3, generator=g), body_quat=quat,
                  body_lin_vel=torch.randn(n, bodies, 3, generator=g), body_ang_vel=torch.randn(n, bodies, 3, generator=g),
                  joint_pos=torch.zeros(n, joints), joint_vel=torch.full((n, joints), 2.0),
                  joint_torque=torch.full((n, joints), -3.0), action=torch.ones(n, joints), last_action=torch.zeros(n, joints))
    ref = Reference(body_pos=state.body_pos[:, None].clone(), body_quat=state.body_quat[:, None].clone(),
                    body_lin_vel=state.body_lin_vel[:, None].clone(), body_ang_vel=state.body_ang_vel[:, None].clone(),
                    joint_pos=torch.zeros(n, 1, joints), time=torch.zeros(n, 1))
    return state, ref


def test_reward_terms_on_hand_made_states():
    state, ref = _state_and_reference()
    for name in ("body_position", "root_height", "body_rotation", "body_velocity", "body_angular_velocity"):
        assert torch.allclose(rewards.TERMS[name](state, ref, 10.0), torch.ones(2)), name  # perfect tracking
    ref.body_pos[:, 0] += torch.tensor([0.1, 0.0, 0.0])  # every body 10 cm off
    assert torch.allclose(rewards.body_position(state, ref, 100.0), torch.exp(torch.tensor(-1.0)))
    assert torch.allclose(rewards.root_height(state, ref, 100.0), torch.ones(2))  # horizontal offset only
    ref.body_pos[:, 0, 0, 2] += 0.1
    assert torch.allclose(rewards.root_height(state, ref, 100.0), torch.exp(torch.tensor(-1.0)))
    # a rotation of 0.2 rad about z of every body
    turn = torch.tensor([np.cos(0.1), 0.0, 0.0, np.sin(0.1)], dtype=torch.float32)
    from pipeline.learning.mdp import quaternions as Q
    ref.body_quat[:, 0] = Q.multiply(state.body_quat, turn.expand_as(state.body_quat))
    assert torch.allclose(rewards.body_rotation(state, ref, 10.0), torch.exp(torch.tensor(-0.4)), atol=1e-5)
    assert torch.allclose(rewards.power(state, ref), torch.full((2,), 24.0))  # 4 joints x |-3 Nm x 2 rad/s|
    assert torch.allclose(rewards.action_rate(state, ref), torch.full((2,), 4.0))


# --------------------------------------------------------------------------------- environment
@pytest.fixture(scope="module")
def config():
    cfg = compose([])
    robot = build(RobotConfig, OmegaConf.to_container(cfg.robots.g1, resolve=True))
    return cfg, robot, build(TrainConfig, OmegaConf.to_container(cfg.train, resolve=True))


@pytest.fixture(scope="module")
def library(config):
    """G1 motion library of synthetic clips (one of each kind, clean) retargeted by PhySINK."""
    cfg, robot, train = config
    retargeter = Retargeter(load_robot(robot), build(RetargetConfig, OmegaConf.to_container(cfg.retarget)))
    synth = SyntheticConfig(clips_per_kind=1, artifact_every=0, duration_s=(8.0, 8.0))
    rows = []
    for spec in clip_specs(synth):
        for chunk in curate_clip(generate(spec, synth, SoleModel()), CurationConfig()).chunks:
            if not chunk.kept:
                continue
            m = chunk.motion
            tr = retargeter.run("physink", m.joints.astype(np.float64), m.foot_points.astype(np.float64),
                                chunk.labels, m.fps).trajectory
            rows.append({"chunk_id": chunk.chunk_id, "clip_id": m.clip_id, "source": "synthetic", "fps": m.fps,
                         "root_pos": tr.root_pos, "root_quat": matrix_to_quat(tr.root_rot), "joint_pos": tr.joints})
    frame = pd.DataFrame(rows)
    video = frame.iloc[:1].assign(source="video", chunk_id="video/0")
    return build_library(robot.mjcf, pd.concat([frame, video], ignore_index=True), train.library.fps,
                         train.library.test_fraction, train.library.categories, test_sources=("video",))


def test_library_holds_mujoco_kinematics_at_the_control_rate(config, library):
    cfg, robot, train = config
    import mujoco

    model = mujoco.MjModel.from_xml_path(robot.mjcf)
    data = mujoco.MjData(model)
    c = 1
    frame = library.starts[c] + 10
    data.qpos[:] = library.qpos[frame]
    mujoco.mj_kinematics(model, data)
    bodies = [model.body(n).id for n in library.body_names]
    assert np.allclose(data.xpos[bodies], library.body_pos[frame], atol=1e-9)
    # velocities are the central differences of the positions at 50 Hz
    diff = (library.body_pos[frame + 1] - library.body_pos[frame - 1]) * 25.0
    assert np.allclose(library.body_lin_vel[frame], diff, atol=1e-9)
    table = clip_table(library)
    assert set(table.category) <= {"stationary", "angular", "vertical", "horizontal"}
    video, synthetic = table.clip_source == "video", table.clip_source == "synthetic"
    assert video.sum() == 1 and synthetic.sum() == library.num_clips - 1
    assert (table.split[video] == "test_source").all() and (table.split[synthetic] != "test_source").all()
    assert table.groupby("category").size().sum() == library.num_clips
    # every chunk of a clip falls on the same side of the split, and clips have several chunks
    assert (table[synthetic].groupby("clip_id").size() >= 2).all()
    assert (table.groupby(["clip_source", "clip_id"]).split.nunique() == 1).all()
    walk = table[table.clip_id.str.startswith("walk")]
    assert len(walk) > 0 and (walk.category == "horizontal").all() and (walk.horizontal_speed > 0.4).all()


def test_library_round_trips_and_selects(tmp_path, library):
    library.save(tmp_path / "lib.npz")
    loaded = MotionLibrary.load(tmp_path / "lib.npz")
    assert loaded.body_names == library.body_names and np.array_equal(loaded.qpos, library.qpos)
    # the library records its test sources (the evaluation's test sets), kept through a round trip
    assert library.test_sources == loaded.test_sources == ("video",)
    with np.load(tmp_path / "lib.npz") as data:  # a library written before it recorded them is refused
        np.savez(tmp_path / "old.npz", **{k: data[k] for k in data.files if k != "test_sources"})
    with pytest.raises(ValueError, match=r"old\.npz: a motion library without \['test_sources'\].*rebuild it"):
        MotionLibrary.load(tmp_path / "old.npz")
    train = training_clips(loaded, 1)
    assert (train.splits == "train").all() and len(set(train.categories)) == train.num_clips
    assert np.array_equal(train.qpos[: train.lengths[0]],
                          library.qpos[library.starts[list(library.chunk_ids).index(train.chunk_ids[0])]:][: train.lengths[0]])


def test_environment_starts_in_the_reference_state_and_pd_replay_tracks_a_while(config, library):
    cfg, robot, train = config
    env = make_env(robot, library, train, num_envs=4, auto_reset=False)
    ids = torch.arange(4)
    env.reset_to(ids, torch.tensor([0, 1, 2, 3]), torch.tensor([0, 5, 10, 15]))
    state = env.state
    now, future = env.reference()
    assert torch.allclose(state.body_pos, now.body_pos[:, 0], atol=1e-5)
    assert future.body_pos.shape[1] == len(train.env.future_steps)
    obs = env.get_observations()
    assert obs["policy"].shape[0] == 4 and obs["student"].shape[1] < obs["policy"].shape[1]
    # the reference action reproduces the reference joint angles
    targets = env._default + env._scale * obs["reference_action"]
    assert torch.allclose(targets, env.reference_joint_targets(), atol=1e-5)
    _, reward, done, extras = pd_replay(env, obs)
    assert not done.any() and (reward > 0).all() and extras["log"]["/tracking/mean_body_error_m"] < 0.05


def test_evaluation_and_checkpoints(tmp_path, config, library):
    cfg, robot, train = config
    env = make_env(robot, library, train, num_envs=8, auto_reset=False)
    clips = list(range(min(3, library.num_clips)))
    replay = evaluate_clips(env, pd_replay, clips, "body", (0.15, 0.5))
    assert list(dict.fromkeys(replay.chunk_id)) == [library.chunk_ids[c] for c in clips]
    assert len(replay) == 2 * len(clips) and set(replay.threshold_m) == {0.15, 0.5}
    assert (replay.evaluated_steps <= replay.clip_steps).all() and (replay.body_error_mean > 0).all()
    # a failure step is a step whose error reached the threshold, and success means none did
    assert (replay.success == (replay.failure_step < 0)).all()
    failed = replay[~replay.success]
    assert len(failed) > 0  # PD replay loses 15 cm tracking on these clips
    for _, row in failed.iterrows():
        assert 0 <= row.failure_step < row.evaluated_steps
    # success: the error stays under the threshold to the clip's end (a lenient one, to succeed)
    lenient = evaluate_clips(env, pd_replay, clips[:1], "body", (5.0,))
    assert lenient.success.all() and (lenient.failure_step < 0).all() and (lenient.body_error_max < 5.0).all()
    assert (lenient.evaluated_steps == lenient.clip_steps).all()  # played to the clip's end
    # a saved teacher checkpoint loads into a policy that acts like the trained runner's
    train_env = make_env(robot, training_clips(library, 1), train, num_envs=8)
    probe_env = make_env(robot, training_clips(library, 1), train, num_envs=4, auto_reset=False)
    from dataclasses import replace
    runner, record, curve = train_policy("teacher", train_env, probe_env, replace(train.teacher, iterations=1), 1)
    save_checkpoint(runner, tmp_path / "teacher.pt")
    policy = load_policy("teacher", tmp_path / "teacher.pt", env, train.teacher.runner)
    obs = env.get_observations()
    with torch.inference_mode():
        assert torch.allclose(policy(obs), runner.get_inference_policy()(obs), atol=1e-6)
    teacher = evaluate_clips(env, policy_controller(policy), clips, "body", (0.15, 0.5))
    assert len(teacher) == 2 * len(clips) and set(curve.columns) >= {"iteration", "mean_episode_length"}
    assert record["iterations"] == 1 and record["env_steps"] == 8 * train.teacher.runner["num_steps_per_env"]
    for probe in ("probe_before", "probe_after"):
        assert 0 < record[probe]["mean_episode_length"] <= probe_env.max_episode_length


@pytest.mark.slow
def test_the_teacher_learns_to_stand_with_the_robots_own_servos(config):
    """The learning check (fixed seeds): the G1 holding its default pose with its own 10 Hz
    servos, which PD replay cannot do for long (its ankles are too soft: it falls within about a
    second). From the same fixed reference-state starts, the deterministic teacher's mean episode
    length and return rise by at least 10% in 60 PPO iterations on 32 environments (measured:
    +26% and +52%, about 85 s on a 2-core AMD EPYC VM). The demo's own short training is
    reported, not checked (README, "The learning check")."""
    from dataclasses import replace

    cfg, robot, train = config
    own = replace(train, servo_frequency_hz=None, env=replace(train.env, num_envs=32), probe_envs=32)
    library = standing_library(robot, 4.0, train.library.fps, train.library.categories)
    env = make_env(robot, library, own)
    probe_env = make_env(robot, library, own, num_envs=own.probe_envs, auto_reset=False)
    iterations = 60
    _, record, _ = train_policy("teacher", env, probe_env, replace(own.teacher, iterations=iterations), own.probe_seed)
    before, after = record["probe_before"], record["probe_after"]
    print(f"learning probe before: {before}; after {iterations} iterations: {after}")
    # the task PD replay fails: before training (the teacher acts as PD replay) the probe loses
    # track in well under the clip's length
    assert before["mean_episode_length"] < 0.5 * probe_env.max_episode_length, record
    assert after["mean_episode_length"] >= 1.1 * before["mean_episode_length"], record
    assert after["mean_episode_return"] >= 1.1 * before["mean_episode_return"], record


@pytest.mark.slow
def test_warp_backend_runs_on_cpu_like_mujoco(config, library):
    """MuJoCo Warp (the GPU configuration's engine) on Warp's CPU device: a few steps of PD
    replay from the same reference states agree with plain MuJoCo."""
    cfg, robot, train = config
    from dataclasses import replace
    warp_cfg = replace(train, env=replace(train.env, backend="warp", device="cpu"))
    envs = [make_env(robot, library, t, num_envs=2, auto_reset=False) for t in (train, warp_cfg)]
    for env in envs:
        env.reset_to(torch.arange(2), torch.tensor([0, 1]), torch.tensor([3, 7]))
        obs = env.get_observations()
        for _ in range(3):
            obs, reward, done, _ = pd_replay(env, obs)
    cpu, warp = (env.state for env in envs)
    assert torch.isfinite(warp.body_pos).all()
    assert torch.allclose(warp.body_pos, cpu.body_pos, atol=2e-3)
    assert torch.allclose(warp.joint_pos, cpu.joint_pos, atol=2e-2)


@pytest.mark.parametrize("robot_name", ["g1", "h1_2"])
def test_each_robot_stands_in_the_environment(robot_name):
    """A hand-made reference: the robot's default pose at its default root height for 2 s.
    With the robot's own servos, PD replay holds it for the first half second (mean body error
    under 5 cm), and the observation sizes follow the robot."""
    cfg = compose([])
    robot = build(RobotConfig, OmegaConf.to_container(cfg.robots[robot_name], resolve=True))
    train = build(TrainConfig, OmegaConf.to_container(cfg.train, resolve=True))
    from dataclasses import replace

    library = standing_library(robot, 2.0, 50.0, CategoryThresholds())
    names = list(load_robot(robot).joint_names)
    assert library.categories.tolist() == ["stationary"] and library.splits.tolist() == ["train"]
    env = make_env(robot, library, replace(train, servo_frequency_hz=None), num_envs=2, auto_reset=False)
    env.reset_to(torch.arange(2), torch.zeros(2, dtype=torch.long), torch.zeros(2, dtype=torch.long))
    obs = env.get_observations()
    n, bodies = len(names), len(library.body_names)
    assert obs["reference_action"].shape == (2, n)
    assert obs["student"].shape[1] == 1 + 3 * (bodies - 1) + 6 * bodies + 6 * bodies + 3 * n + 11 * len(train.env.future_steps)
    errors = []
    for _ in range(25):
        obs, reward, done, extras = pd_replay(env, obs)
        errors.append(float(extras["log"]["/tracking/mean_body_error_m"]))
    assert max(errors) < 0.05 and not done.any()
