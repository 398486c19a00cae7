"""The files a robot's MuJoCo model is built from, and their fingerprint.

A model is its MJCF file and the XML files it includes (``<include file=...>``, recursively):
the kinematics, dynamics and geometry; and the asset files its meshes, skins, height fields and
textures load. An edit to any of them can change the simulation (masses, inertias, armature,
collision meshes) while leaving every retargeted motion byte for byte the same, so the stages
that simulate or draw the robot depend on the fingerprint (``stages/robot_model.py``), not on
the retargeted motion alone.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import mujoco


def _absolute(path: str | Path) -> Path:
    """``path`` made absolute and normalised, symbolic links kept (names stay in the model's
    folder when its files are links)."""
    return Path(os.path.normpath(Path(path).absolute()))


def _includes(path: Path, root: Path, seen: set[Path]) -> list[Path]:
    """``path`` and, depth first, the XML files it includes. An include's file is looked for
    in the main model file's folder ``root`` first, then in the including file's folder, as
    MuJoCo does."""
    if path in seen:
        return []
    seen.add(path)
    try:
        tree = ElementTree.parse(path)
    except (OSError, ElementTree.ParseError) as error:
        raise ValueError(f"robot model {path}: cannot read it as XML ({error})") from error
    found = [path]
    attached = next(tree.iter("model"), None)
    if attached is not None:
        raise ValueError(f"robot model {path}: it attaches the model file {attached.get('file', '')!r} (<model>, "
                         f"<attach>), which the pipeline does not follow (nor does Pinocchio's MJCF parser): "
                         f"write the robot as one MJCF, its parts included with <include>")
    for element in tree.iter("include"):
        name = element.get("file")
        if not name:
            continue
        candidates = [_absolute(root / name), _absolute(path.parent / name)]
        included = next((c for c in candidates if c.is_file()), None)
        if included is None:
            raise ValueError(f"robot model {path}: included file {name!r} not found "
                             f"(looked for {', '.join(map(str, candidates))})")
        found += _includes(included, root, seen)
    return found


def model_xml_files(mjcf: str | Path) -> list[Path]:
    """The MJCF ``mjcf`` and the XML files it includes, in the order MuJoCo reads them
    (absolute paths, each once)."""
    mjcf = _absolute(mjcf)
    return _includes(mjcf, mjcf.parent, set())


def asset_path(spec, name: str, folder: str) -> Path:
    """The file MuJoCo loads for an asset named ``name`` of the model ``spec`` (a
    ``mujoco.MjSpec`` read from a file) whose compiler folder is ``folder`` (``spec.meshdir``
    for meshes, skins and height fields, ``spec.texturedir`` for textures): relative to the
    model file's folder, the file name alone where the compiler strips paths (``strippath``)."""
    return _absolute(Path(spec.modelfiledir) / (folder or "") / (Path(name).name if spec.strippath else name))


def model_asset_files(mjcf: str | Path) -> list[Path]:
    """The files the model's meshes, skins, height fields and textures (cube faces included)
    load (:func:`asset_path`), sorted, each once. An asset file that does not exist is an
    error naming it (MuJoCo would refuse the model)."""
    spec = mujoco.MjSpec.from_file(str(_absolute(mjcf)))
    named = ([(spec.meshdir, item.file) for item in [*spec.meshes, *spec.skins, *spec.hfields]]
             + [(spec.texturedir, t.file) for t in spec.textures]
             + [(spec.texturedir, name) for t in spec.textures for name in t.cubefiles])
    assets = set()
    for folder, name in named:
        if not name:
            continue
        path = asset_path(spec, name, folder)
        if not path.is_file():
            raise ValueError(f"robot model {mjcf}: asset file {name!r} not found (looked for {path})")
        assets.add(path)
    return sorted(assets)


def files_outside(files: list[Path], folder: str | Path) -> list[Path]:
    """The files of ``files`` that a walk of ``folder`` does not reach, as DVC walks a folder
    it depends on: each file's own folder, symbolic links resolved, must lie under ``folder``'s
    (a linked file is reached and read through its link; a file in a linked folder is not,
    since the walk does not enter linked folders)."""
    root = Path(os.path.realpath(folder))
    return [path for path in files if not Path(os.path.realpath(path.parent)).is_relative_to(root)]


def fingerprint(files: list[Path], root: str | Path) -> dict[str, str]:
    """The sha256 of each of ``files``, by its path relative to the folder ``root`` (``..``
    for a file outside it): the names stay the same wherever the model's folders are moved
    together (an absolute ``meshdir`` is the exception)."""
    return {os.path.relpath(path, root): hashlib.sha256(path.read_bytes()).hexdigest() for path in files}
