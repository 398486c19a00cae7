"""Acclaim ASF skeletons and AMC motions (the CMU motion capture database's original format).

Conventions (Acclaim / CMU): bone ``direction`` vectors and ``axis`` frames are given in the
global frame of the rest pose; ``axis a b c XYZ`` is the bone's local frame
``C = Rz(c) Ry(b) Rx(a)`` (extrinsic in the listed order, i.e. :func:`euler_to_matrix` over the
reversed order), and a frame's dof values compose the same way. A bone's world rotation is
``R_parent @ C @ M @ C^T`` and its end lies ``length`` along ``R @ direction`` from its start.
Lengths are scaled by ``0.0254 / units.length`` (Acclaim lengths are inches times ``length``).
Each joint position returned is the **start** of a bone (``root`` is the root position).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.errors import InputError
from pipeline.readers.bvh import SkeletalMotion
from pipeline.rotations import euler_to_matrix, rotate_by_euler, rotate_vector, times_constant

_INCH = 0.0254


@dataclass(frozen=True)
class AsfBone:
    name: str
    direction: np.ndarray
    length: float
    axis: np.ndarray  # (3, 3) local frame C
    dofs: tuple[str, ...]


@dataclass(frozen=True)
class AsfSkeleton:
    bones: dict[str, AsfBone]
    children: dict[str, list[str]]
    root_order: tuple[str, ...]
    root_axis: np.ndarray
    length_to_metres: float
    angles_in_degrees: bool


def _extrinsic(angles: np.ndarray, order: str) -> np.ndarray:
    """Rotation composing axis rotations in ``order`` as extrinsic (fixed-axis) rotations."""
    return euler_to_matrix(angles[..., ::-1], order[::-1])


def _read_text(path: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8-sig")  # a byte-order mark is dropped
    except UnicodeDecodeError as exc:
        raise InputError(path, f"not a text file ({exc.reason})") from exc


def read_asf(path: str | Path) -> AsfSkeleton:
    """Parse an ASF skeleton file."""
    path = str(path)
    # commas separate values as whitespace does (the Acclaim format allows both)
    lines = [ln.split("#", 1)[0].replace(",", " ").strip() for ln in _read_text(path).splitlines()]
    length_unit, degrees = 1.0, True
    root_order: tuple[str, ...] = ("tx", "ty", "tz", "rx", "ry", "rz")
    root_axis_order, root_orientation = "XYZ", [0.0, 0.0, 0.0]
    bones: dict[str, AsfBone] = {}
    children: dict[str, list[str]] = {}
    section, current = "", {}
    try:
        for ln in lines:
            if not ln:
                continue
            if ln.startswith(":"):
                section = ln.split()[0][1:].lower()
                continue
            tokens = ln.split()
            key = tokens[0].lower()
            if section == "units":
                if key == "length":
                    length_unit = float(tokens[1])
                elif key == "angle":
                    degrees = tokens[1].lower().startswith("deg")
            elif section == "root":
                if key == "order":
                    root_order = tuple(t.lower() for t in tokens[1:])
                elif key == "axis":
                    root_axis_order = tokens[1].upper()
                elif key == "orientation":
                    root_orientation = [float(t) for t in tokens[1:4]]
            elif section == "bonedata":
                if key == "begin":
                    current = {"dofs": ()}
                elif key == "end":
                    if current["name"] in bones:
                        raise InputError(path, f"bone {current['name']!r} is defined twice")
                    angles = np.array(current["axis"][:3], dtype=np.float64)
                    if degrees:
                        angles = np.deg2rad(angles)
                    bones[current["name"]] = AsfBone(
                        name=current["name"],
                        direction=np.array(current["direction"], dtype=np.float64),
                        length=float(current["length"]),
                        axis=_extrinsic(angles, current["axis"][3].upper()),
                        dofs=current["dofs"],
                    )
                elif key in ("name", "id"):
                    current[key] = tokens[1]
                elif key == "direction":
                    current["direction"] = [float(t) for t in tokens[1:4]]
                elif key == "length":
                    current["length"] = tokens[1]
                elif key == "axis":
                    current["axis"] = [float(t) for t in tokens[1:4]] + [tokens[4]]
                elif key == "dof":
                    current["dofs"] = tuple(t.lower() for t in tokens[1:])
            elif section == "hierarchy" and key not in ("begin", "end"):
                children.setdefault(tokens[0], []).extend(tokens[1:])
    except InputError:
        raise
    except (IndexError, ValueError, KeyError) as exc:
        raise InputError(path, f"malformed ASF ({type(exc).__name__}: {exc})") from exc
    if not bones or "root" not in children:
        raise InputError(path, "ASF has no bones or no hierarchy rooted at 'root'")
    _check_tree(children, path)
    unknown = sorted({c for cs in children.values() for c in cs} - set(bones))
    if unknown:
        raise InputError(path, f"hierarchy names undefined bones {unknown}")
    _check_dofs(root_order, bones, path)
    orientation = np.array(root_orientation)
    root_axis = _extrinsic(np.deg2rad(orientation) if degrees else orientation, root_axis_order)
    return AsfSkeleton(bones, children, root_order, root_axis, _INCH / length_unit, degrees)


def _check_tree(children: dict[str, list[str]], path: str) -> None:
    """The hierarchy is a tree under ``root``: no bone has two parents, none is root's parent."""
    parent: dict[str, str] = {}
    for p, cs in children.items():
        for c in cs:
            if c == "root":
                raise InputError(path, f"hierarchy lists root as a child of {p!r}")
            if c in parent:
                raise InputError(path, f"hierarchy lists bone {c!r} under two parents ({parent[c]!r} and {p!r})")
            parent[c] = p


_ROTATIONS = ("rx", "ry", "rz")


def _check_dofs(root_order: tuple[str, ...], bones: dict[str, AsfBone], path: str) -> None:
    """Root channels among translations and rotations; bone dofs rotations only (the format's
    bone translations ``tx ty tz`` and length ``l`` are not read: refused, never misread)."""
    odd = sorted(set(root_order) - {"tx", "ty", "tz", *_ROTATIONS})
    if odd:
        raise InputError(path, f"root order has {odd}; expected among TX TY TZ RX RY RZ")
    for bone in bones.values():
        unsupported = [d for d in bone.dofs if d not in _ROTATIONS]
        if unsupported:
            raise InputError(path, f"bone {bone.name!r} has dofs {unsupported} (bone translation or length), "
                                   "which this reader does not support; only rx, ry, rz")


_FRAME_LINE = re.compile(r"(?m)^[ \t]*\d+[ \t]*\r?$")
_BONE_NAME = re.compile(r"(?m)^[ \t]*(?![-+.\d])(\S+)")  # a line that starts with a number continues values
_ANGLE_UNIT = re.compile(r"(?mi)^[ \t]*:(degrees|radians)\b")


def read_amc(path: str | Path, skeleton: AsfSkeleton, fps: float) -> SkeletalMotion:
    """Parse an AMC motion for ``skeleton`` and run forward kinematics (positions in metres,
    the ASF's Y-up axes). Every frame lists each bone of the first frame once, with as many
    values as the ASF gives it dofs, in any order. When every frame lists them in the first
    frame's order, the motion is read as one grid of tokens (a frame number, then each bone's
    name and values); otherwise line by line (:func:`_frames_by_bone`)."""
    path = str(path)
    text = _read_text(path)
    first = _FRAME_LINE.search(text)
    if first is None:
        raise InputError(path, "AMC has no frames")
    declared = {m.lower() for m in _ANGLE_UNIT.findall(text[:first.start()])}
    if declared and declared != {"degrees" if skeleton.angles_in_degrees else "radians"}:
        raise InputError(path, f"AMC declares angles in {' and '.join(sorted(declared))}, its ASF in "
                               f"{'degrees' if skeleton.angles_in_degrees else 'radians'}")
    second = _FRAME_LINE.search(text, first.end())
    layout = _BONE_NAME.findall(text[first.end():second.start() if second else len(text)])
    if not layout:
        raise InputError(path, "AMC frames list no bones")
    twice = sorted({name for name in layout if layout.count(name) > 1})
    if twice:
        raise InputError(path, f"frame {text[first.start():first.end()].strip()} lists bone {twice[0]!r} twice")
    counts = [_dof_count(skeleton, name, path) for name in layout]
    read = _uniform_frames(text[first.start():].split(), layout, counts, path)
    numbers, columns = read if read is not None else _frames_by_bone(text[first.start():], skeleton, path)
    frames = len(numbers)
    if not np.array_equal(numbers, np.arange(numbers[0], numbers[0] + frames)):
        raise InputError(path, "AMC frame numbers are not consecutive")
    return _forward_kinematics(skeleton, columns, frames, fps)


def _dof_count(skeleton: AsfSkeleton, name: str, path: str) -> int:
    """How many values a bone line of ``name`` holds."""
    if name == "root":
        return len(skeleton.root_order)
    if name not in skeleton.bones:
        raise InputError(path, f"AMC names bone {name!r} that the ASF does not define")
    return len(skeleton.bones[name].dofs)


def _numbers(rows: np.ndarray | list, path: str) -> np.ndarray:
    """AMC value tokens as float64, refused with the file when one is not a number."""
    try:
        return np.asarray(rows).astype(np.float64)
    except ValueError as exc:
        raise InputError(path, f"non-numeric AMC values ({exc})") from exc


def _uniform_frames(tokens: list[str], layout: list[str], counts: list[int],
                    path: str) -> tuple[np.ndarray, dict[str, np.ndarray]] | None:
    """Frame numbers (F,) and each bone's values (F, dofs) when the tokens form a grid of frames
    that each list the bones of ``layout`` in its order with ``counts`` values; ``None`` when
    they do not."""
    per_frame = 1 + len(layout) + sum(counts)
    if len(tokens) % per_frame:
        return None
    grid = np.array(tokens, dtype=object).reshape(-1, per_frame)
    name_columns = 1 + np.cumsum([0] + [1 + c for c in counts[:-1]])
    if np.any(grid[:, name_columns] != np.array(layout, dtype=object)):
        return None
    data = _numbers(grid[:, np.setdiff1d(np.arange(per_frame), name_columns)], path)
    columns, offset = {}, 1
    for name, count in zip(layout, counts):
        columns[name] = data[:, offset:offset + count]
        offset += count
    return data[:, 0], columns


def _frames_by_bone(text: str, skeleton: AsfSkeleton, path: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Frame numbers (F,) and each bone's values (F, dofs) of frames that list their bones in any
    order, line by line from the first frame number: a line that starts with a number continues
    the values of the bone before it, and a lone whole number once that bone has all its values
    starts the next frame (it must be the one after the last). Every frame must list each bone of
    the first frame once, with as many values as its dofs; the error names the frame that does
    not."""
    frame_numbers: list[str] = []
    rows: dict[str, list[list[str]]] = {}
    listed: set[str] = set()
    name, values, wanted = "", [], 0
    for line in text.splitlines():
        tokens = line.split()
        if not tokens:
            continue
        if len(tokens) == 1 and tokens[0].isdecimal() and len(values) >= wanted:
            _check_values(name, values, wanted, frame_numbers, path)
            if frame_numbers and not listed:
                raise InputError(path, f"frame {frame_numbers[-1]} lists no bones (or a number stands alone on "
                                       "the line after its number)")
            if frame_numbers and int(tokens[0]) != int(frame_numbers[-1]) + 1:
                raise InputError(path, f"AMC frame numbers are not consecutive: frame {tokens[0]} follows frame "
                                       f"{frame_numbers[-1]} (or a value stands alone on a line after the bone "
                                       f"{name!r} has its {wanted} value{'' if wanted == 1 else 's'})")
            frame_numbers.append(tokens[0])
            listed, name, values, wanted = set(), "", [], 0
        elif _BONE_NAME.match(tokens[0]):
            _check_values(name, values, wanted, frame_numbers, path)
            name, values = tokens[0], tokens[1:]
            if name in listed:
                raise InputError(path, f"frame {frame_numbers[-1]} lists bone {name!r} twice (or a bone line "
                                       "before it is short of values)")
            listed.add(name)
            wanted = _dof_count(skeleton, name, path)
            bone_rows = rows.setdefault(name, [])
            if len(bone_rows) != len(frame_numbers) - 1:  # a bone at most once a frame: an earlier frame lacks it
                raise InputError(path, f"frame {frame_numbers[len(bone_rows)]} does not list bone {name!r} "
                                       f"(frame {frame_numbers[-1]} does)")
            bone_rows.append(values)
        elif not name:
            raise InputError(path, f"frame {frame_numbers[-1]}: values {' '.join(tokens)!r} before any bone name")
        else:
            values.extend(tokens)
    _check_values(name, values, wanted, frame_numbers, path)
    for bone, bone_rows in rows.items():
        if len(bone_rows) < len(frame_numbers):
            missing = frame_numbers[len(bone_rows)]
            last = " (the last frame: truncated file?)" if missing == frame_numbers[-1] else ""
            raise InputError(path, f"frame {missing}{last} does not list bone {bone!r}")
    return _numbers(frame_numbers, path), {bone: _numbers(bone_rows, path) for bone, bone_rows in rows.items()}


def _check_values(name: str, values: list[str], wanted: int, frame_numbers: list[str], path: str) -> None:
    """Refuse a bone line of ``name`` that did not get the ``wanted`` values of its dofs."""
    if name and len(values) != wanted:
        raise InputError(path, f"frame {frame_numbers[-1]}: bone {name!r} has {len(values)} value"
                               f"{'' if len(values) == 1 else 's'}, its dofs take {wanted} (truncated file, "
                               "or a bone line with the wrong number of values)")


def _forward_kinematics(skeleton: AsfSkeleton, columns: dict[str, np.ndarray], frames: int,
                        fps: float) -> SkeletalMotion:
    def to_rad(values: np.ndarray) -> np.ndarray:
        return np.deg2rad(values) if skeleton.angles_in_degrees else values

    scale = skeleton.length_to_metres
    root = columns.get("root", np.zeros((frames, len(skeleton.root_order))))
    order = skeleton.root_order
    trans = np.stack([root[:, order.index(a)] if a in order else np.zeros(frames)
                      for a in ("tx", "ty", "tz")], -1) * scale
    rot_axes = "".join(a[1] for a in order if a.startswith("r"))
    rot_vals = to_rad(root[:, [k for k, a in enumerate(order) if a.startswith("r")]])
    names, positions = ["root"], [trans]
    # each bone's local (axis) frame in the world, R_parent @ C @ M, and its world rotation R = that @ C^T
    axes_in_world = [_turn_extrinsic(np.broadcast_to(skeleton.root_axis, (frames, 3, 3)).copy(), rot_vals,
                                     rot_axes.upper())]
    world = {"root": times_constant(axes_in_world[0], skeleton.root_axis.T)}
    starts = {"root": trans}
    stack = list(reversed(skeleton.children.get("root", [])))
    parent_of = {c: p for p, cs in skeleton.children.items() for c in cs}
    while stack:
        name = stack.pop()
        bone = skeleton.bones[name]
        parent = parent_of[name]
        start = starts[parent] if parent == "root" else starts[parent] + _bone_vector(
            skeleton.bones[parent], world[parent], scale)
        local = times_constant(world[parent], bone.axis)
        if bone.dofs and name in columns:
            _turn_extrinsic(local, to_rad(columns[name]), "".join(d[1] for d in bone.dofs).upper())
        world[name] = times_constant(local, bone.axis.T)
        starts[name] = np.broadcast_to(start, (frames, 3))
        names.append(name)
        positions.append(starts[name])
        axes_in_world.append(local)
        stack.extend(reversed(skeleton.children.get(name, [])))
    return SkeletalMotion(tuple(names), np.stack(positions, axis=1), fps, np.stack(axes_in_world, axis=1))


def _turn_extrinsic(matrices: np.ndarray, angles: np.ndarray, order: str) -> np.ndarray:
    """``matrices @ _extrinsic(angles, order)``, in place."""
    return rotate_by_euler(matrices, angles[..., ::-1], order[::-1])


def _bone_vector(bone: AsfBone, world: np.ndarray, scale: float) -> np.ndarray:
    return rotate_vector(world, bone.direction * bone.length * scale)


def find_asf(amc_path: Path) -> Path:
    """The skeleton of a CMU-style motion: ``<subject>.asf`` beside ``<subject>_<trial>.amc``, or
    the only ASF in the folder."""
    subject = amc_path.stem.split("_")[0]
    candidate = amc_path.with_name(f"{subject}.asf")
    if candidate.exists():
        return candidate
    asfs = sorted(amc_path.parent.glob("*.asf"))
    if len(asfs) == 1:
        return asfs[0]
    raise InputError(str(amc_path), f"no ASF skeleton found ({candidate.name} missing and "
                                    f"{len(asfs)} other ASF files in the folder)")
