"""MCAP files for Foxglove: any clip (human source, curated chunk, robot motion, policy rollout).

Messages are JSON with JSON-Schema schemas (``message_encoding="json"``), which Foxglove decodes
without generated code. Topics (every frame, log and publish time = ``start_ns + round(i * 1e9 /
fps)`` nanoseconds, ``start_ns`` 0 by default):

* ``/tf`` (``foxglove.FrameTransforms``): for a robot, every body's pose in ``world`` (Z-up,
  metres; Foxglove's quaternion fields are ``x, y, z, w``, converted from our wxyz);
* ``/joint_states`` (``phuma.JointState``, like ROS ``sensor_msgs/JointState``): joint names and
  angles (rad) of a robot;
* ``/skeleton`` (``foxglove.SceneUpdate``): the 22 SMPL joints of a human as spheres and its bones
  as a line list, in ``world``;
* ``/contacts`` (``phuma.FootContacts``): the four foot regions (left/right heel/toe) and whether
  each is in contact;
* ``/ground`` (``foxglove.SceneUpdate``, first frame only): a thin square plate at z = 0.

:func:`write_mcap` is the only writer; :func:`read_mcap` reads a file back into plain dicts.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from pipeline.io.parquet import atomic_write_bytes
from pipeline.skeleton import FOOT_REGIONS, SMPL_PARENTS

REGIONS = FOOT_REGIONS

_VEC3 = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_QUAT = {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}
_TIME = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}
_COLOR = {"type": "object", "properties": {k: {"type": "number"} for k in "rgba"}}
_POSE = {"type": "object", "properties": {"position": _VEC3, "orientation": _QUAT}}

SCHEMAS = {
    "foxglove.FrameTransforms": {"type": "object", "properties": {"transforms": {"type": "array", "items": {
        "type": "object", "properties": {"timestamp": _TIME, "parent_frame_id": {"type": "string"},
                                         "child_frame_id": {"type": "string"}, "translation": _VEC3,
                                         "rotation": _QUAT}}}}},
    "foxglove.SceneUpdate": {"type": "object", "properties": {
        "deletions": {"type": "array"},
        "entities": {"type": "array", "items": {"type": "object", "properties": {
            "timestamp": _TIME, "frame_id": {"type": "string"}, "id": {"type": "string"},
            "lifetime": _TIME, "frame_locked": {"type": "boolean"},
            "spheres": {"type": "array", "items": {"type": "object", "properties": {
                "pose": _POSE, "size": _VEC3, "color": _COLOR}}},
            "cubes": {"type": "array", "items": {"type": "object", "properties": {
                "pose": _POSE, "size": _VEC3, "color": _COLOR}}},
            "lines": {"type": "array", "items": {"type": "object", "properties": {
                "type": {"type": "integer"}, "pose": _POSE, "thickness": {"type": "number"},
                "scale_invariant": {"type": "boolean"}, "points": {"type": "array", "items": _VEC3},
                "color": _COLOR}}}}}}}},
    "phuma.JointState": {"type": "object", "properties": {
        "timestamp": _TIME, "name": {"type": "array", "items": {"type": "string"}},
        "position": {"type": "array", "items": {"type": "number"}}}},
    "phuma.FootContacts": {"type": "object", "properties": {
        "timestamp": _TIME, "region": {"type": "array", "items": {"type": "string"}},
        "contact": {"type": "array", "items": {"type": "boolean"}}}},
}
TOPICS = {"/tf": "foxglove.FrameTransforms", "/joint_states": "phuma.JointState",
          "/skeleton": "foxglove.SceneUpdate", "/contacts": "phuma.FootContacts",
          "/ground": "foxglove.SceneUpdate"}
LINE_LIST = 2  # foxglove.LineType


@dataclass(frozen=True)
class Clip:
    """What one MCAP file shows; every per-frame array has ``T`` rows at ``fps``. World frame
    Z-up, metres, radians, quaternions wxyz. Any of the optional parts may be absent."""

    clip_id: str
    fps: float
    body_names: Sequence[str] = ()
    body_pos: np.ndarray | None = None  # (T, B, 3) robot bodies
    body_quat: np.ndarray | None = None  # (T, B, 4) wxyz
    joint_names: Sequence[str] = ()
    joint_pos: np.ndarray | None = None  # (T, n) rad
    skeleton: np.ndarray | None = None  # (T, 22, 3) SMPL joints of a human
    contacts: np.ndarray | None = None  # (T, 4) bool, REGIONS order

    @property
    def num_frames(self) -> int:
        for a in (self.body_pos, self.joint_pos, self.skeleton, self.contacts):
            if a is not None:
                return len(a)
        return 0


def timestamp_ns(frame: int, fps: float, start_ns: int = 0) -> int:
    """Nanosecond time of ``frame`` at ``fps`` (rounded to the nearest nanosecond)."""
    return start_ns + int(round(frame * 1e9 / fps))


def _time(ns: int) -> dict[str, int]:
    return {"sec": ns // 10**9, "nsec": ns % 10**9}


def _vec(p) -> dict[str, float]:
    return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])}


def _quat_wxyz(q) -> dict[str, float]:
    return {"x": float(q[1]), "y": float(q[2]), "z": float(q[3]), "w": float(q[0])}


_IDENTITY = {"position": _vec((0, 0, 0)), "orientation": _quat_wxyz((1, 0, 0, 0))}


def _messages(clip: Clip, start_ns: int):
    """(topic, time ns, message dict) in time order."""
    bones = [(j, p) for j, p in enumerate(SMPL_PARENTS) if p >= 0]
    ground = {"deletions": [], "entities": [{
        "timestamp": _time(start_ns), "frame_id": "world", "id": "ground", "lifetime": _time(0),
        "frame_locked": False, "spheres": [], "lines": [],
        "cubes": [{"pose": {"position": _vec((0, 0, -0.0005)), "orientation": _IDENTITY["orientation"]},
                   "size": _vec((10.0, 10.0, 0.001)), "color": {"r": 0.5, "g": 0.5, "b": 0.5, "a": 0.5}}]}]}
    yield "/ground", start_ns, ground
    for i in range(clip.num_frames):
        t = timestamp_ns(i, clip.fps, start_ns)
        stamp = _time(t)
        if clip.body_pos is not None:
            yield "/tf", t, {"transforms": [
                {"timestamp": stamp, "parent_frame_id": "world", "child_frame_id": name,
                 "translation": _vec(clip.body_pos[i, b]), "rotation": _quat_wxyz(clip.body_quat[i, b])}
                for b, name in enumerate(clip.body_names)]}
        if clip.joint_pos is not None:
            yield "/joint_states", t, {"timestamp": stamp, "name": list(clip.joint_names),
                                       "position": [float(v) for v in clip.joint_pos[i]]}
        if clip.skeleton is not None:
            joints = clip.skeleton[i]
            yield "/skeleton", t, {"deletions": [], "entities": [{
                "timestamp": stamp, "frame_id": "world", "id": "human", "lifetime": _time(0),
                "frame_locked": False, "cubes": [],
                "spheres": [{"pose": {"position": _vec(p), "orientation": _IDENTITY["orientation"]},
                             "size": _vec((0.05, 0.05, 0.05)), "color": {"r": 0.9, "g": 0.4, "b": 0.1, "a": 1.0}}
                            for p in joints],
                "lines": [{"type": LINE_LIST, "pose": _IDENTITY, "thickness": 0.02, "scale_invariant": False,
                           "points": [_vec(joints[a]) for pair in bones for a in pair],
                           "color": {"r": 0.2, "g": 0.5, "b": 0.9, "a": 1.0}}]}]}
        if clip.contacts is not None:
            yield "/contacts", t, {"timestamp": stamp, "region": list(REGIONS),
                                   "contact": [bool(c) for c in clip.contacts[i]]}


def write_mcap(clip: Clip, path: str | Path, start_ns: int = 0) -> Path:
    """Write ``clip`` to ``path`` (atomically); see the module docstring for topics and schemas."""
    from mcap.writer import Writer

    buffer = io.BytesIO()
    writer = Writer(buffer)
    writer.start(profile="", library="phuma-pipeline")
    channels: dict[str, int] = {}
    for topic, t, message in _messages(clip, start_ns):
        if topic not in channels:
            name = TOPICS[topic]
            schema = writer.register_schema(name=name, encoding="jsonschema",
                                            data=json.dumps(SCHEMAS[name]).encode())
            channels[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=schema,
                                                      metadata={"clip_id": clip.clip_id})
        writer.add_message(channels[topic], log_time=t, publish_time=t, data=json.dumps(message).encode())
    writer.finish()
    atomic_write_bytes(path, buffer.getvalue())
    return Path(path)


def read_mcap(path: str | Path) -> dict[str, list[tuple[int, str, dict]]]:
    """Every message of an MCAP file: ``{topic: [(log time ns, schema name, message), ...]}``."""
    from mcap.reader import make_reader

    out: dict[str, list[tuple[int, str, dict]]] = {}
    with open(path, "rb") as handle:
        for schema, channel, message in make_reader(handle).iter_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, schema.name, json.loads(message.data)))
    return out
