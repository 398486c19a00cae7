"""Bad input: a clear error naming the file and the problem; the rest goes on; all recorded."""

import numpy as np
import pytest

from pipeline.errors import InputError
from pipeline.io import schema
from pipeline.io.parquet import read_table
from pipeline.io.tables import table_to_motions
from pipeline.readers.asf_amc import read_amc, read_asf
from pipeline.readers.positional import read_amc_motion, read_bvh_motion, read_joint_array_motion
from pipeline.readers.options import ReadOptions
from pipeline.readers.smpl_params import read_smpl_params_motion
from pipeline.readers.shards import IngestTask, ingest_shard


@pytest.fixture()
def bvh_text(motions_dir):
    return (motions_dir / "cmu_bvh" / "131_01.bvh").read_text()


def _raises(fn, path, match):
    with pytest.raises(InputError, match=match) as err:
        fn()
    assert err.value.path == str(path) and str(path) in str(err.value)


def test_truncated_bvh(tmp_path, options, bvh_text):
    path = tmp_path / "cut.bvh"
    path.write_text(bvh_text[: len(bvh_text) * 2 // 3])
    _raises(lambda: read_bvh_motion(path, "cut", options), path, "truncated")


def test_malformed_bvh(tmp_path, options, bvh_text):
    path = tmp_path / "bad.bvh"
    path.write_text(bvh_text.replace("-5.4029", "oops", 1))
    _raises(lambda: read_bvh_motion(path, "bad", options), path, "non-numeric")
    path.write_text(bvh_text.replace("HIERARCHY", "HIERARCHIE", 1))
    _raises(lambda: read_bvh_motion(path, "bad", options), path, "not a BVH")
    path.write_bytes(b"\xff\xfe\x00binary")
    _raises(lambda: read_bvh_motion(path, "bad", options), path, "not a text file")


@pytest.mark.parametrize("frame_time,match", [("0.5", "unsupported frame rate 2 Hz"),
                                              ("0", "unsupported frame time")])
def test_unsupported_frame_rate(tmp_path, options, bvh_text, frame_time, match):
    path = tmp_path / "slow.bvh"
    path.write_text(bvh_text.replace("Frame Time: .0083333", f"Frame Time: {frame_time}"))
    _raises(lambda: read_bvh_motion(path, "slow", options), path, match)


def test_single_frame_and_empty_bvh(tmp_path, options, bvh_text):
    head, _, data = bvh_text.partition("Frame Time: .0083333")
    one = tmp_path / "one.bvh"
    one.write_text(head.replace("Frames: 994", "Frames: 1") + "Frame Time: .0083333\n"
                   + data.strip().splitlines()[0] + "\n")
    _raises(lambda: read_bvh_motion(one, "one", options), one, r"1 frame\(s\) at 120 Hz")
    empty = tmp_path / "empty.bvh"
    empty.write_text(head.replace("Frames: 994", "Frames: 0") + "Frame Time: .0083333\n")
    _raises(lambda: read_bvh_motion(empty, "empty", options), empty, "0 frame")


def test_bvh_structure_errors_name_the_line(tmp_path, options, bvh_text):
    path = tmp_path / "odd.bvh"
    path.write_text(bvh_text.replace("CHANNELS 6", "CHANNELS six", 1))
    _raises(lambda: read_bvh_motion(path, "odd", options), path, "line 5: malformed CHANNELS six")
    named = ReadOptions(skeleton_maps=options.skeleton_maps, skeleton_map="cmu_3dsmax")
    for old, new, auto in [
        ("lowerneck", "Neck", "matches; several joints share the names {shared}, which the maps use: rename them "
                              "in the file"),  # Neck twice: the map would match but for it
        ("RightHip", "LeftHip", "matches; add a YAML map \\(see conf/skeletons/\\); several joints share the names "
                                "{shared}, which the maps use$"),  # and no RightHip: no map would match
    ]:
        path.write_text(bvh_text.replace(f"JOINT {old}", f"JOINT {new}", 1))
        lines = [k + 1 for k, line in enumerate(path.read_text().splitlines()) if line.split() == ["JOINT", new]]
        shared = rf"'{new}' \(lines {lines[0]} and {lines[1]}\)"
        assert len(lines) == 2
        _raises(lambda: read_bvh_motion(path, "odd", options), path, auto.format(shared=shared))
        _raises(lambda: read_bvh_motion(path, "odd", named), path,
                rf"skeleton map 'cmu_3dsmax' uses joint names that several joints of the file share: {shared}")


def test_bvh_joint_names_shared_by_joints_no_map_uses_read_as_the_original(tmp_path, options, motions_dir,
                                                                            bvh_text):
    """The right hand's finger and thumb joints named as the left hand's (a mirrored copy an
    exporter did not rename): the map uses neither, so the file reads as the original; the
    shared names are recorded with the lines that define them."""
    from pipeline.readers.bvh import read_bvh

    path = tmp_path / "131_01.bvh"
    path.write_text(bvh_text.replace("JOINT RFingers", "JOINT LFingers").replace("JOINT RThumb", "JOINT LThumb"))
    parsed = read_bvh(path)
    lines = {name: tuple(k + 1 for k, line in enumerate(path.read_text().splitlines()) if line.split() == ["JOINT", name])
             for name in ("LFingers", "LThumb")}
    assert parsed.ambiguous == lines and all(len(v) == 2 for v in lines.values())
    assert {f"{name} (line {n})" for name, found in lines.items() for n in found} <= set(parsed.names)
    assert len(set(parsed.names)) == len(parsed.names) and not {"LFingers", "LThumb"} & set(parsed.names)
    clash = tmp_path / "clash.bvh"  # another joint already holds a name the shared ones would get
    clash.write_text(path.read_text().replace("JOINT lhand", f"JOINT LFingers (line {lines['LFingers'][1]})"))
    _raises(lambda: read_bvh_motion(clash, "clash", options), clash, "repeats another joint's name")
    got = read_bvh_motion(path, "131_01", options)
    expected = read_bvh_motion(motions_dir / "cmu_bvh" / "131_01.bvh", "131_01", options)
    assert np.array_equal(got.joints, expected.joints)


def test_a_byte_order_mark_and_blank_lines_do_not_change_a_bvh(tmp_path, options, motions_dir, bvh_text):
    """A UTF-8 byte-order mark (Windows tools write one), blank lines before HIERARCHY and
    several after MOTION: the same motion as the file as recorded."""
    path = tmp_path / "131_01.bvh"
    path.write_text("\n\n" + bvh_text.replace("MOTION\n", "MOTION\n\n\n\n\n", 1), encoding="utf-8-sig")
    assert path.read_bytes().startswith(b"\xef\xbb\xbf")
    got = read_bvh_motion(path, "131_01", options)
    expected = read_bvh_motion(motions_dir / "cmu_bvh" / "131_01.bvh", "131_01", options)
    assert np.array_equal(got.joints, expected.joints)


def _asf_case(tmp_path, motions_dir, asf_text: str, amc_text: str | None = None):
    (tmp_path / "02.asf").write_text(asf_text)
    amc = tmp_path / "02_01.amc"
    amc.write_text(amc_text or (motions_dir / "cmu_asfamc" / "02_01.amc").read_text())
    return amc


def test_asf_skeletons_the_reader_cannot_follow_are_refused(tmp_path, motions_dir, options):
    """Bone translation and length dofs (valid Acclaim, not read here), a bone under two parents,
    a bone defined twice, and an AMC whose angle unit contradicts its ASF: refused with the reason,
    never read into a wrong motion."""
    asf = (motions_dir / "cmu_asfamc" / "02.asf").read_text()
    amc = (motions_dir / "cmu_asfamc" / "02_01.amc").read_text()
    start = asf.index("name ltibia")
    dof = asf.index("dof rx", start)
    cases = [
        (asf[:dof] + "dof rx l" + asf[dof + len("dof rx"):], None, r"bone 'ltibia' has dofs \['l'\]"),
        (asf[:dof] + "dof tx rx" + asf[dof + len("dof rx"):], None, r"bone 'ltibia' has dofs \['tx'\]"),
        (asf.replace("lfoot ltoes", "lfoot ltoes\n    rfoot ltoes", 1), None,
         "bone 'ltoes' under two parents \\('lfoot' and 'rfoot'\\)"),
        (asf.replace("lfoot ltoes", "lfoot ltoes root", 1), None, "hierarchy lists root as a child of 'lfoot'"),
        (asf.replace("order TX TY TZ RX RY RZ", "order TX TY TZ RX RY RZ L", 1), None, r"root order has \['l'\]"),
        (asf.replace("name rtibia", "name ltibia", 1), None, "bone 'ltibia' is defined twice"),
        (asf, amc.replace(":DEGREES", ":RADIANS", 1), "AMC declares angles in radians, its ASF in degrees"),
    ]
    for asf_text, amc_text, match in cases:
        path = _asf_case(tmp_path, motions_dir, asf_text, amc_text)
        where = tmp_path / "02.asf" if amc_text is None else path
        _raises(lambda: read_amc_motion(path, "02_01", options), where, match)


def test_asf_commas_and_bone_names_beyond_identifiers_read_as_the_original(tmp_path, motions_dir):
    """Commas between values (the Acclaim format allows them) and a bone name with a hyphen:
    the same bones in the same places as the shared files."""
    folder = motions_dir / "cmu_asfamc"
    asf, amc = (folder / "02.asf").read_text(), (folder / "02_01.amc").read_text()
    commas = "\n".join(line[:line.index("direction")] + "direction " + ", ".join(line.split()[1:])
                       if line.strip().startswith("direction") else line for line in asf.splitlines())
    path = _asf_case(tmp_path, motions_dir, commas.replace("lfemur", "l-femur"), amc.replace("lfemur", "l-femur"))
    got = read_amc(path, read_asf(tmp_path / "02.asf"), 120.0)
    expected = read_amc(folder / "02_01.amc", read_asf(folder / "02.asf"), 120.0)
    assert ", " in commas and got.names == tuple(n.replace("lfemur", "l-femur") for n in expected.names)
    assert np.array_equal(got.positions, expected.positions)


def test_truncated_and_malformed_amc(tmp_path, motions_dir, options):
    (tmp_path / "02.asf").write_bytes((motions_dir / "cmu_asfamc" / "02.asf").read_bytes())
    text = (motions_dir / "cmu_asfamc" / "02_01.amc").read_text()
    cut = tmp_path / "02_01.amc"
    cut.write_text("\n".join(text.splitlines()[:500]) + "\n")
    _raises(lambda: read_amc_motion(cut, "cut", options), cut, "truncated")
    odd = tmp_path / "02_02.amc"
    odd.write_text(text.replace("lfemur", "lfemurx", 1))
    _raises(lambda: read_amc_motion(odd, "odd", options), odd, "lfemurx")
    lonely = tmp_path / "lonely" / "77_01.amc"
    lonely.parent.mkdir()
    lonely.write_text(text)
    _raises(lambda: read_amc_motion(lonely, "x", options), lonely, "no ASF skeleton")


def test_nan_frames_and_wrong_shapes(tmp_path, motions_dir, skeleton_maps):
    joints = np.load(motions_dir / "humanml3d" / "new_joints_012314.npy")
    joints[40, 3, 1] = np.nan
    path = tmp_path / "nan.npy"
    np.save(path, joints)
    opts = ReadOptions(skeleton_maps=skeleton_maps, skeleton_map="smpl22")
    _raises(lambda: read_joint_array_motion(path, "nan", opts), path, "NaN.*frame 40")
    np.save(path, joints[:, :, :2])
    _raises(lambda: read_joint_array_motion(path, "flat", opts), path, "shape")
    path.write_bytes(b"not a numpy file")
    _raises(lambda: read_joint_array_motion(path, "junk", opts), path, "not a readable")


def test_smpl_params_nan_zero_length_and_corrupt_npz(tmp_path, motions_dir, options):
    kick = np.load(motions_dir / "phuma_smplx" / "kick.npy")
    nan = kick.copy()
    nan[7, 10] = np.nan
    path = tmp_path / "nan.npy"
    np.save(path, nan)
    _raises(lambda: read_smpl_params_motion(path, "nan", options), path, "NaN.*frame 7")
    np.save(path, kick[:0])
    _raises(lambda: read_smpl_params_motion(path, "empty", options), path, r"0 frame\(s\) at 30 Hz")
    npz = tmp_path / "broken.npz"
    npz.write_bytes(b"PK\x03\x04 truncated zip")
    _raises(lambda: read_smpl_params_motion(npz, "broken", options), npz, "not a readable")
    np.savez(npz, poses=np.zeros((10, 66)))
    _raises(lambda: read_smpl_params_motion(npz, "notrans", options), npz, "lacks \\['trans'\\]")


def test_array_files_that_are_not_what_they_seem(tmp_path, motions_dir, skeleton_maps, options):
    """An empty file, an archive named .npy, a complex array, and a corrupted compressed
    archive: each an InputError naming the file, never numpy's or zlib's own exception."""
    opts = ReadOptions(skeleton_maps=skeleton_maps, skeleton_map="smpl22")
    joints = np.load(motions_dir / "humanml3d" / "new_joints_012314.npy")
    path = tmp_path / "joints.npy"
    path.write_bytes(b"")
    _raises(lambda: read_joint_array_motion(path, "empty", opts), path, "not a readable .npy array")
    with open(path, "wb") as f:
        np.savez(f, a=joints)
    _raises(lambda: read_joint_array_motion(path, "zip", opts), path, "an .npz archive, not one .npy array")
    np.save(path, joints.astype(np.complex64))
    _raises(lambda: read_joint_array_motion(path, "complex", opts), path, "complex array")
    np.save(path, joints)
    zero = ReadOptions(skeleton_maps=skeleton_maps, skeleton_map="smpl22", fps=0.0)  # 0 Hz is a rate, not "none"
    _raises(lambda: read_joint_array_motion(path, "zero", zero), path, "unsupported frame rate 0 Hz")
    kick = np.load(motions_dir / "phuma_smplx" / "kick.npy")
    npz = tmp_path / "kick.npz"
    np.savez_compressed(npz, poses=np.concatenate([kick[:, 3:69]] * 2, axis=1), trans=kick[:, 0:3],
                        mocap_framerate=np.array(30.0))
    data = bytearray(npz.read_bytes())
    data[100:116] = bytes(16)  # inside the first member's deflate stream
    npz.write_bytes(bytes(data))
    _raises(lambda: read_smpl_params_motion(npz, "corrupt", options), npz, "not a readable array file")
    np.savez(npz, poses=np.zeros((10, 66)), trans=np.zeros((10, 3)), mocap_framerate=np.array([30.0, 60.0]))
    _raises(lambda: read_smpl_params_motion(npz, "rates", options), npz, "mocap_framerate holds 2 values")
    np.savez(npz, poses=np.zeros((10, 66)), trans=np.zeros((10, 3)), mocap_framerate=30.0,
             betas=np.arange(20.0).reshape(2, 10))
    _raises(lambda: read_smpl_params_motion(npz, "betas", options), npz, "betas have shape \\(2, 10\\)")


def test_ingest_goes_on_and_records_every_rejection(tmp_path, motions_dir, options, bvh_text):
    good = motions_dir / "cmu_bvh" / "131_03.bvh"
    cut = tmp_path / "cut.bvh"
    cut.write_text(bvh_text[:5000])
    odd = tmp_path / "odd.bvh"
    odd.write_text(bvh_text.replace("LeftKnee", "Knee_L"))
    task = IngestTask(shard=0, out_path=str(tmp_path / "out" / "part-00000.parquet"),
                      checks_path=str(tmp_path / "checks" / "part-00000.parquet"), reader="bvh",
                      files=((str(cut), "cut"), (str(good), "good"), (str(odd), "odd")),
                      options=options)
    result = ingest_shard(task)
    assert result.clips == 1
    assert [(r["source_file"], r["error_type"]) for r in result.rejects] == [
        (str(cut), "InputError"), (str(odd), "InputError")]
    assert "truncated" in result.rejects[0]["problem"] and "Knee_L" in result.rejects[1]["problem"]
    written = table_to_motions(read_table(task.out_path, schema.HUMAN_MOTION))
    assert [m.clip_id for m in written] == ["good"]
    checks = read_table(task.checks_path, schema.SKELETON_CHECKS).to_pandas()
    assert set(checks.clip_id) == {"good"} and {"units", "pelvis", "left_right", "lead_in"} <= set(checks.check)
    assert (checks.severity != "refuse").all()


@pytest.mark.parametrize("change, problem", [
    ({"units_to_metres": 0.056444 / 100}, "multiply units_to_metres by 100"),
    ({"up_axis": "z"}, "up axis is wrong"),
    ({"swap": True}, "left and right look swapped"),
])
def test_a_skeleton_map_that_cannot_be_retargeted_is_refused_with_the_fix(tmp_path, options, motions_dir, change, problem):
    """Units off by 100x, the wrong up axis, left and right swapped: refused, naming the fix."""
    import dataclasses

    base = options.skeleton_maps["cmu_3dsmax"]
    joints = base.joints
    if change.pop("swap", False):
        flip = {name: name.replace("left", "LEFT").replace("right", "left").replace("LEFT", "right") for name in joints}
        joints = {flip[name]: mix for name, mix in joints.items()}
    broken = dataclasses.replace(base, joints=joints, **change)
    opts = dataclasses.replace(options, skeleton_map="cmu_3dsmax", skeleton_maps={**options.skeleton_maps, "cmu_3dsmax": broken})
    path = motions_dir / "cmu_bvh" / "131_01.bvh"
    _raises(lambda: read_bvh_motion(path, "131_01", opts), path, problem)


def _frame_defects():
    """(name, change of frame 11's bone lines (after its number line), the error it must give:
    ``{first}``/``{last}`` the first/last bone frame 11 lists, ``{next}`` the first of frame 12)."""
    def short(line: str) -> str:
        return " ".join(line.split()[:-1])

    return [
        ("a bone left out", lambda bones: bones[1:], "frame 11 does not list bone '{first}' \\(frame 12 does\\)"),
        ("a bone twice", lambda bones: bones + bones[:1], "frame 11 lists bone '{first}' twice"),
        ("a value short", lambda bones: [short(bones[0])] + bones[1:],
         "frame 11: bone '{first}' has {first_short} values?, its dofs take {first_full}"),
        ("the last bone a value short", lambda bones: bones[:-1] + [short(bones[-1])],
         "frame 11 lists bone '{next}' twice \\(or a bone line before it is short of values\\)"),
        ("values before any bone", lambda bones: ["0.5 0.25"] + bones,
         "frame 11: values '0.5 0.25' before any bone name"),
        ("a value alone after the last bone", lambda bones: bones + ["5"],
         "AMC frame numbers are not consecutive: frame 5 follows frame 11 \\(or a value stands alone on a line "
         "after the bone '{last}' has its {last_full} values?\\)"),
        ("no bones", lambda bones: [], "frame 11 lists no bones"),
        ("a bone only frame 11 lists", lambda bones: bones + ["lhipjoint"],
         "frame 1 does not list bone 'lhipjoint' \\(frame 11 does\\)"),
    ]


@pytest.mark.parametrize("shuffled", [False, True], ids=["file order", "shuffled"])
@pytest.mark.parametrize("defect", _frame_defects(), ids=lambda d: d[0])
def test_an_amc_frame_that_breaks_the_bone_lines_is_refused_naming_it(tmp_path, motions_dir, options, defect,
                                                                      shuffled):
    """Bones may come in any order within a frame, but each frame must list every bone of the
    first frame once with its dofs' count of values, and nothing else: a real trial with frame 11
    changed is refused, naming the frame and the bone, whether its frames keep the file's bone
    order or not."""
    from tests.test_readers_asf_amc import amc_frames, shuffled_amc

    folder = motions_dir / "cmu_asfamc"
    (tmp_path / "02.asf").write_bytes((folder / "02.asf").read_bytes())
    text = (folder / "02_01.amc").read_text()
    header, frames = amc_frames("\n".join(shuffled_amc(text)) if shuffled else text)
    _, change, match = defect
    first, last = frames[10][1].split(), frames[10][-1].split()
    frames[10] = frames[10][:1] + change(frames[10][1:])
    path = tmp_path / "02_01.amc"
    path.write_text("\n".join(header + [line for frame in frames for line in frame]) + "\n")
    match = match.format(first=first[0], first_short=len(first) - 2, first_full=len(first) - 1, last=last[0],
                         last_full=len(last) - 1, next=frames[11][1].split()[0])
    _raises(lambda: read_amc_motion(path, "02_01", options), path, match)


def test_an_amc_whose_frames_all_list_a_bone_twice_is_refused(tmp_path, motions_dir, options):
    """Every frame listing a bone twice (in the same order: the one-grid read): refused, not read
    with the second line's values."""
    folder = motions_dir / "cmu_asfamc"
    (tmp_path / "02.asf").write_bytes((folder / "02.asf").read_bytes())
    lines = (folder / "02_01.amc").read_text().splitlines()
    path = tmp_path / "02_01.amc"
    path.write_text("\n".join(line for ln in lines for line in ([ln, ln] if ln.startswith("lfemur ") else [ln])))
    _raises(lambda: read_amc_motion(path, "02_01", options), path, "frame 1 lists bone 'lfemur' twice")


def test_a_named_map_reads_a_bvh_whose_shared_name_only_identifies_the_dialect(tmp_path, options, motions_dir):
    """``LHipJoint`` twice (the right hip's named as the left's) on a MotionBuilder CMU clip: the
    map's ``match`` holds it, so ``auto`` cannot pick the map, but the map named outright needs
    no such joint and reads the file as the original."""
    original = motions_dir / "cmu_bvh" / "01_01.bvh"
    path = tmp_path / "01_01.bvh"
    path.write_text(original.read_text().replace("JOINT RHipJoint", "JOINT LHipJoint"))
    named = ReadOptions(skeleton_maps=options.skeleton_maps, skeleton_map="cmu_motionbuilder")
    assert "LHipJoint" in named.skeleton_maps["cmu_motionbuilder"].match
    assert "LHipJoint" not in named.skeleton_maps["cmu_motionbuilder"].source_joints
    _raises(lambda: read_bvh_motion(path, "01_01", options), path, "several joints share the names 'LHipJoint'")
    got = read_bvh_motion(path, "01_01", named)
    assert np.array_equal(got.joints, read_bvh_motion(original, "01_01", named).joints)
