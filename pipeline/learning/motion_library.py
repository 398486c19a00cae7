"""The motion library: reference motions of one robot at the control rate, for learning.

Built from the retargeted dataset (one row per chunk; each chunk is a motion clip): root pose
and joint angles resampled from the dataset rate to the control rate (positions linearly,
rotations by nlerp), then body positions and orientations from MuJoCo's kinematics on the same
model, and velocities by central differences. All world quantities are Z-up metres; quaternions
wxyz; MuJoCo ``qvel`` convention (root linear velocity in the world frame, root angular velocity
in the root frame). Clips are concatenated frame-wise; ``starts[c]``/``lengths[c]`` index them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from pipeline.rotations import quat_to_matrix
from pipeline.simulation.kinematics import reference_states, tracked_bodies

_PER_FRAME = ("qpos", "qvel", "body_pos", "body_quat", "body_lin_vel", "body_ang_vel")


@dataclass(frozen=True)
class MotionLibrary:
    fps: float
    body_names: tuple[str, ...]
    test_sources: tuple[str, ...]  # the sources whose clips are all ``test_source`` (empty or not)
    chunk_ids: np.ndarray  # (C,) str
    clip_ids: np.ndarray
    sources: np.ndarray
    splits: np.ndarray  # "train" | "held_out" | "test_source" (see build_library)
    categories: np.ndarray
    starts: np.ndarray  # (C,) int
    lengths: np.ndarray
    qpos: np.ndarray  # (F, nq)
    qvel: np.ndarray  # (F, nv)
    body_pos: np.ndarray  # (F, B, 3)
    body_quat: np.ndarray  # (F, B, 4)
    body_lin_vel: np.ndarray  # (F, B, 3)
    body_ang_vel: np.ndarray  # (F, B, 3) world frame

    @property
    def num_clips(self) -> int:
        return len(self.starts)

    def select(self, mask: np.ndarray) -> MotionLibrary:
        """The clips where ``mask`` (C,) is true."""
        idx = np.flatnonzero(mask)
        frames = np.concatenate([np.arange(s, s + n) for s, n in zip(self.starts[idx], self.lengths[idx])]) \
            if len(idx) else np.zeros(0, int)
        lengths = self.lengths[idx]
        per_frame = {k: getattr(self, k)[frames] for k in _PER_FRAME}
        return replace(self, chunk_ids=self.chunk_ids[idx], clip_ids=self.clip_ids[idx],
                       sources=self.sources[idx], splits=self.splits[idx], categories=self.categories[idx],
                       starts=np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(int) if len(idx) else lengths,
                       lengths=lengths, **per_frame)

    def save(self, path: str | Path) -> None:
        import io

        from pipeline.io.parquet import atomic_write_bytes

        buffer = io.BytesIO()
        np.savez(buffer, fps=self.fps, body_names=np.array(self.body_names),
                 test_sources=np.array(self.test_sources, dtype=str), **{
            k: getattr(self, k) for k in ("chunk_ids", "clip_ids", "sources", "splits", "categories",
                                           "starts", "lengths", *_PER_FRAME)})
        atomic_write_bytes(path, buffer.getvalue())

    @staticmethod
    def load(path: str | Path) -> MotionLibrary:
        with np.load(path, allow_pickle=False) as data:
            missing = {f.name for f in fields(MotionLibrary)} - set(data.files)
            if missing:
                raise ValueError(f"{path}: a motion library without {sorted(missing)} (written by an older "
                                 "version): rebuild it (dvc repro motion_library@<robot>)")
            tuples = ("body_names", "test_sources")
            return MotionLibrary(fps=float(data["fps"]), **{k: tuple(data[k].tolist()) for k in tuples},
                                 **{k: data[k] for k in data.files if k not in ("fps", *tuples)})


def foot_bodies(body_names) -> list[int]:
    """Indices of the feet among ``body_names``: the bodies named ``*ankle_roll*`` (Unitree's
    last foot link), else ``*foot*``/``*ankle*``."""
    for pattern in ("ankle_roll", "foot", "ankle"):
        found = [i for i, n in enumerate(body_names) if pattern in n]
        if found:
            return found
    raise ValueError(f"no foot bodies among {list(body_names)}")


def clip_features(qpos: np.ndarray, feet_z: np.ndarray, fps: float) -> dict[str, float]:
    """The category features (:func:`~pipeline.learning.split.motion_features`) of one clip from
    its reference ``qpos`` (T, nq) and foot heights (T, F)."""
    from pipeline.learning.split import motion_features

    return motion_features(qpos[:, :3], quat_to_matrix(qpos[:, 3:7]), feet_z, fps)


def clip_table(lib: MotionLibrary):
    """One row per clip: chunk/clip ids, source, split, category, frames, seconds and the
    category features (a pandas DataFrame; ``pipeline.io.schema.MOTION_CLIPS``)."""
    import pandas as pd

    feet = foot_bodies(lib.body_names)
    rows = []
    for c in range(lib.num_clips):
        frames = slice(lib.starts[c], lib.starts[c] + lib.lengths[c])
        rows.append({"chunk_id": str(lib.chunk_ids[c]), "clip_id": str(lib.clip_ids[c]),
                     "clip_source": str(lib.sources[c]), "split": str(lib.splits[c]),
                     "category": str(lib.categories[c]), "frames": int(lib.lengths[c]),
                     "seconds": float((lib.lengths[c] - 1) / lib.fps),
                     **clip_features(lib.qpos[frames], lib.body_pos[frames][:, feet, 2], lib.fps)})
    return pd.DataFrame(rows)


def build_library(mjcf: str | Path, rows, fps: float, test_fraction: float, thresholds,
                  test_sources: tuple[str, ...] = ()) -> MotionLibrary:
    """A library from robot-motion rows (a pandas DataFrame with the ``robot_motion`` columns and
    the ``source`` partition column) for the robot in ``mjcf``. Splits: every clip of a source in
    ``test_sources`` is ``test_source`` (never trained on: the paper's unseen-video role);
    otherwise ``held_out`` for the ``test_fraction`` chosen by :func:`~pipeline.learning.split.is_test_clip`,
    else ``train``."""
    import mujoco

    from pipeline.learning.split import categorize, is_test_clip

    model = mujoco.MjModel.from_xml_path(str(mjcf))
    data = mujoco.MjData(model)
    bodies = tracked_bodies(model)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in _PER_FRAME}
    meta = {k: [] for k in ("chunk_ids", "clip_ids", "sources", "splits", "categories", "lengths")}
    foot = foot_bodies([model.body(b).name for b in bodies])
    for _, row in rows.iterrows():
        ref = reference_states(model, data, np.stack(row["root_pos"]), np.stack(row["root_quat"]),
                             np.stack(row["joint_pos"]), float(row["fps"]), fps, bodies)
        for k in _PER_FRAME:
            parts[k].append(ref[k])
        features = clip_features(ref["qpos"], ref["body_pos"][:, foot, 2], fps)
        meta["chunk_ids"].append(row["chunk_id"])
        meta["clip_ids"].append(row["clip_id"])
        meta["sources"].append(str(row["source"]))
        source = str(row["source"])
        meta["splits"].append("test_source" if source in test_sources else
                              "held_out" if is_test_clip(source, row["clip_id"], test_fraction) else "train")
        meta["categories"].append(categorize(features, thresholds))
        meta["lengths"].append(len(ref["qpos"]))
    lengths = np.array(meta.pop("lengths"), dtype=int)
    return MotionLibrary(
        fps=fps, body_names=tuple(model.body(b).name for b in bodies), test_sources=tuple(sorted(test_sources)),
        **{k: np.array(v, dtype=str) for k, v in meta.items()},
        starts=np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(int), lengths=lengths,
        **{k: np.concatenate(v) for k, v in parts.items()},
    )


def standing_library(robot, seconds: float, fps: float, thresholds) -> MotionLibrary:
    """A one-clip library of ``robot`` (a :class:`~pipeline.robots.config.RobotConfig`) standing
    still in its default pose at its default root height for ``seconds``: a reference with a
    known answer, for checks of the simulation and warm-ups."""
    import mujoco
    import pandas as pd

    model = mujoco.MjModel.from_xml_path(str(robot.mjcf))
    names = [model.joint(j).name for j in range(1, model.njnt)]
    frames = int(round(seconds * 30.0)) + 1
    rows = pd.DataFrame([{
        "chunk_id": "stand/0", "clip_id": "stand", "source": "hand_made", "fps": 30.0,
        "root_pos": np.tile([0.0, 0.0, robot.default_root_height], (frames, 1)),
        "root_quat": np.tile([1.0, 0.0, 0.0, 0.0], (frames, 1)),
        "joint_pos": np.tile([robot.default_pose.get(n, 0.0) for n in names], (frames, 1))}])
    return build_library(robot.mjcf, rows, fps, 0.0, thresholds)
