"""The files a robot's MuJoCo model is built from (pipeline/robots/model_files.py): on the
shared Unitree models, MuJoCo builds the same model from the listed files alone; on small
models written here, includes found beside the including file, height fields in the mesh
folder and stripped paths are followed as MuJoCo follows them; the fingerprint changes exactly
where a file changed."""

import json
import re
import struct
import subprocess
from pathlib import Path

import mujoco
import numpy as np
import pytest

from pipeline.robots.model_files import files_outside, fingerprint, model_asset_files, model_xml_files
from tests.conftest import SHARED
from tests.test_faults import stage

ROBOTS = SHARED / "robots"


def _files(mjcf: Path) -> list[Path]:
    return model_xml_files(mjcf) + model_asset_files(mjcf)


@pytest.mark.parametrize("mjcf", ["g1/scene.xml", "h1_2/custom.xml", "g1_29dof/g1.xml"])
def test_mujoco_builds_the_model_from_the_listed_files_alone(mjcf, tmp_path):
    """The listed files copied to an empty folder (each at its path relative to the MJCF's
    folder) make the same model: nothing MuJoCo reads is missing from the list."""
    path = ROBOTS / mjcf
    files = _files(path)
    assert files[0].name == path.name and len(set(files)) == len(files)
    for file in files:
        target = tmp_path / file.relative_to(path.parent.absolute())
        target.parent.mkdir(parents=True, exist_ok=True)
        target.symlink_to(file)
    original = mujoco.MjModel.from_xml_path(str(path))
    rebuilt = mujoco.MjModel.from_xml_path(str(tmp_path / path.name))
    assert (rebuilt.nmesh, rebuilt.nbody, rebuilt.nq) == (original.nmesh, original.nbody, original.nq) and original.nmesh > 0
    assert np.array_equal(rebuilt.mesh_vert, original.mesh_vert) and np.array_equal(rebuilt.body_mass, original.body_mass)


def _tetrahedron_stl(path: Path) -> None:
    """A binary STL of a small tetrahedron."""
    v = [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1)]
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    data = bytearray(b"tetrahedron".ljust(80) + struct.pack("<I", len(faces)))
    for face in faces:
        data += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v[i]) for i in face) + b"\0\0"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(bytes(data))


def test_includes_height_fields_and_stripped_paths_are_found_as_mujoco_finds_them(tmp_path):
    """robot/main.xml includes parts/robot.xml, which includes inner/body.xml: found beside
    parts/robot.xml, where no inner/body.xml sits beside main.xml; and parts/shared.xml, which
    exists in both folders, where MuJoCo takes the main folder's. A height field and a mesh in
    the compiler's mesh folder, which lies outside the model's folder, and a texture, each named
    with a folder that ``strippath`` strips. MuJoCo compiles it, and the lists hold exactly the
    files it reads, named relative to the MJCF's folder."""
    robot, parts = tmp_path / "robot", tmp_path / "robot" / "parts"
    (parts / "inner").mkdir(parents=True)
    (robot / "main.xml").write_text(
        '<mujoco><compiler meshdir="../assets" texturedir="../assets" strippath="true"/>'
        '<asset><hfield name="floor" file="maps/floor.bin" size="1 1 0.1 0.1"/>'
        '<mesh name="tet" file="somewhere/else/tet.stl"/>'
        '<texture name="skin" type="2d" file="pictures/skin.png"/></asset>'
        '<include file="parts/robot.xml"/></mujoco>')
    (parts / "robot.xml").write_text('<mujoco><include file="inner/body.xml"/><include file="shared.xml"/></mujoco>')
    (parts / "inner" / "body.xml").write_text(
        '<mujoco><worldbody><geom type="hfield" hfield="floor"/>'
        '<body><freejoint/><geom type="mesh" mesh="tet"/></body></worldbody></mujoco>')
    (robot / "shared.xml").write_text('<mujoco><worldbody><site name="from_main_folder"/></worldbody></mujoco>')
    (parts / "shared.xml").write_text('<mujoco><worldbody><site name="from_parts"/></worldbody></mujoco>')
    assets = tmp_path / "assets"
    assets.mkdir()
    (assets / "floor.bin").write_bytes(struct.pack("<2i", 2, 2) + np.zeros(4, np.float32).tobytes())
    _tetrahedron_stl(assets / "tet.stl")
    (assets / "skin.png").write_bytes(_png_2x2())
    main = robot / "main.xml"
    model = mujoco.MjModel.from_xml_path(str(main))
    assert (model.nmesh, model.nhfield, model.ntex) == (1, 1, 1) and model.site(0).name == "from_main_folder"
    assert [p.relative_to(robot) for p in model_xml_files(main)] == [
        Path("main.xml"), Path("parts/robot.xml"), Path("parts/inner/body.xml"), Path("shared.xml")]
    listed = model_asset_files(main)
    assert [p.relative_to(tmp_path) for p in listed] == [Path("assets/floor.bin"), Path("assets/skin.png"), Path("assets/tet.stl")]
    assert sorted(fingerprint(listed, robot)) == ["../assets/floor.bin", "../assets/skin.png", "../assets/tet.stl"]
    everything = model_xml_files(main) + listed
    assert files_outside(everything, robot) == listed and files_outside(everything, tmp_path) == []
    assert files_outside(everything, tmp_path / "rob") == everything  # a folder, not a name's prefix
    (parts / "inner" / "body.xml").unlink()
    with pytest.raises(ValueError, match=r"included file 'inner/body\.xml' not found"):
        model_xml_files(main)


def _png_2x2() -> bytes:
    """A 2 x 2 grey RGB PNG."""
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    rows = b"".join(b"\0" + bytes([128] * 6) for _ in range(2))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">2I5B", 2, 2, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def linked_model_copy(source: Path, dest: Path, copied: set[str]) -> Path:
    """``source``'s model folder at ``dest``: its XML files and the files named in ``copied``
    copied, every other file a symbolic link to the shared one."""
    for path in source.rglob("*"):
        if path.is_file():
            target = dest / path.relative_to(source)
            target.parent.mkdir(parents=True, exist_ok=True)
            if path.suffix == ".xml" or path.name in copied:
                target.write_bytes(path.read_bytes())
            else:
                target.symlink_to(path)
    return dest


def test_the_fingerprint_changes_where_a_file_changed(tmp_path):
    """The scene includes the robot: an edit to the included MJCF changes its entry in the XML
    fingerprint alone, an edit to one mesh (its 80-byte binary-STL header, which MuJoCo
    ignores) its entry in the asset fingerprint alone; a missing mesh is refused, naming it."""
    model = linked_model_copy(ROBOTS / "g1", tmp_path / "g1", {"pelvis.STL"})
    scene = model / "scene.xml"

    def both() -> tuple[dict[str, str], dict[str, str]]:
        return fingerprint(model_xml_files(scene), model), fingerprint(model_asset_files(scene), model)

    xml, assets = both()
    assert list(xml) == ["scene.xml", "custom.xml"] and "meshes/pelvis.STL" in assets
    custom = model / "custom.xml"
    custom.write_text(custom.read_text().replace("<mujoco", "<!-- edited -->\n<mujoco", 1))
    mesh = model / "meshes" / "pelvis.STL"
    mesh.write_bytes(b"edited".ljust(80) + mesh.read_bytes()[80:])
    new_xml, new_assets = both()
    assert {name for name in new_xml if new_xml[name] != xml[name]} == {"custom.xml"}
    assert set(new_assets) == set(assets)
    assert {name for name in new_assets if new_assets[name] != assets[name]} == {"meshes/pelvis.STL"}
    mujoco.MjModel.from_xml_path(str(scene))  # still a valid model
    mesh.unlink()
    with pytest.raises(ValueError, match=r"asset file '.*pelvis\.STL' not found"):
        model_asset_files(scene)


def test_files_in_a_linked_folder_lie_outside_linked_files_do_not(tmp_path):
    """DVC's walk of a folder reads linked files but does not enter linked folders: the G1's
    model with each file linked lies inside its folder; with its mesh folder linked, every mesh
    lies outside (its edits would go unseen) and the XML files inside."""
    files = linked_model_copy(ROBOTS / "g1", tmp_path / "linked_files", set())
    assert files_outside(_files(files / "custom.xml"), files) == []
    folder = tmp_path / "linked_folder"
    folder.mkdir()
    (folder / "custom.xml").write_bytes((ROBOTS / "g1" / "custom.xml").read_bytes())
    (folder / "meshes").symlink_to(ROBOTS / "g1" / "meshes", target_is_directory=True)
    listed = _files(folder / "custom.xml")
    meshes = [path for path in listed if path.parent.name == "meshes"]
    assert len(meshes) > 10 and files_outside(listed, folder) == meshes


def test_robot_model_refuses_a_model_dir_that_does_not_hold_every_file(tmp_path):
    """The G1's model with its meshes moved beside its folder (``meshdir="../g1_meshes"``):
    ``robot_model@g1`` with ``model_dir`` the MJCF's folder is refused, naming a mesh and the
    fix, and writes nothing; so is a ``model_dir`` that holds the stage's own outputs; with
    ``model_dir`` the folder above the model's two folders alone it writes the fingerprint,
    names relative to the MJCF's folder."""
    models = tmp_path / "models"
    model = linked_model_copy(ROBOTS / "g1", models / "g1", set())
    (model / "meshes").rename(models / "g1_meshes")
    custom = model / "custom.xml"
    custom.write_text(custom.read_text().replace('meshdir="meshes"', 'meshdir="../g1_meshes"', 1))
    data = tmp_path / "data"

    def robot_model(model_dir: Path) -> subprocess.CompletedProcess:
        return stage("robot_model", data, "robot_name=g1", f"catalog.datasets.robot_g1.model_dir={model_dir}",
                     f"catalog.datasets.robot_g1.path={custom}")

    refused = robot_model(model)
    assert refused.returncode != 0
    assert re.search(r"robot g1: \d+ file\(s\) its model loads lie outside its model_dir .*g1_meshes/\w+\.STL"
                     r".*set robots\.g1\.model_dir to a folder that holds them all", refused.stderr), refused.stderr
    fingerprints = data / "robot_models" / "robot=g1"
    assert not fingerprints.exists()
    refused = robot_model(tmp_path)
    assert refused.returncode != 0
    assert re.search(r"robot g1: its model_dir \S+ holds this stage's own output \S+robot_models/robot=g1",
                     refused.stderr), refused.stderr
    assert not fingerprints.exists()
    accepted = robot_model(models)
    assert accepted.returncode == 0, accepted.stderr
    assets = json.loads((fingerprints / "assets.json").read_text())["files"]
    assert "../g1_meshes/pelvis.STL" in assets and all(name.startswith("../g1_meshes/") for name in assets)
