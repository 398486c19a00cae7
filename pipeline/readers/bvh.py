"""Biovision Hierarchy (BVH) files: parsing and forward kinematics.

Handles LF, CRLF and mixed line endings, an opening brace on its joint's line (``ROOT Hips {``),
any per-joint channel order, position channels on any joint (they replace the joint's OFFSET,
as in LAFAN1 files), End Sites (named ``<joint>_end``, a joint's second one ``<joint>_end1``), a
UTF-8 byte-order mark, UTF-16 with its byte-order mark, and blank lines around the headers. A
joint name used by several joints is kept apart per joint (``<name> (line <n>)``, the line that
defines it) and recorded in :attr:`BvhFile.ambiguous`: a skeleton map that uses the name is
refused, one that does not reads the file. Positions are returned in the file's own units and
axes; the skeleton map (:mod:`pipeline.readers.skeleton_map`) supplies scale and up axis.
"""

from __future__ import annotations

import io
import re
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from pipeline.errors import InputError
from pipeline.rotations import rotate_by_euler, rotate_vector


@dataclass(frozen=True)
class BvhJoint:
    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...]


@dataclass(frozen=True)
class SkeletalMotion:
    """Joint positions (T, J, 3) of a skeleton, in source units and axes, with their names, and
    (where the reader knows them) the world rotations (T, J, 3, 3) of the joints' frames."""

    names: tuple[str, ...]
    positions: np.ndarray
    fps: float
    rotations: np.ndarray | None = None


@dataclass(frozen=True)
class BvhFile:
    """A parsed BVH file: its joints (End Sites included), channel values (T, C) and rate, and
    the joint names that several joints use, with the lines that define them (those joints are
    named ``<name> (line <n>)``)."""

    joints: list[BvhJoint]
    data: np.ndarray
    fps: float
    ambiguous: dict[str, tuple[int, ...]] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    def renamed(self, names: Sequence[str]) -> BvhFile:
        """The same file with its joints named ``names`` (in :attr:`names` order)."""
        if tuple(names) == self.names:
            return self
        if len(names) != len(self.joints):
            raise ValueError(f"{len(names)} names for {len(self.joints)} joints")
        renamed = dict(zip(self.names, names))
        ambiguous: dict[str, tuple[int, ...]] = {}
        for name, lines in self.ambiguous.items():  # names that fall together keep all their lines
            new = renamed[f"{name} (line {lines[0]})"].rsplit(" (line ", 1)[0]
            ambiguous[new] = tuple(sorted(ambiguous.get(new, ()) + tuple(lines)))
        return replace(self, joints=[BvhJoint(n, j.parent, j.offset, j.channels) for n, j in zip(names, self.joints)],
                       ambiguous=ambiguous)

    def motion(self, names: set[str] | None = None) -> SkeletalMotion:
        """Positions of the named joints (default: all) by forward kinematics."""
        wanted = set(range(len(self.joints))) if names is None else {
            i for i, j in enumerate(self.joints) if j.name in names}
        needed = set()
        for i in wanted:
            while i >= 0 and i not in needed:
                needed.add(i)
                i = self.joints[i].parent
        positions, rotations = forward_kinematics(self.joints, self.data, sorted(needed))
        keep = sorted(wanted)
        frames = self.data.shape[0]
        return SkeletalMotion(
            tuple(self.joints[i].name for i in keep),
            np.stack([positions[i] for i in keep], axis=1) if keep else np.zeros((frames, 0, 3)), self.fps,
            np.stack([rotations[i] for i in keep], axis=1) if keep else np.zeros((frames, 0, 3, 3)))


_CHANNELS = {"xposition", "yposition", "zposition", "xrotation", "yrotation", "zrotation"}


_BRACE_OR_WORD = re.compile(r"[{}]|[^\s{}]+")


def _statements(line: str) -> list[list[str]]:
    """A HIERARCHY line as statements: every brace is one of its own, wherever it stands
    (``ROOT Hips {``, ``JOINT LeftLeg{``, ``} }``, ``End Site { OFFSET 0 5 0 }``), and the words
    between braces are one (a joint name may hold spaces, not braces)."""
    out: list[list[str]] = []
    for token in _BRACE_OR_WORD.findall(line):
        if token in "{}":
            out.append([token])
        elif out and out[-1][0] not in "{}":
            out[-1].append(token)
        else:
            out.append([token])
    return out


def _parse_hierarchy(lines: list[str], path: str) -> tuple[list[BvhJoint], int, dict[str, tuple[int, ...]]]:
    """The joints, the index of the line after ``MOTION`` and the joint names used more than once
    (with the lines defining them)."""
    joints: list[BvhJoint] = []
    defined_at: list[int] = []  # the line (1-based) of each joint's ROOT, JOINT or End Site
    stack: list[int] = []
    pending: tuple[str, int, int] | None = None  # name, parent, line of the joint whose '{' comes next
    i = next((k for k, line in enumerate(lines) if line.strip()), len(lines))
    if i == len(lines) or lines[i].strip().upper() != "HIERARCHY":
        raise InputError(path, "not a BVH file: its first line is not 'HIERARCHY'")
    i += 1
    statements: list[list[str]] = []  # the current line's statements, in order
    while statements or i < len(lines):
        if not statements:
            statements = _statements(lines[i])
            i += 1
            continue
        tokens = statements.pop(0)
        key = tokens[0].upper()
        if key in ("ROOT", "JOINT"):
            if len(tokens) < 2:
                raise InputError(path, f"line {i}: {key} without a name")
            pending = (" ".join(tokens[1:]), stack[-1] if stack else -1, i)
        elif key == "END":
            pending = ("", stack[-1] if stack else -1, i)
        elif key == "{":
            if pending is None:
                raise InputError(path, f"line {i}: '{{' without a joint")
            joints.append(BvhJoint(pending[0], pending[1], np.zeros(3), ()))
            defined_at.append(pending[2])
            stack.append(len(joints) - 1)
            pending = None
        elif key == "}":
            if not stack:
                raise InputError(path, f"line {i}: unbalanced '}}'")
            stack.pop()
        elif key == "OFFSET":
            if not stack or len(tokens) != 4:
                raise InputError(path, f"line {i}: malformed OFFSET")
            try:
                offset = np.array([float(t) for t in tokens[1:]])
            except ValueError as exc:
                raise InputError(path, f"line {i}: non-numeric OFFSET") from exc
            j = joints[stack[-1]]
            joints[stack[-1]] = BvhJoint(j.name, j.parent, offset, j.channels)
        elif key == "CHANNELS":
            if not stack or len(tokens) < 2:
                raise InputError(path, f"line {i}: malformed CHANNELS")
            names = tuple(t.lower() for t in tokens[2:])
            if not tokens[1].isdecimal() or len(names) != int(tokens[1]) or not set(names) <= _CHANNELS:
                raise InputError(path, f"line {i}: malformed CHANNELS {' '.join(tokens[1:])}")
            j = joints[stack[-1]]
            joints[stack[-1]] = BvhJoint(j.name, j.parent, j.offset, names)
        elif key == "MOTION":
            if stack:
                raise InputError(path, "unbalanced braces before MOTION")
            joints, ambiguous = _separate_shared_names(joints, defined_at, path)
            return joints, i, ambiguous
        else:
            raise InputError(path, f"line {i}: unexpected token {tokens[0]!r} in HIERARCHY")
    raise InputError(path, "no MOTION section (file truncated?)")


def _separate_shared_names(joints: list[BvhJoint], defined_at: list[int], path: str
                           ) -> tuple[list[BvhJoint], dict[str, tuple[int, ...]]]:
    """The joints with each name that several joints use replaced by ``<name> (line <n>)`` (the
    line that defines the joint), and those names with their lines; then the End Sites named.
    Refuses a file where such a name is already another joint's."""
    uses = Counter(j.name for j in joints if j.name)
    ambiguous = {name: tuple(line for j, line in zip(joints, defined_at) if j.name == name)
                 for name, count in uses.items() if count > 1}
    separated = [BvhJoint(f"{j.name} (line {line})", j.parent, j.offset, j.channels) if j.name in ambiguous else j
                 for j, line in zip(joints, defined_at)]
    named = {j.name for j in separated if j.name}
    if len(named) < sum(1 for j in separated if j.name):
        raise InputError(path, f"several joints share the names {sorted(ambiguous)}, and naming them apart as "
                               "'<name> (line <n>)' repeats another joint's name: rename them in the file")
    return _name_end_sites(separated, named), ambiguous


def _name_end_sites(joints: list[BvhJoint], names: set[str]) -> list[BvhJoint]:
    """The joints with each End Site (parsed unnamed) named ``<joint>_end``, a joint's second
    ``<joint>_end1`` and so on, clear of every joint's name."""
    out = []
    for joint in joints:
        if not joint.name:
            base = f"{joints[joint.parent].name}_end" if joint.parent >= 0 else "end"
            name, k = base, 1
            while name in names:
                name, k = f"{base}{k}", k + 1
            names.add(name)
            joint = BvhJoint(name, joint.parent, joint.offset, joint.channels)
        out.append(joint)
    return out


def frame_rate(frame_time: str) -> float:
    """The frame rate (Hz) of a BVH ``Frame Time`` (s) as written: the whole rate when exactly
    one whole rate rounds to the written time at its printed decimals (``.0083333`` is 120 Hz,
    not 120.0005; ``0.0333333`` is 30 Hz), else ``1 / time`` (``0.0333667`` stays 29.97 Hz;
    ``0.017`` is 58.8 Hz, since 59 and 60 Hz both print so). Raises ``ValueError`` for a time
    that is not a positive finite number."""
    seconds = float(frame_time)
    if not (seconds > 0 and np.isfinite(seconds)):
        raise ValueError(f"unsupported frame time {frame_time!r}")
    written = frame_time.strip().lower()
    if "e" in written or "." not in written:
        return 1.0 / seconds
    half = 0.5 * 10.0 ** -len(written.split(".", 1)[1])  # the printed precision, s
    if half >= seconds:
        return 1.0 / seconds
    candidates = np.arange(np.ceil(1.0 / (seconds + half)), np.floor(1.0 / (seconds - half)) + 1)
    return float(candidates[0]) if len(candidates) == 1 else 1.0 / seconds


def _header_value(line: str, label: str, path: str) -> str:
    head, _, value = line.partition(":")
    if head.strip().lower() != label:
        raise InputError(path, f"expected '{label}:' in MOTION header, found {line.strip()!r}")
    return value.strip()


def read_bvh(path: str | Path) -> BvhFile:
    """Parse a BVH file (hierarchy and channel values; forward kinematics on demand)."""
    path = str(path)
    raw = Path(path).read_bytes()
    # UTF-16 only with its byte-order mark (as Windows tools write it); else UTF-8, a mark dropped
    encoding = "utf-16" if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else "utf-8-sig"
    try:
        text = raw.decode(encoding, errors="strict")
    except UnicodeDecodeError as exc:
        raise InputError(path, f"not a text file ({exc.reason})") from exc
    lines = text.splitlines()
    joints, i, ambiguous = _parse_hierarchy(lines, path)
    if not joints:
        raise InputError(path, "no joints in HIERARCHY")
    header = []  # the indices of the first two lines after MOTION that are not blank
    while i < len(lines) and len(header) < 2:
        if lines[i].strip():
            header.append(i)
        i += 1
    if len(header) < 2:
        raise InputError(path, "MOTION section lacks 'Frames:' / 'Frame Time:'")
    try:
        frames = int(_header_value(lines[header[0]], "frames", path))
        frame_time = _header_value(lines[header[1]], "frame time", path)
        rate = frame_rate(frame_time)
    except ValueError as exc:
        raise InputError(path, f"malformed MOTION header: {exc}") from exc
    data_start = header[1] + 1
    values = _parse_numbers(lines[data_start:], path)
    channels = sum(len(j.channels) for j in joints)
    if channels == 0:
        raise InputError(path, "no CHANNELS in HIERARCHY")
    if values.size != frames * channels:
        found = values.size / channels
        raise InputError(path, f"motion data holds {found:g} frames of {channels} channels, header "
                               f"says {frames} (truncated or malformed file)")
    return BvhFile(joints, values.reshape(frames, channels), rate, ambiguous)


def _number_grid(rows: list[str]) -> np.ndarray | None:
    """The rows as one float64 grid when every row holds the same count of plain numbers (one
    frame per line, as nearly every file has it), read by pandas' C parser: faster than numpy's
    ``loadtxt``, and correctly rounded as ``float`` is. ``None`` otherwise: ragged rows (a
    truncated last frame, frames wrapped over lines) or tokens such as ``nan``, which the caller
    reads token by token."""
    import pandas as pd

    try:
        grid = pd.read_csv(io.StringIO("\n".join(rows)), sep=r"\s+", header=None, dtype=np.float64,
                           engine="c", na_filter=False).to_numpy()
    except ValueError:  # pandas' ParserError (ragged rows) is one
        return None
    return grid if grid.shape[0] == len(rows) else None


def _parse_numbers(lines: list[str], path: str) -> np.ndarray:
    """All numbers of the motion lines, in order (fast path: one frame per line)."""
    rows = [ln for ln in lines if ln.strip()]
    if not rows:
        return np.zeros(0)
    grid = _number_grid(rows)
    if grid is not None:
        return grid.reshape(-1)
    try:
        return np.array(" ".join(rows).split(), dtype=np.float64)
    except ValueError as exc:
        raise InputError(path, f"non-numeric motion data ({exc})") from exc


def forward_kinematics(joints: list[BvhJoint], data: np.ndarray,
                       indices: list[int]) -> tuple[dict[int, np.ndarray], dict[int, np.ndarray]]:
    """Global positions (T, 3), in the file's units and axes, and frame rotations (T, 3, 3) by
    joint index, of the joints ``indices`` (ascending, each joint's ancestors among them), from
    per-frame channel values (T, C), angles in degrees (a joint's children and End Site sit at
    offsets in its frame). Arrays may be read-only views (a root without position channels)."""
    frames = data.shape[0]
    positions: dict[int, np.ndarray] = {}
    rotations: dict[int, np.ndarray] = {}
    starts = np.cumsum([0] + [len(j.channels) for j in joints])
    for j in indices:
        joint = joints[j]
        values = data[:, starts[j]:starts[j + 1]]
        rot_axes = "".join(c[0] for c in joint.channels if c.endswith("rotation"))
        rot_cols = [i for i, c in enumerate(joint.channels) if c.endswith("rotation")]
        moved = [(i, "xyz".index(c[0])) for i, c in enumerate(joint.channels) if c.endswith("position")]
        local_t: np.ndarray = joint.offset
        if moved:
            local_t = np.broadcast_to(joint.offset, (frames, 3)).copy()
            for i, axis in moved:
                local_t[:, axis] = values[:, i]
        if joint.parent < 0:
            positions[j] = np.broadcast_to(local_t, (frames, 3))
            rotation = np.broadcast_to(np.eye(3), (frames, 3, 3)).copy()
        else:
            parent_r = rotations[joint.parent]
            offset = rotate_vector(parent_r, local_t) if local_t.ndim == 1 else (parent_r @ local_t[..., None])[..., 0]
            positions[j] = positions[joint.parent] + offset
            rotation = parent_r.copy()
        rotations[j] = rotate_by_euler(rotation, np.deg2rad(values[:, rot_cols]), rot_axes)
    return positions, rotations
