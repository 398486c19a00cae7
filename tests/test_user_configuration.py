"""A user's own skeleton maps and catalog entries: a mistake is refused before any file is read,
with the file (or catalog entry) and the key, never a bare traceback or a silent default."""

import re
from pathlib import Path

import pytest
import yaml

from pipeline.readers.shards import read_settings
from pipeline.readers.skeleton_map import load_skeleton_maps
from stages import check_skeleton
from tests.conftest import ROOT

SHIPPED = ROOT / "conf" / "skeletons" / "cmu_3dsmax.yaml"


def _map(**changes: object) -> dict:
    data = yaml.safe_load(SHIPPED.read_text())
    data["name"] = "my_studio"
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return data


def _spine(value: object) -> dict:
    data = _map()
    data["joints"]["spine3"] = value
    return data


def _joints(**changes: object) -> dict:
    data = _map()
    for joint, value in changes.items():
        if value is None:
            data["joints"].pop(joint)
        else:
            data["joints"][joint] = value
    return data


BAD_MAPS = [
    (_map(unit_to_metres=0.01), "unknown skeleton map keys \\['unit_to_metres'\\]; known: \\['name', 'format'"),
    (_map(format=None), "lacks \\['format'\\]"),
    (_map(name=None), "lacks \\['name'\\]"),
    (_joints(right_wrist=None), "lacks SMPL joints \\['right_wrist'\\]"),
    (_map(fps=0), "fps must be positive"),
    (_map(fps="fast"), "fps must be a finite number, not 'fast'"),
    (_joints(left_foot={"joint": "LeftToe", "offset": [0, float("nan"), 1]}), "three finite numbers"),
    (_map(sole={"min_stance_frames": 2.5}), "sole.min_stance_frames must be a whole number"),
    (_joints(spine3={1: 0.5, "Neck": 0.5}), "spine3 mixes .*joint names must be text"),
    (_map(format="BVH"), "format must be one of \\['bvh', 'asf_amc', 'joint_array'\\], not 'BVH'"),
    (_map(units_to_metres="cm"), "units_to_metres must be a finite number, not 'cm'"),
    (_map(units_to_metres=0), "units_to_metres must be positive"),
    (_map(joints=["Hips"]), "joints must be a mapping"),
    (_spine(None), "spine3 must be a joint name, a mix"),
    (_spine({"Chest2": float("nan"), "Neck": 0.5}), "the weight of Chest2 in spine3 must be a finite number"),
    (_map(sole={"ankle_heigth": 0.09}), "sole must be a mapping of \\['ankle_height'"),
    (_map(sole={"ankle_height": -0.09}), "sole.ankle_height must be at least 0"),
    (_map(match="Hips"), "match must be a list of joint names"),
    (_map(hierarchy=["Hips"]), "hierarchy must be a mapping"),
    (["name", "my_studio"], "a skeleton map is a YAML mapping .* not a list"),
    (None, "not an empty file"),
]


@pytest.mark.parametrize("data,match", BAD_MAPS, ids=[m[:40] for _, m in BAD_MAPS])
def test_a_bad_skeleton_map_is_refused_naming_the_file_and_the_key(tmp_path, data, match):
    path = tmp_path / "my_studio.yaml"
    path.write_text("" if data is None else yaml.safe_dump(data))
    with pytest.raises(ValueError, match=match) as err:
        load_skeleton_maps([tmp_path])
    assert str(err.value).startswith(f"{path}: ")


def test_a_number_yaml_reads_as_text_counts_and_a_key_given_twice_is_refused(tmp_path):
    """YAML reads an unquoted ``1e-2`` as text: it is still the number. A key given twice in one
    mapping (a mix naming a joint twice) would keep its last value: refused with its line."""
    path = tmp_path / "my_studio.yaml"
    path.write_text(yaml.safe_dump(_map()).replace("units_to_metres: 0.056444", "units_to_metres: 1e-2"))
    assert "units_to_metres: 1e-2" in path.read_text()
    assert load_skeleton_maps([tmp_path])["my_studio"].units_to_metres == 0.01
    text = yaml.safe_dump(_map()).replace("    Chest2: 0.67\n", "    Chest2: 0.67\n    Neck: 0.1\n", 1)
    assert text.count("Neck: ") >= 2
    path.write_text(text)
    with pytest.raises(ValueError, match="key 'Neck' is given twice(?s:.*)line"):
        load_skeleton_maps([tmp_path])


def test_a_joint_array_layout_that_names_a_column_twice_is_refused(tmp_path):
    data = yaml.safe_load((ROOT / "conf" / "skeletons" / "smpl22.yaml").read_text())
    data["joint_names"] = data["joint_names"][:-1] + [data["joint_names"][0]]
    (tmp_path / "layout.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=f"joint_names names \\['{data['joint_names'][0]}'\\] more than once"):
        load_skeleton_maps([tmp_path])


def test_map_folders_a_user_gets_wrong(tmp_path):
    """A YAML syntax error names the file and line; two maps of one name in one folder name both
    files; a folder that does not exist is an error, not an empty folder; .yml files count."""
    (tmp_path / "broken.yaml").write_text("name: my_studio\njoints: {pelvis: Hips\n")
    with pytest.raises(ValueError, match=re.escape(f"{tmp_path / 'broken.yaml'}: not a readable YAML") + "(?s:.*)line 2"):
        load_skeleton_maps([tmp_path])
    (tmp_path / "broken.yaml").unlink()
    (tmp_path / "a_mine.yaml").write_text(yaml.safe_dump(_map(name="cmu_3dsmax")))
    (tmp_path / "b_other.yml").write_text(yaml.safe_dump(_map(name="cmu_3dsmax")))
    with pytest.raises(ValueError, match="b_other.yml: skeleton map name 'cmu_3dsmax' is also the name of .*a_mine.yaml"):
        load_skeleton_maps([tmp_path])
    with pytest.raises(FileNotFoundError, match="skeleton map directory .*no_such_folder does not exist"):
        load_skeleton_maps([ROOT / "conf" / "skeletons", tmp_path / "no_such_folder"])


@pytest.mark.parametrize("read,match", [
    ({"skeleton_map": "auto"}, "read must be a mapping with a reader"),
    ("bvh", "read must be a mapping with a reader"),
    ({"reader": "bvhh"}, "unknown reader 'bvhh'"),
    ({"reader": "joint_array", "skeleton_map": "smpl22", "fsp": 20}, "reader joint_array takes \\['skeleton_map', 'fps'\\], not \\['fsp'\\]"),
    ({"reader": "bvh", "up_axis": "y"}, "reader bvh takes \\['skeleton_map', 'fps'\\], not \\['up_axis'\\]"),
    ({"reader": "bvh", "fps": "120"}, "fps must be a positive number"),
    ({"reader": "joint_array", "skeleton_map": "smpl22", "fps": "20"}, "fps must be a positive number"),
    ({"reader": "smpl_params", "up_axis": "x"}, "up_axis must be y or z"),
    ({"reader": "joint_array", "skeleton_map": "smpl22", "fps": 0}, "fps must be a positive number"),
    ({"reader": "joint_array", "skeleton_map": "smpl22", "fps": float("inf")}, "fps must be a positive number"),
    ({"reader": "asf_amc", "up_axis": "y"}, "reader asf_amc takes \\['skeleton_map', 'fps'\\], not \\['up_axis'\\]"),
    ({"reader": "smpl_params", "skeleton_map": "auto"}, "reader smpl_params takes \\['fps', 'up_axis'\\]"),
    ({"reader": ["bvh"]}, "unknown reader \\['bvh'\\]"),
])
def test_a_bad_catalog_read_entry_is_refused_naming_the_entry(read, match):
    with pytest.raises(ValueError, match=f"catalog entry 'my_mocap': {match}"):
        read_settings("my_mocap", read)


def test_check_skeleton_takes_overrides_after_its_options(tmp_path, motions_dir, capsys):
    """The README's layout: options, then Hydra overrides (a user's map folder)."""
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "my_studio.yaml").write_text(yaml.safe_dump(_map()))
    clip = motions_dir / "cmu_bvh" / "131_01.bvh"
    status = check_skeleton.main([str(clip), "--map", "my_studio", "--out", str(tmp_path / "out"),
                                  f"ingest.skeleton_map_dirs=[{ROOT / 'conf' / 'skeletons'},{tmp_path / 'maps'}]"])
    assert status == 0 and "1 of 1 clips pass" in capsys.readouterr().out
    assert any(Path(tmp_path / "out").iterdir())


@pytest.mark.parametrize("read,match", [
    ("reader=bvh,skeleton_map=nope", "unknown skeleton_map 'nope'"),
    ("reader=bvh,skeleton_map=smpl22", "skeleton_map 'smpl22' is a joint_array map, not one for reader bvh"),
    ("reader=joint_array,skeleton_map=auto", "joint arrays need a named skeleton_map with joint_names"),
])
def test_a_catalog_entry_s_skeleton_map_must_fit_its_reader(tmp_path, motions_dir, read, match):
    from pipeline.config import compose
    from pipeline.readers.shards import ingest_tasks

    settings = dict(item.split("=") for item in read.split(","))
    cfg = compose(["dataset=shared", f"+sources.mine.path={motions_dir / 'cmu_bvh'}", "+sources.mine.format=bvh",
                   "+sources.mine.license=test"] + [f"+sources.mine.read.{k}={v}" for k, v in settings.items()])
    with pytest.raises(ValueError, match=f"catalog entry 'mine': {match}"):
        ingest_tasks(cfg, "mine", tmp_path, tmp_path / "checks")


def test_check_skeleton_names_a_path_that_does_not_exist(tmp_path):
    with pytest.raises(SystemExit, match="no_such.bvh does not exist"):
        check_skeleton.main([str(tmp_path / "no_such.bvh")])
