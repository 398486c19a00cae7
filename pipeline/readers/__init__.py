"""Readers: every supported source format -> :class:`pipeline.motion.HumanMotion`.

=============  ==================  =========================================================
reader         files               module
=============  ==================  =========================================================
``bvh``        ``*.bvh``           :func:`pipeline.readers.positional.read_bvh_motion`
``asf_amc``    ``*.amc`` (+ .asf)  :func:`pipeline.readers.positional.read_amc_motion`
``joint_array`` ``*.npy``          :func:`pipeline.readers.positional.read_joint_array_motion`
``smpl_params`` ``*.npy, *.npz``   :func:`pipeline.readers.smpl_params.read_smpl_params_motion`
=============  ==================  =========================================================

Every reader raises :class:`pipeline.errors.InputError` (file + problem) on bad input.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from pipeline.motion import HumanMotion
from pipeline.readers.options import ReadOptions
from pipeline.readers.positional import read_amc_motion, read_bvh_motion, read_joint_array_motion
from pipeline.readers.smpl_params import read_smpl_params_motion

Reader = Callable[[Path, str, ReadOptions], HumanMotion]

READERS: dict[str, tuple[Reader, tuple[str, ...]]] = {
    "bvh": (read_bvh_motion, ("*.bvh",)),
    "asf_amc": (read_amc_motion, ("*.amc",)),
    "joint_array": (read_joint_array_motion, ("*.npy",)),
    "smpl_params": (read_smpl_params_motion, ("*.npy", "*.npz")),
}


def reader_for(name: str) -> Reader:
    if name not in READERS:
        raise ValueError(f"unknown reader {name!r}; known: {sorted(READERS)}")
    return READERS[name][0]


def discover_files(root: Path, reader: str, patterns: tuple[str, ...] | None = None) -> list[Path]:
    """Input files of a source, sorted: ``root`` itself if it is a file, else every file under it
    matching the reader's patterns (or ``patterns``)."""
    root = Path(root)
    if root.is_file():
        return [root]
    if not root.is_dir():
        raise FileNotFoundError(f"source path {root} does not exist")
    globs = patterns or READERS[reader][1]
    return sorted({p for g in globs for p in root.rglob(g) if p.is_file()})


def clip_id_for(root: Path, path: Path) -> str:
    """Stable clip id: the path relative to the source root, without suffix, '/'-separated."""
    root = Path(root)
    rel = path.name if root.is_file() else path.relative_to(root).as_posix()
    return rel.rsplit(".", 1)[0]
