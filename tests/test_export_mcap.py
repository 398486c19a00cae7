"""MCAP export for Foxglove: round trips of a human chunk and a G1 motion, timestamps and
quaternion order."""

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.config import build, compose
from pipeline.curation.curate import CurationConfig, curate_clip
from pipeline.export.clips import robot_clip
from pipeline.export.foxglove import REGIONS, Clip, read_mcap, timestamp_ns, write_mcap
from pipeline.foot_geometry import SoleModel
from pipeline.robots.config import RobotConfig
from pipeline.skeleton import SMPL_PARENTS
from pipeline.synthetic import SyntheticConfig, clip_specs, generate


def test_timestamps_are_exact_nanoseconds():
    assert timestamp_ns(0, 30.0) == 0
    assert timestamp_ns(1, 30.0) == 33_333_333 and timestamp_ns(2, 30.0) == 66_666_667
    assert timestamp_ns(30, 30.0) == 1_000_000_000 and timestamp_ns(3, 50.0, start_ns=7) == 60_000_007


def test_curated_chunk_round_trip(tmp_path):
    cfg = SyntheticConfig(clips_per_kind=1, artifact_every=0, duration_s=(6.0, 6.0))
    spec = next(s for s in clip_specs(cfg) if s.clip_id.startswith("walk"))
    chunk = next(c for c in curate_clip(generate(spec, cfg, SoleModel()), CurationConfig()).chunks if c.kept)
    clip = Clip(clip_id=chunk.chunk_id, fps=chunk.motion.fps, skeleton=chunk.motion.joints,
                contacts=chunk.labels)
    messages = read_mcap(write_mcap(clip, tmp_path / "walk.mcap"))
    assert set(messages) == {"/ground", "/skeleton", "/contacts"}
    skeleton = messages["/skeleton"]
    assert len(skeleton) == chunk.motion.num_frames and skeleton[0][1] == "foxglove.SceneUpdate"
    t, _, msg = skeleton[10]
    assert t == timestamp_ns(10, clip.fps)
    entity = msg["entities"][0]
    assert entity["timestamp"] == {"sec": t // 10**9, "nsec": t % 10**9} and entity["frame_id"] == "world"
    spheres = np.array([[s["pose"]["position"][k] for k in "xyz"] for s in entity["spheres"]])
    assert np.allclose(spheres, chunk.motion.joints[10], atol=1e-6)
    points = entity["lines"][0]["points"]
    assert len(points) == 2 * sum(p >= 0 for p in SMPL_PARENTS)
    contacts = messages["/contacts"]
    assert contacts[0][2]["region"] == list(REGIONS)
    assert np.array_equal([m["contact"] for _, _, m in contacts], chunk.labels)


def test_robot_motion_round_trip_with_xyzw_quaternions(tmp_path):
    cfg = compose([])
    robot = build(RobotConfig, OmegaConf.to_container(cfg.robots.g1, resolve=True))
    import mujoco

    model = mujoco.MjModel.from_xml_path(robot.mjcf)
    frames = 5
    qpos = np.tile(model.qpos0, (frames, 1))
    qpos[:, 2] = 0.79
    yaw = np.linspace(0.0, 1.0, frames)
    qpos[:, 3:7] = np.stack([np.cos(yaw / 2), 0 * yaw, 0 * yaw, np.sin(yaw / 2)], axis=1)  # wxyz about z
    qpos[:, 7] = np.linspace(-0.3, 0.3, frames)
    names = [model.joint(j).name for j in range(1, model.njnt)]
    clip = robot_clip("g1_test", robot.mjcf, qpos, 50.0, names)
    messages = read_mcap(write_mcap(clip, tmp_path / "g1.mcap", start_ns=1_000))
    assert set(messages) == {"/ground", "/tf", "/joint_states"}
    t, schema, tf = messages["/tf"][4]
    assert schema == "foxglove.FrameTransforms" and t == 1_000 + 80_000_000
    pelvis = next(x for x in tf["transforms"] if x["child_frame_id"] == clip.body_names[0])
    assert pelvis["parent_frame_id"] == "world"
    assert [pelvis["rotation"][k] for k in "xyzw"] == pytest.approx([0.0, 0.0, np.sin(0.5), np.cos(0.5)])
    assert [pelvis["translation"][k] for k in "xyz"] == pytest.approx(list(qpos[4, :3]))
    assert len(tf["transforms"]) == len(clip.body_names)
    joints = messages["/joint_states"][4][2]
    assert joints["name"] == names and joints["position"] == pytest.approx(list(qpos[4, 7:]))
