"""The trainers' formats on real retargeted motion (CMU BVH and HumanML3D samples through PhySINK
to the 29-DoF G1): every file read back gives the robot's forward kinematics to 1e-6 m, in the
model's body order, the format's quaternion order and the rate asked for."""

import io
import json
import pickle
from pathlib import Path

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from scipy.spatial.transform import Rotation

from pipeline.config import build, compose
from pipeline.curation.curate import CurationConfig, curate_clip
from pipeline.export.trainers import FORMATS, ExportModel, MotionClip, export_clips
from pipeline.readers.options import ReadOptions
from pipeline.readers.positional import read_bvh_motion, read_joint_array_motion
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.robots.config import RobotConfig
from pipeline.robots.layouts import convert_layout
from pipeline.robots.model import load_robot
from pipeline.rotations import matrix_to_quat, xyzw_to_wxyz
from pipeline.simulation.kinematics import body_poses
from stages.export import export_model

FPS = 50.0


@pytest.fixture(scope="module")
def setup(motions_dir, skeleton_maps):
    """Kept chunks of a real BVH and a real HumanML3D clip, retargeted to the 29-DoF and the
    23-DoF G1."""
    cfg = compose([])
    options = ReadOptions(skeleton_maps=skeleton_maps)
    motions = [read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options),
               read_joint_array_motion(motions_dir / "humanml3d" / "new_joints_012314.npy", "humanml3d",
                                       ReadOptions(skeleton_maps=skeleton_maps, skeleton_map="smpl22"))]
    kept = [[c for c in curate_clip(m, CurationConfig()).chunks if c.kept] for m in motions]
    chunks = kept[0][:2] + kept[1][:1]  # two BVH chunks and a HumanML3D one
    assert len(chunks) == 3 and len(kept[1]) > 0
    config = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    clips = {}
    for name in ("g1_29dof", "g1"):
        robot = load_robot(build(RobotConfig, cfg.robots[name]))
        rt = Retargeter(robot, config)
        clips[name] = []
        clips[f"{name} joint names"] = robot.joint_names  # the solver's (Pinocchio's) joint order
        for chunk in chunks:
            m = chunk.motion
            tr = rt.run("physink", m.joints.astype(np.float64), m.foot_points.astype(np.float64), chunk.labels,
                        m.fps).trajectory
            clips[name].append(MotionClip(chunk.chunk_id, m.fps, tr.root_pos, matrix_to_quat(tr.root_rot), tr.joints,
                                          chunk.labels, {"chunk_id": chunk.chunk_id}))
    return cfg, clips


def _restricted_pickle(data: bytes):
    """Unpickle only numpy arrays and builtins (reading back our own GMR files; the pipeline
    itself never unpickles)."""
    allowed = {("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
               ("numpy", "ndarray"), ("numpy", "dtype"), ("numpy.core.multiarray", "scalar"),
               ("numpy._core.multiarray", "scalar")}

    class Restricted(pickle.Unpickler):
        def find_class(self, module, name):
            if (module, name) not in allowed:
                raise pickle.UnpicklingError(f"refusing {module}.{name}")
            return super().find_class(module, name)

    return Restricted(io.BytesIO(data)).load()


def read_back(fmt: str, path: Path, model: ExportModel) -> dict:
    """qpos (T, 7 + n; MuJoCo wxyz) and, where the format stores them, body positions and wxyz
    orientations (T, B, ...) in the model's body order, and the rate."""
    n = len(model.joint_names)
    if fmt == "mjlab":
        data = np.load(path)
        assert set(data.files) == {"fps", "joint_pos", "joint_vel", "body_pos_w", "body_quat_w", "body_lin_vel_w",
                                   "body_ang_vel_w"}
        assert all(data[k].dtype == np.float32 for k in data.files if k != "fps")
        pos, quat = data["body_pos_w"].astype(np.float64), data["body_quat_w"].astype(np.float64)
        qpos = np.concatenate([pos[:, 0], quat[:, 0], data["joint_pos"]], axis=1)  # body 0 is the root
        return {"qpos": qpos, "body_pos": pos, "body_quat": quat, "fps": float(data["fps"][0]),
                "lin_vel": data["body_lin_vel_w"], "ang_vel": data["body_ang_vel_w"], "joint_vel": data["joint_vel"]}
    if fmt == "holosoma":
        data = np.load(path)  # allow_pickle=False: names must be string arrays
        assert list(data["joint_names"]) == list(model.joint_names)
        assert list(data["body_names"]) == ["world", *model.body_names]
        assert data["joint_pos"].shape[1] == 7 + n and data["joint_vel"].shape[1] == 6 + n
        return {"qpos": data["joint_pos"].astype(np.float64), "body_pos": data["body_pos_w"][:, 1:].astype(np.float64),
                "body_quat": data["body_quat_w"][:, 1:].astype(np.float64), "fps": float(data["fps"][0]),
                "lin_vel": data["body_lin_vel_w"][:, 1:], "ang_vel": data["body_ang_vel_w"][:, 1:],
                "joint_vel": data["joint_vel"][:, 6:]}
    if fmt == "beyondmimic":
        rows = np.loadtxt(path, delimiter=",", ndmin=2)  # no header: the first row is a frame
        assert rows.shape[1] == 7 + n
        return {"qpos": np.concatenate([rows[:, :3], xyzw_to_wxyz(rows[:, 3:7]), rows[:, 7:]], axis=1)}
    if fmt == "protomotions":
        data = torch.load(path, weights_only=True)
        rot = xyzw_to_wxyz(data["rigid_body_rot"].numpy().astype(np.float64))
        pos = data["rigid_body_pos"].numpy().astype(np.float64)
        contacts = data["rigid_body_contacts"].numpy()
        assert contacts.dtype == bool and contacts.shape == pos.shape[:2]
        qpos = np.concatenate([pos[:, 0], rot[:, 0], data["dof_pos"].numpy()], axis=1)
        return {"qpos": qpos, "body_pos": pos, "body_quat": rot, "fps": float(data["fps"]), "contacts": contacts,
                "lin_vel": data["rigid_body_vel"].numpy(), "ang_vel": data["rigid_body_ang_vel"].numpy(),
                "joint_vel": data["dof_vel"].numpy()}
    if fmt == "gmr":
        data = _restricted_pickle(path.read_bytes())
        assert data["link_body_list"] == list(model.body_names)
        qpos = np.concatenate([data["root_pos"], xyzw_to_wxyz(data["root_rot"]), data["dof_pos"]], axis=1)
        return {"qpos": qpos, "local": data["local_body_pos"].astype(np.float64), "fps": float(data["fps"])}
    data = np.load(path, allow_pickle=True).item()  # phuma: the release layout is a pickled dict
    qpos = np.concatenate([data["root_trans"], xyzw_to_wxyz(data["root_ori"]), data["dof_pos"]], axis=1)
    return {"qpos": qpos.astype(np.float64), "fps": float(data["fps"])}


@pytest.mark.parametrize("fmt", sorted(FORMATS))
def test_each_format_round_trips_to_the_robots_kinematics(setup, tmp_path, fmt):
    cfg, clips = setup
    model = export_model(cfg, "g1_29dof")
    manifest = export_clips(clips["g1_29dof"], model, {fmt: tmp_path}, FPS)[0][fmt]
    assert manifest["joint_names"] == list(model.joint_names) and len(model.joint_names) == 29
    assert manifest["body_names"][-30:] == list(model.body_names) and len(model.body_names) == 30
    assert json.loads((tmp_path / "manifest.json").read_text()) == manifest
    if fmt == "protomotions":
        listed = (tmp_path / "motions.yaml").read_text()
        assert all(f"file: \"{e['file']}\"" in listed for e in manifest["clips"]) and "weight: 1.0" in listed
    for clip, entry in zip(clips["g1_29dof"], manifest["clips"]):
        back = read_back(fmt, tmp_path / entry["file"], model)
        rate = clip.fps if FORMATS[fmt].keeps_rate else FPS
        frames = len(back["qpos"])  # every output time k / rate within the clip's span, no more
        span = (len(clip.joints) - 1) / clip.fps
        assert (frames - 1) / rate <= span + 1e-9 < frames / rate
        assert frames == entry["frames"] and back.get("fps", rate) == rate  # the rate asked for
        expected = model.states(clip, rate)
        assert np.abs(back["qpos"] - expected["qpos"]).max() < 1e-6
        # independently of the writer's resampling: where an output frame falls on a solver frame,
        # the file holds the solver's root pose and joint angles, matched by joint name
        step = int(round(rate / np.gcd(int(rate), int(clip.fps))))
        on = np.arange(0, frames, step)
        solver = on * int(round(clip.fps)) // int(round(rate))
        by_name = [list(clips["g1_29dof joint names"]).index(n) for n in model.joint_names]
        assert len(on) >= 3 and np.abs(back["qpos"][on, :3] - clip.root_pos[solver]).max() < 1e-6
        assert np.abs(np.abs(np.sum(back["qpos"][on, 3:7] * clip.root_quat[solver], -1)) - 1.0).max() < 1e-6
        assert np.abs(back["qpos"][on, 7:] - clip.joints[solver][:, by_name]).max() < 1e-6
        pos, quat = body_poses(model.model, model.data, back["qpos"], model.bodies)  # FK from the file's motion
        assert np.abs(pos - expected["body_pos"]).max() < 1e-6
        if "body_pos" in back:  # the stored bodies: the model's order, the format's quaternion order
            assert np.abs(back["body_pos"] - pos).max() < 1e-6
            assert np.abs(np.abs(np.sum(back["body_quat"] * quat, axis=-1)) - 1.0).max() < 1e-6
            swapped = back["body_quat"][..., [1, 2, 3, 0]]  # read in the other order, it would not match
            assert np.abs(np.abs(np.sum(swapped * quat, axis=-1)) - 1.0).max() > 1e-2
        if "lin_vel" in back:  # velocities consistent with the positions (central differences)
            assert np.allclose(back["lin_vel"][1:-1], (pos[2:] - pos[:-2]) * rate / 2, atol=1e-4)
            joint_pos = back["qpos"][:, 7:]
            assert np.allclose(back["joint_vel"][1:-1], (joint_pos[2:] - joint_pos[:-2]) * rate / 2, atol=1e-4)
            # angular velocity (world frame), by scipy: the rotation from frame t-1 to t+1 over two steps
            rot = Rotation.from_quat(quat.reshape(-1, 4)[:, [1, 2, 3, 0]]).as_matrix().reshape(quat.shape[:2] + (3, 3))
            turn = np.einsum("tbij,tbkj->tbik", rot[2:], rot[:-2]).reshape(-1, 3, 3)
            omega = Rotation.from_matrix(turn).as_rotvec().reshape(pos[1:-1].shape) * rate / 2
            assert np.allclose(back["ang_vel"][1:-1], omega, atol=1e-3)
        if "local" in back:
            root = np.einsum("tji,tbj->tbi", _rotations(back["qpos"]), pos - back["qpos"][:, None, :3])
            assert np.abs(back["local"] - root).max() < 1e-6
        if "contacts" in back:
            feet = [model.body_names.index(n) for n in ("left_ankle_roll_link", "right_ankle_roll_link")]
            assert back["contacts"][:, feet].any() and not np.delete(back["contacts"], feet, axis=1).any()


def _rotations(qpos):
    from pipeline.rotations import quat_to_matrix

    return quat_to_matrix(qpos[:, 3:7])


def test_formats_written_together_equal_each_written_alone(setup, tmp_path, monkeypatch):
    """Written in one pass, in the stage's order of formats, each clip's reference states are
    computed once at the export rate and shared by the formats, and every format's files are
    those it writes alone: no writer changes what the next one reads."""
    import pipeline.export.trainers as trainers

    cfg, clips = setup
    model = export_model(cfg, "g1_29dof")
    order = list(cfg.export.formats)
    assert sorted(order) == sorted(FORMATS)
    rates, original = [], trainers.reference_states
    counted = lambda *args: rates.append(args[6]) or original(*args)  # noqa: E731
    with monkeypatch.context() as patch:
        patch.setattr(trainers, "reference_states", counted, raising=True)
        manifests, _ = export_clips(clips["g1_29dof"], model, {fmt: tmp_path / "together" / fmt for fmt in order}, FPS)
    assert rates == [FPS] * len(clips["g1_29dof"])  # once per clip, at the export rate only
    for fmt in order:
        alone = tmp_path / "alone" / fmt
        assert export_clips(clips["g1_29dof"], export_model(cfg, "g1_29dof"), {fmt: alone}, FPS)[0][fmt] == manifests[fmt]
        together = tmp_path / "together" / fmt
        files = sorted(p.name for p in together.iterdir())
        assert files == sorted(p.name for p in alone.iterdir()) and len(files) > len(clips["g1_29dof"])
        for name in files:
            assert (together / name).read_bytes() == (alone / name).read_bytes(), (fmt, name)


def test_the_23_dof_g1_exports_in_the_29_dof_layout(setup, tmp_path):
    """--as-robot: the 23-DoF G1's motion in the 29-DoF model, wrists held straight by name; the
    legs land where the 23-DoF model puts them."""
    cfg, clips = setup
    g1, g29 = export_model(cfg, "g1"), export_model(cfg, "g1_29dof")
    clip = clips["g1"][0]
    joints, dropped = convert_layout(clip.joints, g1.joint_names, g29.joint_names)
    assert dropped == ()
    padded = MotionClip(clip.clip_id, clip.fps, clip.root_pos, clip.root_quat, joints, clip.contacts, {})
    manifest = export_clips([padded], g29, {"mjlab": tmp_path}, FPS)[0]["mjlab"]
    back = read_back("mjlab", tmp_path / manifest["clips"][0]["file"], g29)
    wrists = [i for i, n in enumerate(g29.joint_names) if "wrist" in n]
    assert len(wrists) == 6 and np.all(back["qpos"][:, 7 + np.array(wrists)] == 0.0)
    theirs = g1.states(clip, FPS)
    legs = [n for n in g29.body_names if any(k in n for k in ("hip", "knee", "ankle"))]
    ours = back["body_pos"][:, [g29.body_names.index(n) for n in legs]]
    assert np.abs(ours - theirs["body_pos"][:, [g1.body_names.index(n) for n in legs]]).max() < 1e-6


def test_a_clip_that_cannot_be_written_is_listed_and_the_rest_are_written(setup, tmp_path):
    cfg, clips = setup
    model = export_model(cfg, "g1_29dof")
    good, bad = clips["g1_29dof"][0], clips["g1"][1]  # the 23-DoF motion given to the 29-DoF model
    nan = MotionClip("nan", good.fps, good.root_pos.copy(), good.root_quat, good.joints, good.contacts, {})
    nan.root_pos[3, 2] = np.nan
    manifest = export_clips([bad, good, nan], model, {"mjlab": tmp_path}, FPS)[0]["mjlab"]
    assert [e["clip_id"] for e in manifest["clips"]] == [good.clip_id]
    assert [f["clip_id"] for f in manifest["failed"]] == [bad.clip_id, "nan"]
    assert "23 joints for a model of 29" in manifest["failed"][0]["error"] and "non-finite" in manifest["failed"][1]["error"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["manifest.json", manifest["clips"][0]["file"]])


def test_the_manifest_counts_the_frames_written(setup, tmp_path):
    """32 frames at 30 Hz span 1.033 s: 52 frames at 50 Hz (0 to 1.02 s), which rounding the
    frame ratio (51.67 -> 52, plus one) would miscount."""
    cfg, clips = setup
    model = export_model(cfg, "g1_29dof")
    long = clips["g1_29dof"][0]
    short = MotionClip("short", long.fps, long.root_pos[:32], long.root_quat[:32], long.joints[:32],
                       long.contacts[:32], {})
    manifest = export_clips([short], model, {"mjlab": tmp_path}, FPS)[0]["mjlab"]
    back = read_back("mjlab", tmp_path / manifest["clips"][0]["file"], model)
    assert len(back["qpos"]) == manifest["clips"][0]["frames"] == 52
