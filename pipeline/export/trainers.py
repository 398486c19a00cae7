"""The retargeted dataset in the files motion-tracking trainers read, one writer per format.

Every writer takes a :class:`MotionClip` (one retargeted chunk: root position, root quaternion
wxyz, joint angles in the model's joint order, at the dataset rate) and the robot's
:class:`ExportModel`, computes what its format needs by MuJoCo's kinematics on that model at the
asked rate (:func:`pipeline.simulation.kinematics.reference_states`: positions and rotations
resampled linearly / by nlerp, velocities by central differences, world frame, Z-up, metres), and
writes one file per clip. :func:`write_manifest` names the robot model, joint order, body order,
rate and conventions of a folder of clips, so nothing depends on an order a user has to guess.

==============  =========================================================================
format          file per clip (conventions checked against each trainer's own loader)
==============  =========================================================================
``mjlab``       ``.npz``: ``fps`` [rate], float32 ``joint_pos``/``joint_vel`` (T, n: the MJCF's
                hinge order), ``body_pos_w``/``body_quat_w`` (wxyz)/``body_lin_vel_w``/
                ``body_ang_vel_w`` (T, B, ...: every body but the world, MuJoCo's depth-first
                order; velocities in the world frame at the body origins). mjlab plays one frame
                per 50 Hz control step and does not resample: export at 50 Hz.
``holosoma``    ``.npz``: the mjlab body arrays over **all** ``nbody`` bodies (the world first),
                ``joint_pos`` (T, 7 + n: MuJoCo's full qpos, root quaternion wxyz),
                ``joint_vel`` (T, 6 + n: full qvel), ``joint_names`` (n), ``body_names``
                (nbody, with ``world``) as unicode arrays, ``fps`` [rate]; matched by name.
``beyondmimic`` ``.csv``, no header: per frame ``x, y, z, qx, qy, qz, qw`` (root, world, xyzw),
                then the n joint angles (rad, the MJCF order): the input of BeyondMimic's and
                mjlab's ``csv_to_npz.py`` (``--input_fps`` = the export rate).
``protomotions`` ``.motion`` (``torch.save`` of a dict): ``fps``, float32 tensors ``dof_pos``,
                ``dof_vel`` (T, n), ``rigid_body_pos``, ``rigid_body_rot`` (xyzw),
                ``rigid_body_vel``, ``rigid_body_ang_vel`` (T, B, ...: bodies as for mjlab,
                world frame), ``rigid_body_contacts`` (T, B) bool (a foot body touches while
                either of its regions is planted); plus ``motions.yaml`` (``motions: - file,
                weight``) beside the clips.
``gmr``         ``.pkl`` (write only: the pipeline never unpickles input): ``fps``, ``root_pos``
                (T, 3), ``root_rot`` (T, 4, xyzw), ``dof_pos`` (T, n), ``local_body_pos``
                (T, B, 3: every body relative to the root, in the root frame) and
                ``link_body_list`` (B names).
``phuma``       ``.npy`` holding a pickled dict, PHUMA's release layout, at the dataset rate:
                float32 ``root_trans`` (T, 3), ``root_ori`` (T, 4, xyzw), ``dof_pos`` (T, n),
                ``fps``; read with ``np.load(path, allow_pickle=True).item()``.
==============  =========================================================================
"""

from __future__ import annotations

import io
import json
import pickle
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from pipeline.io.parquet import atomic_write_bytes, write_json
from pipeline.rotations import quat_to_matrix, wxyz_to_xyzw
from pipeline.signal import output_times
from pipeline.simulation.kinematics import all_bodies, reference_states, resampled_qpos
from pipeline.skeleton import FOOT_REGIONS


@dataclass(frozen=True)
class MotionClip:
    """One retargeted chunk: root position (T, 3, world, Z-up, m), root quaternion (T, 4,
    wxyz), joint angles (T, n, rad, the model's joint order) and the human's planted labels
    (T, 4) at ``fps``; ``clip_id`` names it, ``meta`` is copied into the manifest."""

    clip_id: str
    fps: float
    root_pos: np.ndarray
    root_quat: np.ndarray
    joints: np.ndarray
    contacts: np.ndarray
    meta: dict


class ExportModel:
    """The robot's MuJoCo model (from its MJCF), its joint and body orders, and the foot body
    of each contact region (the body carrying the region's sole point)."""

    def __init__(self, name: str, mjcf: str | Path, foot_links: dict[str, str]) -> None:
        import mujoco

        self.name, self.mjcf = name, str(mjcf)
        self.model = mujoco.MjModel.from_xml_path(self.mjcf)
        self.data = mujoco.MjData(self.model)
        self.joint_names = tuple(self.model.joint(j).name for j in range(self.model.njnt)
                                 if self.model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE)
        self.bodies = all_bodies(self.model)
        self.body_names = tuple(self.model.body(b).name for b in self.bodies)
        self.region_body = [self.body_names.index(foot_links[r]) for r in FOOT_REGIONS]
        self._clip: MotionClip | None = None
        self._states: dict[float, dict[str, np.ndarray]] = {}

    def check(self, clip: MotionClip) -> None:
        """Raise ``ValueError`` naming the clip when its joints are not this model's count."""
        if clip.joints.shape[1] != len(self.joint_names):
            raise ValueError(f"clip {clip.clip_id}: {clip.joints.shape[1]} joints for a model of "
                             f"{len(self.joint_names)} ({self.mjcf})")

    def states(self, clip: MotionClip, fps: float) -> dict[str, np.ndarray]:
        """``clip``'s reference states at ``fps`` (:func:`~pipeline.simulation.kinematics.reference_states`).
        The last clip's are kept per rate (the clip object is the key: a clip whose arrays are
        changed in place is not seen as new), so the formats written for one clip share them;
        the shared arrays are read-only."""
        self.check(clip)
        if clip is not self._clip:
            self._clip, self._states = clip, {}
        if fps not in self._states:
            states = reference_states(self.model, self.data, clip.root_pos, clip.root_quat, clip.joints,
                                      clip.fps, fps, self.bodies)
            for array in states.values():
                array.setflags(write=False)
            self._states[fps] = states
        return self._states[fps]


def _resampled_contacts(contacts: np.ndarray, fps_in: float, frames: int, fps_out: float) -> np.ndarray:
    """Labels at the output rate: each output frame takes the nearest input frame's."""
    index = np.clip(np.round(np.arange(frames) * fps_in / fps_out).astype(int), 0, len(contacts) - 1)
    return np.asarray(contacts, bool)[index]


def _rate(fps: float) -> int | float:
    """A rate as the trainers store it: an int when it is whole (50, not 50.0)."""
    return int(fps) if float(fps).is_integer() else float(fps)


def _npz(arrays: dict[str, np.ndarray]) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def mjlab_arrays(states: dict[str, np.ndarray], fps: float) -> dict[str, np.ndarray]:
    f32 = np.float32
    return {"fps": np.array([fps]), "joint_pos": states["qpos"][:, 7:].astype(f32),
            "joint_vel": states["qvel"][:, 6:].astype(f32), "body_pos_w": states["body_pos"].astype(f32),
            "body_quat_w": states["body_quat"].astype(f32), "body_lin_vel_w": states["body_lin_vel"].astype(f32),
            "body_ang_vel_w": states["body_ang_vel"].astype(f32)}


def write_mjlab(clip: MotionClip, model: ExportModel, fps: float, path: Path) -> Path:
    atomic_write_bytes(path, _npz(mjlab_arrays(model.states(clip, fps), fps)))
    return path


def write_holosoma(clip: MotionClip, model: ExportModel, fps: float, path: Path) -> Path:
    states = model.states(clip, fps)
    arrays = mjlab_arrays(states, fps)
    world = np.zeros((len(states["qpos"]), 1, 3))  # holosoma's body axis starts with the world body
    identity = np.tile([1.0, 0.0, 0.0, 0.0], (len(states["qpos"]), 1, 1))
    for key, first in (("body_pos_w", world), ("body_quat_w", identity), ("body_lin_vel_w", world),
                       ("body_ang_vel_w", world)):
        arrays[key] = np.concatenate([first.astype(np.float32), arrays[key]], axis=1)
    arrays.update(joint_pos=states["qpos"].astype(np.float32), joint_vel=states["qvel"].astype(np.float32),
                  joint_names=np.array(model.joint_names), body_names=np.array(("world",) + model.body_names))
    atomic_write_bytes(path, _npz(arrays))
    return path


def beyondmimic_rows(states: dict[str, np.ndarray]) -> np.ndarray:
    """(T, 7 + n): root position, root quaternion xyzw, joint angles."""
    qpos = states["qpos"]
    return np.concatenate([qpos[:, :3], wxyz_to_xyzw(qpos[:, 3:7]), qpos[:, 7:]], axis=1)


def write_beyondmimic(clip: MotionClip, model: ExportModel, fps: float, path: Path) -> Path:
    rows = beyondmimic_rows(model.states(clip, fps))
    text = "\n".join(",".join(f"{v:.9g}" for v in row) for row in rows) + "\n"
    atomic_write_bytes(path, text.encode())
    return path


def body_contacts(clip: MotionClip, model: ExportModel, frames: int, fps: float) -> np.ndarray:
    """(T, B) bool: a foot body touches while either of its regions is planted."""
    labels = _resampled_contacts(clip.contacts, clip.fps, frames, fps)
    out = np.zeros((frames, len(model.body_names)), dtype=bool)
    for region, body in enumerate(model.region_body):
        out[:, body] |= labels[:, region]
    return out


def write_protomotions(clip: MotionClip, model: ExportModel, fps: float, path: Path) -> Path:
    import torch

    states = model.states(clip, fps)
    t = lambda a: torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))  # noqa: E731
    record = {
        "fps": _rate(fps),
        "dof_pos": t(states["qpos"][:, 7:]), "dof_vel": t(states["qvel"][:, 6:]),
        "rigid_body_pos": t(states["body_pos"]), "rigid_body_rot": t(wxyz_to_xyzw(states["body_quat"])),
        "rigid_body_vel": t(states["body_lin_vel"]), "rigid_body_ang_vel": t(states["body_ang_vel"]),
        "rigid_body_contacts": torch.from_numpy(body_contacts(clip, model, len(states["qpos"]), fps)),
    }
    buffer = io.BytesIO()
    torch.save(record, buffer)
    atomic_write_bytes(path, buffer.getvalue())
    return path


def local_body_positions(states: dict[str, np.ndarray]) -> np.ndarray:
    """(T, B, 3): every body relative to the root origin, in the root frame."""
    root_rot = quat_to_matrix(states["qpos"][:, 3:7])
    offsets = states["body_pos"] - states["qpos"][:, None, :3]
    return np.einsum("tji,tbj->tbi", root_rot, offsets)


def write_gmr(clip: MotionClip, model: ExportModel, fps: float, path: Path) -> Path:
    states = model.states(clip, fps)
    record = {"fps": _rate(fps), "root_pos": states["qpos"][:, :3].copy(),
              "root_rot": wxyz_to_xyzw(states["qpos"][:, 3:7]), "dof_pos": states["qpos"][:, 7:].copy(),
              "local_body_pos": local_body_positions(states).astype(np.float32),
              "link_body_list": list(model.body_names)}
    atomic_write_bytes(path, pickle.dumps(record, protocol=4))
    return path


def write_phuma(clip: MotionClip, model: ExportModel, fps: float, path: Path) -> Path:
    """PHUMA's layout at the dataset rate (``fps`` is not used: the release keeps the rate)."""
    model.check(clip)
    qpos = resampled_qpos(clip.root_pos, clip.root_quat, clip.joints, clip.fps, clip.fps)
    record = {"root_trans": qpos[:, :3].astype(np.float32), "root_ori": wxyz_to_xyzw(qpos[:, 3:7]).astype(np.float32),
              "dof_pos": qpos[:, 7:].astype(np.float32), "fps": float(clip.fps)}
    buffer = io.BytesIO()
    np.save(buffer, np.array(record, dtype=object), allow_pickle=True)
    atomic_write_bytes(path, buffer.getvalue())
    return path


@dataclass(frozen=True)
class Format:
    suffix: str
    writer: Callable[[MotionClip, ExportModel, float, Path], Path]
    quaternions: str
    keeps_rate: bool = False  # writes the dataset rate whatever is asked


FORMATS: dict[str, Format] = {
    "mjlab": Format(".npz", write_mjlab, "wxyz"),
    "holosoma": Format(".npz", write_holosoma, "wxyz"),
    "beyondmimic": Format(".csv", write_beyondmimic, "xyzw"),
    "protomotions": Format(".motion", write_protomotions, "xyzw"),
    "gmr": Format(".pkl", write_gmr, "xyzw"),
    "phuma": Format(".npy", write_phuma, "xyzw", keeps_rate=True),
}


def file_name(clip: MotionClip, fmt: str) -> str:
    return clip.clip_id.replace("/", "__") + FORMATS[fmt].suffix


def export_clips(clips: list[MotionClip], model: ExportModel, formats: Mapping[str, str | Path],
                 fps: float) -> tuple[dict[str, dict], dict[str, float]]:
    """Every clip written in each format of ``formats`` (format: its folder), with each folder's
    manifest (and ProtoMotions' clip list). The clips are taken one at a time and written in
    every format, so each clip's reference states are computed once per rate. A clip that
    cannot be written (a joint count that is not the model's, non-finite values) is listed
    under ``failed`` with the reason; the others are written. Returns the manifests by format
    and the seconds spent: each format's writer alone, and the reference states at ``fps``
    apart (``reference_states``, shared by every format but those kept at the dataset rate)."""
    specs = {fmt: FORMATS[fmt] for fmt in formats}
    needs_states = not all(spec.keeps_rate for spec in specs.values())
    entries: dict[str, list[dict]] = {fmt: [] for fmt in formats}
    failed: dict[str, list[dict]] = {fmt: [] for fmt in formats}
    seconds = dict.fromkeys([*formats, "reference_states"], 0.0)
    for clip in clips:
        try:
            if not all(np.isfinite(a).all() for a in (clip.root_pos, clip.root_quat, clip.joints)):
                raise ValueError(f"clip {clip.clip_id}: non-finite root pose or joint angles")
            if needs_states:
                start = time.perf_counter()
                model.states(clip, fps)
                seconds["reference_states"] += time.perf_counter() - start
        except ValueError as error:
            for fmt in formats:
                failed[fmt].append({"clip_id": clip.clip_id, "error": str(error)})
            continue
        for fmt, spec in specs.items():
            start = time.perf_counter()
            try:
                path = spec.writer(clip, model, fps, Path(formats[fmt]) / file_name(clip, fmt))
            except ValueError as error:
                failed[fmt].append({"clip_id": clip.clip_id, "error": str(error)})
                continue
            finally:
                seconds[fmt] += time.perf_counter() - start
            rate = clip.fps if spec.keeps_rate else fps
            entries[fmt].append({"file": path.name, "clip_id": clip.clip_id, "fps": rate,
                                 "frames": len(output_times(len(clip.joints), clip.fps, rate)), **clip.meta})
    manifests = {fmt: write_manifest(model, fmt, fps, Path(formats[fmt]), entries[fmt], failed[fmt])
                 for fmt in formats}
    return manifests, seconds


def write_manifest(model: ExportModel, fmt: str, fps: float, out_dir: Path, entries: list[dict],
                   failed: list[dict]) -> dict:
    """``manifest.json`` of a folder of clips in ``fmt`` (and ProtoMotions' ``motions.yaml``):
    the robot model, joint and body order, rate, quaternion order, the clips written and those
    that failed; returns the manifest."""
    spec = FORMATS[fmt]
    if fmt == "protomotions":
        lines = ["motions:"] + [f"  - file: {json.dumps(e['file'])}\n    weight: 1.0" for e in entries]
        atomic_write_bytes(out_dir / "motions.yaml", ("\n".join(lines) + "\n").encode())
    manifest = {
        "format": fmt, "robot": model.name, "model": model.mjcf, "fps": None if spec.keeps_rate else fps,
        "quaternion_order": spec.quaternions, "frame": "world, Z-up, metres; velocities world frame, central differences",
        "joint_names": list(model.joint_names),
        "body_names": (["world"] if fmt == "holosoma" else []) + list(model.body_names),
        "clips": entries,
        "failed": failed,
    }
    write_json(out_dir / "manifest.json", manifest)
    return manifest
