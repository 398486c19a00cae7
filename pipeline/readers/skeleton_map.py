"""Skeleton maps: YAML files that tell a reader how a source skeleton becomes the SMPL 22 joints.

A map names the source's units, up axis and (for arrays) joint order and frame rate, and gives
each SMPL joint as one source joint or a weighted mix of several. Users add a dialect by
dropping a YAML file into a skeleton-map directory (``conf/skeletons/`` by default); no code::

    name: my_studio
    format: bvh                  # bvh, asf_amc or joint_array: the reader that may auto-pick it
    units_to_metres: 0.01        # centimetres
    up_axis: y                   # or z
    fps: 120                     # only for arrays that do not store a rate
    joint_names: [...]           # only for joint-position arrays: the order of axis 1
    match: [Hips, LeftUpLeg]     # optional: joints that identify the dialect (default: all used)
    sole: {ankle_height: 0.08}   # optional overrides of pipeline.foot_geometry.SoleModel
    joints:
      pelvis: Hips
      spine3: {Spine1: 0.5, Neck: 0.5}   # a point between two joints
      left_foot: {joint: lFoot, offset: [0, -4, 12]}   # a point fixed in a joint's frame
      ...                                # all 22 SMPL joints
    hierarchy:                   # optional, BVH maps only: how pipeline.export.bvh writes this dialect
      Hips: {parent: null, at: pelvis}            # every joint: its parent and where it sits,
      LeftUpLeg: {parent: Hips, at: left_hip}     # an SMPL joint or a mix of them
      LeftToe_end: {parent: LeftFoot, at: {left_foot: 1.4, left_ankle: -0.4}, end_site: true}
      ...
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
import yaml

from pipeline.errors import InputError
from pipeline.foot_geometry import SoleModel
from pipeline.frames import UpAxis
from pipeline.skeleton import SMPL_JOINTS

# libyaml's safe loader where PyYAML was built with it (ten times faster than the pure-Python one)
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@dataclass(frozen=True)
class HierarchyJoint:
    """A joint of a BVH dialect as the exporter writes it: its parent (``None`` for the root)
    and where it sits, as a weighted mix of SMPL joints (weights sum to 1)."""

    name: str
    parent: str | None
    at: dict[str, float]
    end_site: bool = False


@dataclass(frozen=True)
class OffsetPoint:
    """A point fixed in a source joint's frame: ``offset`` (3,) in the units and axes of the
    positions the reader computes (BVH: the file's units, in the joint's own frame; ASF/AMC:
    metres, in the bone's ``axis`` frame). Only readers that know joint rotations (BVH,
    ASF/AMC) can place it."""

    joint: str
    offset: tuple[float, float, float]


@dataclass(frozen=True)
class SkeletonMap:
    name: str
    format: str
    units_to_metres: float
    up_axis: UpAxis
    joints: dict[str, dict[str, float]]
    match: tuple[str, ...]
    sole: SoleModel = field(default_factory=SoleModel)
    joint_names: tuple[str, ...] | None = None
    fps: float | None = None
    hierarchy: tuple[HierarchyJoint, ...] = ()
    points: dict[str, OffsetPoint] = field(default_factory=dict)  # by the name the mixes use

    @property
    def source_joints(self) -> tuple[str, ...]:
        """The file's joints the map needs (an offset point needs its joint)."""
        return _source_joints(self.joints, self.points)

    def mixing_matrix(self, names: Sequence[str]) -> np.ndarray:
        """Matrix W (22, J) with ``smpl_positions = W @ source_positions``."""
        index = {n: i for i, n in enumerate(names)}
        w = np.zeros((len(SMPL_JOINTS), len(names)))
        for row, joint in enumerate(SMPL_JOINTS):
            for source, weight in self.joints[joint].items():
                w[row, index[source]] += weight
        return w

    def with_points(self, names: Sequence[str], positions: np.ndarray, rotations: np.ndarray | None,
                    path: str) -> tuple[tuple[str, ...], np.ndarray]:
        """``names`` and ``positions`` (T, J, 3) with the map's offset points appended, placed by
        the joints' world rotations (T, J, 3, 3) (``None``: the reader has none)."""
        if not self.points:
            return tuple(names), positions
        if rotations is None:
            raise InputError(path, f"skeleton map {self.name!r} places {sorted(self.points)} by joint "
                                   f"rotations, which this reader does not have")
        index = {n: i for i, n in enumerate(names)}
        extra = [positions[:, index[p.joint]] + rotations[:, index[p.joint]] @ np.asarray(p.offset)
                 for p in self.points.values()]
        return tuple(names) + tuple(self.points), np.concatenate([positions, np.stack(extra, axis=1)], axis=1)


def _source_joints(joints: dict[str, dict[str, float]], points: dict[str, OffsetPoint]) -> tuple[str, ...]:
    """The file's joints that the mixes ``joints`` use, an offset point's by its joint, sorted."""
    return tuple(sorted({points[s].joint if s in points else s for mix in joints.values() for s in mix}))


def _mix(spec: str | dict, origin: str, joint: str, known: tuple[str, ...] | None) -> dict[str, float]:
    """A joint given as one name or a weighted mix (weights summing to 1), names among ``known``."""
    mix = {spec: 1.0} if isinstance(spec, str) else {str(k): float(v) for k, v in spec.items()}
    if abs(sum(mix.values()) - 1.0) > 1e-6:
        raise ValueError(f"{origin}: weights of {joint} sum to {sum(mix.values())}, not 1")
    unknown = sorted(set(mix) - set(known)) if known is not None else []
    if unknown:
        raise ValueError(f"{origin}: {joint} mixes {unknown}, which are not among {list(known)}")
    return mix


def _hierarchy(data: dict, origin: str) -> tuple[HierarchyJoint, ...]:
    joints = []
    for name, spec in (data.get("hierarchy") or {}).items():
        parent = spec.get("parent")
        if parent is not None and parent not in {j.name for j in joints}:
            raise ValueError(f"{origin}: hierarchy joint {name} names parent {parent!r} before it is defined")
        joints.append(HierarchyJoint(str(name), parent, _mix(spec["at"], origin, name, SMPL_JOINTS),
                                     bool(spec.get("end_site", False))))
    roots = [j.name for j in joints if j.parent is None]
    if joints and len(roots) != 1:
        raise ValueError(f"{origin}: the hierarchy needs exactly one root, not {roots}")
    return tuple(joints)


def parse_skeleton_map(data: dict, origin: str) -> SkeletonMap:
    """Validate a skeleton map read from YAML; ``origin`` names the file in errors."""
    missing = [j for j in SMPL_JOINTS if j not in data.get("joints", {})]
    if missing:
        raise ValueError(f"{origin}: skeleton map lacks SMPL joints {missing}")
    unknown = sorted(set(data["joints"]) - set(SMPL_JOINTS))
    if unknown:
        raise ValueError(f"{origin}: {unknown} are not SMPL joints; expected {list(SMPL_JOINTS)}")
    points: dict[str, OffsetPoint] = {}
    joints = {}
    for joint, spec in data["joints"].items():
        if isinstance(spec, dict) and "joint" in spec:
            offset = spec.get("offset")
            if not (isinstance(offset, (list, tuple)) and len(offset) == 3
                    and all(isinstance(v, (int, float)) for v in offset)):
                raise ValueError(f"{origin}: {joint} is a point in joint {spec['joint']!r}'s frame and needs "
                                 f"an offset of three numbers, not {offset!r}")
            name = f"{spec['joint']}@{joint}"
            points[name] = OffsetPoint(str(spec["joint"]), tuple(float(v) for v in offset))  # type: ignore[arg-type]
            joints[joint] = {name: 1.0}
        else:
            joints[joint] = _mix(spec, origin, joint, None)
    hierarchy = _hierarchy(data, origin)
    used = _source_joints(joints, points)
    names = tuple(data["joint_names"]) if data.get("joint_names") else None
    if points and str(data["format"]) == "joint_array":
        raise ValueError(f"{origin}: {sorted(points)} are offsets in joint frames, which joint-position "
                         f"arrays do not have; give those joints as positions or mixes")
    if names is not None and not set(used) <= set(names):
        raise ValueError(f"{origin}: joints {sorted(set(used) - set(names))} not in joint_names")
    up = str(data.get("up_axis", "y")).lower()
    if up not in ("y", "z"):
        raise ValueError(f"{origin}: up_axis must be 'y' or 'z', not {up!r}")
    return SkeletonMap(
        name=str(data["name"]),
        format=str(data["format"]),
        units_to_metres=float(data.get("units_to_metres", 1.0)),
        up_axis=up,  # type: ignore[arg-type]
        joints=joints,
        match=tuple(data.get("match") or used),
        sole=SoleModel(**data.get("sole", {})),
        joint_names=names,
        fps=float(data["fps"]) if data.get("fps") is not None else None,
        hierarchy=hierarchy,
        points=points,
    )


def load_skeleton_maps(directories: Sequence[str | Path]) -> dict[str, SkeletonMap]:
    """All ``*.yaml`` skeleton maps in the directories, by name (later directories win)."""
    maps: dict[str, SkeletonMap] = {}
    for directory in directories:
        for path in sorted(Path(directory).glob("*.yaml")):
            maps_entry = parse_skeleton_map(yaml.load(path.read_text(), Loader=_YAML_LOADER), str(path))
            maps[maps_entry.name] = maps_entry
    if not maps:
        raise FileNotFoundError(f"no skeleton maps (*.yaml) in {list(map(str, directories))}")
    return maps


def choose_skeleton_map(
    names: Sequence[str], maps: dict[str, SkeletonMap], requested: str, file_format: str, path: str
) -> SkeletonMap:
    """The map named ``requested``, or with ``"auto"`` the first (by name) map of this
    ``file_format`` whose ``match`` and used joints all occur in ``names``. Raises
    :class:`InputError` listing the joints otherwise."""
    present = set(names)
    if requested != "auto":
        if requested not in maps:
            raise InputError(path, f"unknown skeleton map {requested!r}; known: {sorted(maps)}")
        chosen = maps[requested]
        absent = sorted(set(chosen.source_joints) - present)
        if absent:
            raise InputError(path, f"joints {absent} required by skeleton map {chosen.name!r} are "
                                   f"not in the file")
        return chosen
    candidates = [maps[n] for n in sorted(maps) if maps[n].format == file_format]
    for candidate in candidates:
        if set(candidate.match) <= present and set(candidate.source_joints) <= present:
            return candidate
    raise InputError(path, f"unknown joint names {sorted(present)}: no {file_format} "
                           f"skeleton map in {[c.name for c in candidates]} matches; add a YAML map (see conf/skeletons/)")
