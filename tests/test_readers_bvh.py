import dataclasses
import re

import numpy as np
import pytest
import yaml

from pipeline.errors import InputError
from pipeline.readers.bvh import read_bvh
from pipeline.readers.options import ReadOptions
from pipeline.readers.positional import read_bvh_motion
from pipeline.readers.skeleton_map import choose_skeleton_map, load_skeleton_maps
from pipeline.skeleton import JOINT_INDEX as J
from tests.conftest import ROOT

CMU = [("131_01", "cmu_3dsmax"), ("131_02", "cmu_3dsmax"), ("131_03", "cmu_3dsmax"),
       ("01_01", "cmu_motionbuilder"), ("12_01", "cmu_motionbuilder")]


def _length(j, a, b):
    return np.linalg.norm(j[:, J[a]] - j[:, J[b]], axis=-1)


def check_plausible_human(m):
    """Shared sanity checks of a canonical clip: Z-up, metres, left is left, rigid bones."""
    j = m.joints
    assert j.shape[1:] == (22, 3) and m.foot_points.shape[1:] == (4, 22, 3)
    assert np.mean(j[:, J["neck"], 2] > j[:, J["pelvis"], 2]) > 0.6  # Z is up
    left = j[:, J["left_hip"]] - j[:, J["right_hip"]]
    forward = np.cross(left, [0.0, 0.0, 1.0])  # left x up = forward in a right-handed Z-up frame
    for side in ("left", "right"):
        ankle_z = j[:, J[f"{side}_ankle"], 2]
        planted = ankle_z <= np.percentile(ankle_z, 30)  # stance frames: the foot is near flat
        toe = j[:, J[f"{side}_foot"]] - j[:, J[f"{side}_ankle"]]
        assert np.mean(np.sum(toe * forward, -1)[planted] > 0) > 0.9  # toes ahead: not mirrored
        thigh = _length(j, f"{side}_knee", f"{side}_hip")
        assert thigh.std() < 0.003 and 0.3 < thigh.mean() < 0.55  # metres, rigid
    size = sum(_length(j, a, b).mean() for a, b in [("left_ankle", "left_knee"), ("left_knee", "left_hip"),
               ("left_hip", "pelvis"), ("pelvis", "neck"), ("neck", "head")])
    assert 1.1 < size < 1.9  # ankle-to-head chain of an adult, in metres


@pytest.mark.parametrize("name,dialect", CMU)
def test_cmu_bvh_dialects_are_detected_and_read(motions_dir, options, name, dialect):
    path = motions_dir / "cmu_bvh" / f"{name}.bvh"
    raw = read_bvh(path)
    assert raw.fps == 120.0  # "Frame Time: .0083333" is 120 Hz (frame_rate)
    chosen, names = choose_skeleton_map(raw.names, options.skeleton_maps, "auto", "bvh", str(path))
    assert chosen.name == dialect and names == raw.names
    m = read_bvh_motion(path, name, options)
    assert m.fps == 30.0 and m.source_fps == 120.0
    # CMU's MotionBuilder-dialect files open on one T-pose frame, which ingest cuts off
    lead_in = {f.check: f for f in m.checks}["lead_in"]
    trimmed = round(lead_in.value * raw.fps)  # source frames
    assert (lead_in.severity == "calibrated") == (dialect == "cmu_motionbuilder") and trimmed == (dialect == "cmu_motionbuilder")
    assert m.num_frames == (raw.data.shape[0] - trimmed - 1) // 4 + 1
    check_plausible_human(m)


def test_a_source_fps_replaces_the_frame_time_of_every_bvh(motions_dir, options):
    """An exporter that wrote a wrong ``Frame Time``: the catalog's ``fps`` for a BVH source is
    the files' rate. The same 120 Hz CMU clip read as 60 Hz lasts twice as long, at the same
    poses: canonical frame k of the 60 Hz reading is source frame 2k, the 120 Hz reading's
    canonical frame k/2 (even k; the resampling's low-pass differs, so the poses agree to
    within millimetres, far less than the clip moves in half a second)."""
    from pipeline.readers.shards import read_settings

    path = motions_dir / "cmu_bvh" / "131_01.bvh"
    as_written = read_bvh_motion(path, "131_01", options)
    as_60 = read_bvh_motion(path, "131_01", dataclasses.replace(options, fps=60.0))
    assert (as_written.source_fps, as_60.source_fps) == (120.0, 60.0)
    assert abs(as_60.num_frames - 2 * as_written.num_frames) <= 2
    same = as_60.joints[: 2 * as_written.num_frames - 1 : 2]  # source frames 0, 4, 8, ... of both
    count = min(len(same), as_written.num_frames)
    gap = np.linalg.norm(same[:count] - as_written.joints[:count], axis=-1)
    moved = np.linalg.norm(as_60.joints[15:] - as_60.joints[:-15], axis=-1)  # half a second at 30 fps
    assert np.median(gap) < 0.001 and gap.max() < 0.01 < np.median(moved)
    assert read_settings("my_mocap", {"reader": "bvh", "fps": 60}) == {"reader": "bvh", "fps": 60}


def test_mixed_crlf_file_reads_like_lf(motions_dir, options, tmp_path):
    source = motions_dir / "cmu_bvh" / "12_01.bvh"
    assert b"\r\n" in source.read_bytes()
    lf = tmp_path / "12_01.bvh"
    lf.write_bytes(source.read_bytes().replace(b"\r\n", b"\n"))
    a = read_bvh_motion(source, "a", options)
    b = read_bvh_motion(lf, "b", options)
    assert np.array_equal(a.joints, b.joints)



def test_motion_values_are_every_token_as_python_reads_it_in_every_layout(motions_dir, tmp_path):
    """The motion block of a real file, as written (one frame per line), with its frames wrapped
    over two lines, with tabs and a 'nan' token, and truncated: the values are each token's
    ``float``, in order, or the truncation is refused with the counts."""
    source = motions_dir / "cmu_bvh" / "131_03.bvh"
    text = source.read_text()
    head, motion = text.split("Frame Time:", 1)
    frame_time, *rows = motion.splitlines()
    rows = [r for r in rows if r.strip()]
    expected = np.array([[float(t) for t in r.split()] for r in rows])
    assert np.array_equal(read_bvh(source).data, expected)

    def written(name: str, lines: list[str]) -> np.ndarray:
        path = tmp_path / name
        path.write_text(head + "Frame Time:" + frame_time + "\n" + "\n".join(lines) + "\n")
        return read_bvh(path).data

    half = len(rows[0].split()) // 2
    wrapped = [part for r in rows for part in (" ".join(r.split()[:half]), " ".join(r.split()[half:]))]
    assert np.array_equal(written("wrapped.bvh", wrapped), expected)
    odd = ["\t".join(r.split()) + "  " for r in rows]
    odd[5] = "\t".join(t if k != 3 else "nan" for k, t in enumerate(rows[5].split()))
    got = written("odd.bvh", odd)
    assert np.isnan(got[5, 3]) and np.array_equal(np.delete(got, 5, 0), np.delete(expected, 5, 0))
    truncated = rows[:-1] + [" ".join(rows[-1].split()[:10])]
    with pytest.raises(InputError, match=r"holds [0-9.]+ frames of 96 channels, header says"):
        written("cut.bvh", truncated)

def test_braces_anywhere_on_a_line_and_utf16_read_like_the_original(motions_dir, options, tmp_path):
    """Exporters that open a joint's brace on the joint's line (``ROOT Hips {``, ``JOINT
    LeftUpLeg{``), write an End Site on one line (``End Site { OFFSET 0 5 0 }``) or two closing
    braces on one line, and Windows tools that write UTF-16 with a byte-order mark (either byte
    order), give the same motion as the CMU file they were made from; a brace out of place is
    refused with its line."""
    source = motions_dir / "cmu_bvh" / "131_03.bvh"
    text = source.read_text()
    joined = re.sub(r"(ROOT|JOINT)([^\n]*?)\s*\n\s*\{", lambda m: f"{m.group(1)}{m.group(2)}" +
                    (" {" if m.group(1) == "ROOT" else "{"), text)
    joined = re.sub(r"End Site\s*\n\s*\{\s*\n\s*(OFFSET[^\n]*?)\s*\n\s*\}", r"End Site { \1 }", joined)
    joined = re.sub(r"\}\s*\n\s*\}", r"} }", joined, count=3)
    assert "ROOT Hips {" in joined and "JOINT LHipJoint{" in joined and "} }" in joined
    assert re.search(r"End Site \{ OFFSET [-\d. ]+ \}", joined)
    (tmp_path / "joined.bvh").write_text(joined)
    (tmp_path / "wide.bvh").write_bytes(text.encode("utf-16"))
    (tmp_path / "wide_be.bvh").write_bytes(b"\xfe\xff" + text.encode("utf-16-be"))
    reference = read_bvh(source)
    for name in ("joined", "wide", "wide_be"):
        parsed = read_bvh(tmp_path / f"{name}.bvh")
        assert parsed.names == reference.names, name
        assert all(np.array_equal(a.offset, b.offset) for a, b in zip(parsed.joints, reference.joints)), name
        assert np.array_equal(read_bvh_motion(tmp_path / f"{name}.bvh", name, options).joints,
                              read_bvh_motion(source, "a", options).joints), name
    lines = text.splitlines()
    line = next(k for k, ln in enumerate(lines) if ln.strip().startswith("CHANNELS 6"))
    lines[line] += " {"  # a brace that opens no joint
    (tmp_path / "stray.bvh").write_text("\n".join(lines))
    with pytest.raises(InputError, match=re.escape(f"line {line + 1}: '{{' without a joint")):
        read_bvh(tmp_path / "stray.bvh")


def test_namespaced_joint_names_read_through_the_plain_map(motions_dir, options, tmp_path):
    """A rig exported with an FBX/Maya namespace on every joint (``mixamorig:Hips``,
    ``Take1:Character1:Hips``) is matched without it, by ``auto`` or by the map's name, and
    reads exactly as the file without namespaces, and so does a file whose root alone has none.
    A map that spells the names with their namespace takes them as they are; a map named by the
    source is the only one asked. Names that collide without their namespaces (two
    characters in one file) are kept; names that match no map without them are refused with
    the problem of the names as read."""
    from pipeline.readers.skeleton_map import without_namespaces

    source = motions_dir / "cmu_bvh" / "12_01.bvh"
    text = source.read_text()
    reference = read_bvh_motion(source, "a", options)
    named = dataclasses.replace(options, skeleton_map="cmu_motionbuilder")
    for prefix in ("mixamorig:", "Take1:Character1:"):
        spaced = tmp_path / f"{prefix.count(':')}.bvh"
        spaced.write_text(re.sub(r"\b(ROOT|JOINT) (\w+)", lambda m: f"{m.group(1)} {prefix}{m.group(2)}", text))
        assert read_bvh(spaced).names[0] == f"{prefix}Hips"
        for opts in (options, named):
            assert np.array_equal(read_bvh_motion(spaced, "b", opts).joints, reference.joints), prefix
    assert without_namespaces(["a:Hips", "b:Hips"]) is None and without_namespaces(["Hips", "Spine"]) is None
    assert without_namespaces(["a:Hips", "Spine", "a:b:Head_end"]) == ("Hips", "Spine", "Head_end")
    names = read_bvh(tmp_path / "1.bvh").names
    base = options.skeleton_maps["cmu_motionbuilder"]
    spelled = dataclasses.replace(base, name="studio", joints={
        k: {f"mixamorig:{n}": w for n, w in mix.items()} for k, mix in base.joints.items()},
        match=tuple(f"mixamorig:{n}" for n in base.match))
    with_studio = {**options.skeleton_maps, "studio": spelled}
    chosen, read_as = choose_skeleton_map(names, with_studio, "auto", "bvh", "x")
    assert chosen.name == "studio" and read_as == names
    # a map named by the source is the only one asked, whatever other maps spell
    assert choose_skeleton_map(names, with_studio, "cmu_motionbuilder", "bvh", "x")[1][0] == "Hips"
    partly = tmp_path / "partly.bvh"  # the root without the namespace, every other joint with it
    partly.write_text(re.sub(r"\bJOINT (\w+)", r"JOINT mixamorig:\1", text))
    assert read_bvh(partly).names[:2] == ("Hips", "mixamorig:LHipJoint")
    assert np.array_equal(read_bvh_motion(partly, "c", options).joints, reference.joints)
    # where that map cannot read the file (a name it asks for is two joints'), no shipped map
    # takes the names without their namespaces instead
    thumb = dataclasses.replace(spelled, match=spelled.match + ("mixamorig:LThumb",))
    twice = tuple(n for n in names if n != "mixamorig:LThumb") + ("mixamorig:LThumb (line 10)", "mixamorig:LThumb (line 20)")
    with pytest.raises(InputError, match="share the names 'mixamorig:LThumb'"):
        choose_skeleton_map(twice, {**with_studio, "studio": thumb}, "auto", "bvh", "x", {"mixamorig:LThumb": (10, 20)})
    odd = tmp_path / "odd.bvh"
    odd.write_text(re.sub(r"\b(ROOT|JOINT) (\w+)", r"\1 rig:\2", text).replace("rig:LeftLeg", "rig:KneeOfTheLeftLeg"))
    with pytest.raises(InputError, match=r"namespaces dropped \('rig:Hips' read as 'Hips'\): unknown joint names.*"
                                         r"'KneeOfTheLeftLeg'") as err:
        read_bvh_motion(odd, "odd", options)
    assert "rig:Hips" not in err.value.problem.split("):", 1)[1]
    with pytest.raises(InputError, match=r"namespaces dropped.*joints \['LeftLeg'\] required by skeleton map "
                                         r"'cmu_motionbuilder'"):
        read_bvh_motion(odd, "odd", named)


def test_of_several_fitting_maps_auto_takes_the_most_specific(skeleton_maps):
    """Where a file's joints fit several maps, ``auto`` takes the one that asks for the most of
    them, whatever the maps' names; of equals, the first by name."""
    base = skeleton_maps["mixamo"]
    names = tuple(base.source_joints)
    maps = {"a_generic": dataclasses.replace(base, name="a_generic"),
            "z_specific": dataclasses.replace(base, name="z_specific", match=("Spine3",))}
    assert choose_skeleton_map(names + ("Spine3",), maps, "auto", "bvh", "x")[0].name == "z_specific"
    assert choose_skeleton_map(names, maps, "auto", "bvh", "x")[0].name == "a_generic"
    maps["b_equal"] = dataclasses.replace(base, name="b_equal")
    assert choose_skeleton_map(names, maps, "auto", "bvh", "x")[0].name == "a_generic"

def _as_lafan1(text: str) -> str:
    """A CMU MotionBuilder-dialect BVH rewritten as LAFAN1 writes files: LAFAN1 joint names,
    centimetres, and six channels (position + rotation) on every joint."""
    rename = {"LeftToeBase": "LeftToe", "RightToeBase": "RightToe", "Neck": "Spine2",
              "Neck1": "Neck"}
    scale = 0.056444 * 100.0
    lines = text.splitlines()
    out: list[str] = []
    channels: list[int] = []
    joint_offsets: list[list[float]] = []  # per channel line (End Sites have no CHANNELS)
    for line in lines:
        tokens = line.split()
        if tokens and tokens[0] in ("ROOT", "JOINT"):
            line = line.replace(tokens[1], rename.get(tokens[1], tokens[1]))
        if tokens and tokens[0] == "OFFSET":
            offset = [float(t) * scale for t in tokens[1:]]
            line = "OFFSET " + " ".join(f"{v:.6f}" for v in offset)
        if tokens and tokens[0] == "CHANNELS":
            channels.append(int(tokens[1]))
            joint_offsets.append(offset)
            if tokens[1] == "3":
                line = "CHANNELS 6 Xposition Yposition Zposition " + " ".join(tokens[2:])
        out.append(line)
        if tokens and tokens[0] == "MOTION":
            break
    header = len(out)
    out += lines[header:header + 2]
    for line in lines[header + 2:]:
        values = [float(v) for v in line.split()]
        row, col = [], 0
        for j, count in enumerate(channels):
            if count == 6:
                row += [v * scale for v in values[col:col + 3]] + values[col + 3:col + 6]
            else:
                row += joint_offsets[j] + values[col:col + 3]
            col += count
        out.append(" ".join(f"{v:.5f}" for v in row))
    return "\n".join(out) + "\n"


def test_lafan1_dialect_with_position_channels_and_centimetres(motions_dir, options, tmp_path):
    source = motions_dir / "cmu_bvh" / "01_01.bvh"
    text = source.read_text()
    # keep the test quick: the first 400 frames
    head, _, data = text.partition("Frame Time:")
    rows = data.splitlines()
    text = re.sub(r"Frames:\s*\d+", "Frames: 400", head) + "Frame Time:" + "\n".join(rows[:401]) + "\n"
    cmu = tmp_path / "cmu.bvh"
    cmu.write_text(text)
    lafan = tmp_path / "lafan.bvh"
    lafan.write_text(_as_lafan1(text))
    raw = read_bvh(lafan)
    assert choose_skeleton_map(raw.names, options.skeleton_maps, "auto", "bvh", "x")[0].name == "lafan1"
    a = read_bvh_motion(cmu, "cmu", options)
    b = read_bvh_motion(lafan, "lafan", options)
    same = [J[n] for n in ("pelvis", "left_hip", "right_knee", "left_ankle", "right_foot", "spine1",
                           "spine2", "neck", "head", "left_collar", "right_shoulder", "left_elbow",
                           "right_wrist")]
    assert np.abs(a.joints[:, same] - b.joints[:, same]).max() < 1e-4


def test_user_skeleton_map_needs_no_code(motions_dir, skeleton_maps, tmp_path):
    """A user's own dialect is a YAML file in a directory of their choice."""
    text = (motions_dir / "cmu_bvh" / "131_03.bvh").read_text()
    renamed = re.sub(r"\b(JOINT|ROOT) (\w+)", lambda m: f"{m.group(1)} studio_{m.group(2)}", text)
    (tmp_path / "hop.bvh").write_text(renamed)
    base = yaml.safe_load((ROOT / "conf/skeletons/cmu_3dsmax.yaml").read_text())

    def prefixed(spec):
        return f"studio_{spec}" if isinstance(spec, str) else {f"studio_{k}": v for k, v in spec.items()}

    user_dir = tmp_path / "maps"
    user_dir.mkdir()
    (user_dir / "studio.yaml").write_text(yaml.safe_dump({
        "name": "my_studio", "format": "bvh", "units_to_metres": 0.056444, "up_axis": "y",
        "sole": base["sole"], "joints": {k: prefixed(v) for k, v in base["joints"].items()}}))
    maps = load_skeleton_maps([ROOT / "conf/skeletons", user_dir])
    m = read_bvh_motion(tmp_path / "hop.bvh", "hop", ReadOptions(skeleton_maps=maps))
    ref = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "hop",
                          ReadOptions(skeleton_maps=skeleton_maps))
    assert np.allclose(m.joints, ref.joints, atol=1e-6)
    assert np.allclose(m.foot_points, ref.foot_points, atol=1e-6)


def test_unknown_joint_names_are_rejected_with_the_names(motions_dir, options, tmp_path):
    text = (motions_dir / "cmu_bvh" / "131_01.bvh").read_text()
    bad = tmp_path / "odd.bvh"
    bad.write_text(text.replace("LeftKnee", "KneeOfTheLeftLeg"))
    with pytest.raises(InputError, match="unknown joint names") as err:
        read_bvh_motion(bad, "odd", options)
    assert err.value.path == str(bad) and "KneeOfTheLeftLeg" in err.value.problem


def test_a_clip_exported_into_another_dialect_reads_and_retargets_like_the_original(motions_dir, options, tmp_path):
    """pipeline.export.bvh writes a real CMU clip in the cmu_daz dialect (a root at the hip
    joints, DAZ names, toes only as End Sites, a T-pose lead-in, centimetres, Y-up). Read back
    through that dialect's plain map, chosen by its joint names, the checks move the pelvis up the
    spine and cut the lead-in; the motion is the original's up to what the dialect cannot carry
    (rigid bones, the toe base), and PhySINK on the G1 scores it within 1 point of the original on
    every paper metric."""
    from pipeline.bench.dialect import reexported, retarget_clips
    from pipeline.config import compose

    original = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options)
    # a source rate in the options (a BVH source with a wrong Frame Time) is not the re-export's
    (back,) = reexported([original], options.skeleton_maps["cmu_daz"], tmp_path, dataclasses.replace(options, fps=120.0))
    assert back.source_fps == original.fps == 30.0
    written = read_bvh(tmp_path / "131_03.bvh")
    assert written.names[0] == "hip" and not any("toe" in n.lower() for n in written.names)
    assert choose_skeleton_map(written.names, options.skeleton_maps, "auto", "bvh", "x")[0].name == "cmu_daz"
    severity = {f.check: f.severity for f in back.checks}
    assert severity["pelvis"] == "calibrated" and severity["lead_in"] == "calibrated", severity
    assert back.num_frames == original.num_frames  # the rounded frame time loses no frame
    error = np.linalg.norm(back.joints - original.joints, axis=-1)
    assert np.median(error) < 0.01 and error.max() < 0.08  # metres
    cfg = compose(["dataset=shared"])
    theirs, ours = retarget_clips([original], "g1", cfg, "cmu_bvh"), retarget_clips([back], "g1", cfg, "cmu_bvh")
    assert theirs["clips"] > 0 and ours["clips"] > 0
    for metric in ("motion_fidelity", "joint_feasibility", "non_floating", "non_penetration", "non_skating"):
        assert abs(ours[metric] - theirs[metric]) <= 1.0, (metric, theirs[metric], ours[metric])



@pytest.mark.parametrize("dialect", ["mixamo", "xsens_mvn", "bandai_namco"])
def test_a_clip_exported_into_a_studio_dialect_is_detected_and_reads_back(motions_dir, options, tmp_path, dialect):
    """A real CMU clip written by pipeline.export.bvh in Mixamo's, Xsens MVN's and Bandai Namco's
    naming is told apart from every other map by its joint names alone (an Xsens file holds
    most of the CMU 3dsMax names, but not its hip joints) and reads back as the original, up to
    what the dialect's rigid bones cannot carry."""
    from pipeline.bench.dialect import reexported

    original = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options)
    (back,) = reexported([original], options.skeleton_maps[dialect], tmp_path, options)
    written = read_bvh(tmp_path / "131_03.bvh")
    assert choose_skeleton_map(written.names, options.skeleton_maps, "auto", "bvh", "x")[0].name == dialect
    fitting = [m.name for m in options.skeleton_maps.values() if m.format == "bvh" and m.detected_by <= set(written.names)]
    assert fitting == [dialect]  # no other shipped map fits the file
    assert back.num_frames == original.num_frames
    error = np.linalg.norm(back.joints - original.joints, axis=-1)
    assert np.median(error) < 0.01 and error.max() < 0.08  # metres
    check_plausible_human(back)

def test_the_dialect_control_wobbles_a_real_clip_smoothly_and_carries_the_feet(motions_dir, options):
    """The dialect benchmark's control (pipeline.bench.dialect.wobbled) on a real CMU clip: every
    joint moves, each by its own offset of at most the amplitude on each axis, smoothly (no
    frame-to-frame step beyond what a 1 Hz sine of that amplitude allows) and not as a constant
    shift (every joint and axis changes sign over the clip, which a 0.3 Hz sine does within
    3.3 s); each foot moves rigidly, its toe base exactly as its ankle, and both its regions'
    points, which the clip's sole derives from the joints, too, except on the few frames whose
    foot axis is near vertical (the knee, which moves on its own, orients the foot there); the
    same seed gives the same clip and another seed another; a clip posed from body-model
    parameters is refused (curation would pose it anew)."""
    from pipeline.bench.dialect import wobbled
    from pipeline.motion import SmplParams
    from pipeline.skeleton import JOINT_INDEX

    original = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options)
    assert original.num_frames / original.fps > 2 / 0.3
    amplitude = 0.003
    moved = wobbled(original, amplitude, seed=0)
    offset = moved.joints.astype(np.float64) - original.joints  # (T, 22, 3)
    assert np.abs(offset).max() <= amplitude * (1 + 1e-3)
    assert (np.abs(offset).max(axis=(0, 2)) > 0.5 * amplitude).all()  # every joint moves
    assert ((offset.max(axis=0) > 0) & (offset.min(axis=0) < 0)).all()  # no constant shift
    step = np.abs(np.diff(offset, axis=0)).max()
    assert step <= 2 * np.pi * 1.0 * amplitude / original.fps * 1.01, step
    hips = offset[:, [JOINT_INDEX["left_hip"], JOINT_INDEX["right_hip"]]]
    assert np.abs(hips[:, 0] - hips[:, 1]).max() > 0.5 * amplitude  # joints move apart, not together
    assert np.array_equal(moved.foot_points, original.sole.points(moved.joints))
    feet = moved.foot_points.astype(np.float64) - original.foot_points  # (T, 4, 22, 3)
    for side, regions in (("left", (0, 1)), ("right", (2, 3))):  # heel, toe of each foot
        ankle = offset[:, JOINT_INDEX[f"{side}_ankle"]]
        np.testing.assert_allclose(offset[:, JOINT_INDEX[f"{side}_foot"]], ankle, atol=1e-6)
        axis = original.joints[:, JOINT_INDEX[f"{side}_foot"]] - original.joints[:, JOINT_INDEX[f"{side}_ankle"]]
        level = np.linalg.norm(axis[:, :2], axis=-1) > 0.22 * np.linalg.norm(axis, axis=-1)  # 0.2: foot_frames
        assert level.mean() > 0.9
        for region in regions:
            np.testing.assert_allclose(feet[level, region],
                                       np.broadcast_to(ankle[level, None], feet[level, region].shape), atol=1e-6)
    np.testing.assert_array_equal(wobbled(original, amplitude, seed=0).joints, moved.joints)
    assert not np.allclose(wobbled(original, amplitude, seed=1).joints, moved.joints)
    assert moved.num_frames == original.num_frames and moved.clip_id == original.clip_id
    posed = original.replace(params=SmplParams(np.zeros((original.num_frames, 3)), np.zeros((original.num_frames, 3)),
                                               np.zeros((original.num_frames, 21, 3)), np.zeros(10), "neutral", "y"))
    with pytest.raises(ValueError, match="131_03.*body-model parameters"):
        wobbled(posed, amplitude, seed=0)


def test_a_point_in_a_joint_frame_lands_where_the_child_joint_is(motions_dir, skeleton_maps):
    """The toe given as the foot joint plus the toe joint's OFFSET (the file's units, the foot's
    frame) reproduces the toe joint of the plain map on a real CMU file, to float precision."""
    import dataclasses

    from pipeline.readers.skeleton_map import parse_skeleton_map

    path = motions_dir / "cmu_bvh" / "01_01.bvh"
    plain = skeleton_maps["cmu_motionbuilder"]
    parsed = read_bvh(path)
    offsets = {j.name: j.offset for j in parsed.joints}
    data = yaml.safe_load((ROOT / "conf" / "skeletons" / "cmu_motionbuilder.yaml").read_text())
    for side in ("Left", "Right"):
        data["joints"][f"{side.lower()}_foot"] = {"joint": f"{side}Foot",
                                                 "offset": [float(v) for v in offsets[f"{side}ToeBase"]]}
    pointed = parse_skeleton_map(data, "test")
    assert pointed.source_joints == tuple(sorted(set(plain.source_joints) - {"LeftToeBase", "RightToeBase"}))
    read = {name: read_bvh_motion(path, "01_01", ReadOptions(skeleton_maps={name: m}, skeleton_map=name))
            for name, m in (("cmu_motionbuilder", plain), ("pointed", dataclasses.replace(pointed, name="pointed")))}
    assert np.allclose(read["pointed"].joints, read["cmu_motionbuilder"].joints, atol=1e-5)


def test_joint_arrays_refuse_points_in_joint_frames():
    from pipeline.readers.skeleton_map import parse_skeleton_map

    data = yaml.safe_load((ROOT / "conf" / "skeletons" / "smpl22.yaml").read_text())
    data["joints"]["left_foot"] = {"joint": "left_ankle", "offset": [0.0, -0.05, 0.12]}
    with pytest.raises(ValueError, match="joint-position arrays do not have"):
        parse_skeleton_map(data, "smpl22-with-offset")
    data["format"] = "bvh"
    data["joints"]["left_foot"] = {"joint": "left_ankle", "offset": [0.0, 0.12]}
    with pytest.raises(ValueError, match="three finite numbers"):
        parse_skeleton_map(data, "short-offset")
    data["joints"]["left_foot"] = {"joint": "left_ankle", "offset": [0.0, "twelve", 0.1]}
    with pytest.raises(ValueError, match="non-numeric-offset.*three finite numbers"):
        parse_skeleton_map(data, "non-numeric-offset")


def test_a_frame_time_rounded_to_its_decimals_is_a_whole_rate():
    from pipeline.readers.bvh import frame_rate

    assert frame_rate(".0083333") == 120.0 and frame_rate("0.0333333") == 30.0  # CMU, 7 decimals
    assert frame_rate("0.033333") == 30.0 and frame_rate("0.03333333") == 30.0 and frame_rate(" 0.5 ") == 2.0
    assert abs(frame_rate("0.0333667") - 29.97) < 1e-3  # NTSC stays NTSC
    assert frame_rate("0.0334") != 30.0  # 29.94 Hz written with 4 decimals is not 30
    assert frame_rate("0.017") == 1.0 / 0.017  # 59 and 60 Hz both print as 0.017: no whole rate
    assert frame_rate("0.03") == 1.0 / 0.03  # 32 to 34 Hz all print as 0.03
    assert frame_rate("8.3333e-3") == 1.0 / 8.3333e-3  # no printed decimals to go by
    with pytest.raises(ValueError):
        frame_rate("0")


_LAYOUTS_BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 3 Xposition Yposition Zposition
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 4 Zrotation Yposition Xrotation Yrotation
    JOINT Neck
    {
      OFFSET 1 5 0
      CHANNELS 0
      JOINT Head
      {
        OFFSET 0 3 1
        CHANNELS 2 Yrotation Xrotation
        End Site
        {
          OFFSET 0 2 0.5
        }
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
"""


def test_forward_kinematics_of_every_channel_layout(tmp_path):
    """A root with position channels only, a joint whose position channel sits among its
    rotations, a joint without channels, a two-axis joint and an End Site: the reader's
    kinematics against the BVH rule written out frame by frame (a child at its offset, with
    position channels replacing offset components, in its parent's frame; a joint's frame is its
    parent's turned by its rotation channels in the listed order)."""
    from pipeline.rotations import axis_rotation

    values = np.random.default_rng(3).uniform(-90, 90, size=(3, 9))
    path = tmp_path / "layouts.bvh"
    path.write_text(_LAYOUTS_BVH + "\n".join(" ".join(f"{v:.6f}" for v in row) for row in values) + "\n")
    parsed = read_bvh(path)
    motion = parsed.motion()
    assert motion.names == ("Hips", "Spine", "Neck", "Head", "Head_end")
    data = parsed.data
    for t in range(3):
        hips_p, hips_r = data[t, 0:3], np.eye(3)
        spine_t = np.array([0.0, data[t, 4], 0.0])
        spine_r = hips_r @ (axis_rotation("z", np.deg2rad(data[t, 3])) @ axis_rotation("x", np.deg2rad(data[t, 5]))
                            @ axis_rotation("y", np.deg2rad(data[t, 6])))
        spine_p = hips_p + hips_r @ spine_t
        neck_p, neck_r = spine_p + spine_r @ np.array([1.0, 5.0, 0.0]), spine_r
        head_p = neck_p + neck_r @ np.array([0.0, 3.0, 1.0])
        head_r = neck_r @ axis_rotation("y", np.deg2rad(data[t, 7])) @ axis_rotation("x", np.deg2rad(data[t, 8]))
        end_p = head_p + head_r @ np.array([0.0, 2.0, 0.5])
        expected_p = np.stack([hips_p, spine_p, neck_p, head_p, end_p])
        expected_r = np.stack([hips_r, spine_r, neck_r, head_r, head_r])
        assert np.allclose(motion.positions[t], expected_p, atol=1e-9)
        assert np.allclose(motion.rotations[t], expected_r, atol=1e-12)
    subset = parsed.motion({"Head_end"})  # only what is asked for, from its ancestors
    assert subset.names == ("Head_end",) and np.allclose(subset.positions[:, 0], motion.positions[:, 4])


def test_a_joint_s_second_end_site_gets_a_name_of_its_own(tmp_path):
    """Two End Sites under one joint are two points (``Head_end``, ``Head_end1``), each at its
    offset in the joint's frame; neither replaces the other."""
    text = _LAYOUTS_BVH.replace("          OFFSET 0 2 0.5\n        }\n",
                                "          OFFSET 0 2 0.5\n        }\n        End Site\n        {\n"
                                "          OFFSET 0.5 0 0\n        }\n", 1)
    path = tmp_path / "two_ends.bvh"
    path.write_text(text + "\n".join(" ".join(["0.5"] * 9) for _ in range(3)) + "\n")
    motion = read_bvh(path).motion()
    assert motion.names == ("Hips", "Spine", "Neck", "Head", "Head_end", "Head_end1")
    head, frame = motion.positions[:, 3], motion.rotations[:, 3]
    assert np.allclose(motion.positions[:, 4], head + frame @ np.array([0.0, 2.0, 0.5]))
    assert np.allclose(motion.positions[:, 5], head + frame @ np.array([0.5, 0.0, 0.0]))


def test_a_clip_spent_lying_down_is_checked_not_refused_and_a_wrong_axis_still_is(motions_dir, options):
    """A real CMU clip with half, or 70%, of its frames turned to lie face down (as floor
    exercises do) still stands on the rest: the up axis gets a warning that names the likeliest
    other direction, and the clip goes on. The lying part alone (a wrong up axis: it stands
    along the source's z throughout), and the clip with 85% of it so and the rest lying, are
    refused, naming the axis and the setting. Where a clip never stands, its standing height
    comes from the bone chain (within 10% of the upright clip's; the chain-to-height factor
    holds on every CMU sample) and the checks that need upright frames say they were not made;
    a short clip that stands is checked in full."""
    from pipeline.readers.skeleton_checks import (
        STANDING_PER_CHAIN, check_and_calibrate, check_left_right, check_spine, check_units, refusals, upright_frames,
    )
    from pipeline.rotations import rotvec_to_matrix

    joints = read_bvh_motion(motions_dir / "cmu_bvh" / "131_03.bvh", "131_03", options).joints.astype(np.float64)
    pelvis = joints[:, J["pelvis"]][:, None]
    down = (joints - pelvis) @ rotvec_to_matrix(np.array([0.0, np.pi / 2, 0.0])).T + pelvis  # head towards +x
    for lying in (0.5, 0.7):
        start = int(len(joints) * (1 - lying))
        _, findings = check_and_calibrate(np.concatenate([joints[:start], down[start:]]), 30.0, "y")
        found = {f.check: f for f in findings}
        assert not refusals(findings) and found["up_axis"].severity == "warning", found["up_axis"]
        assert "lying, rolling or acrobatics" in found["up_axis"].message
        assert f"source's +z axis on {100 * lying:.0f}%" in found["up_axis"].message, found["up_axis"].message
    (refused,) = refusals(check_and_calibrate(down, 30.0, "y")[1])
    assert refused.check == "up_axis" and "source's +z axis on 100%" in refused.message
    assert "set up_axis: z in the skeleton map" in refused.message
    flat = (down - pelvis) @ rotvec_to_matrix(np.array([0.0, 0.0, np.pi / 2])).T + pelvis  # head towards +y
    cut = int(0.85 * len(joints))
    (refused,) = refusals(check_and_calibrate(np.concatenate([down[:cut], flat[cut:]]), 30.0, "y")[1])
    assert refused.check == "up_axis" and "source's +z axis on 85%" in refused.message
    assert check_left_right(down, upright_frames(down)).severity == check_spine(down, upright_frames(down)).severity \
        == "warning"
    assert abs(check_units(down, upright_frames(down)).value / check_units(joints, upright_frames(joints)).value
               - 1.0) < 0.1
    short = joints[:8]
    assert check_left_right(short, upright_frames(short)).severity == check_spine(short, upright_frames(short)).severity \
        == "ok"
    chain = ("left_ankle", "left_knee", "left_hip", "pelvis", "spine1", "spine2", "spine3", "neck", "head")
    for path in sorted((motions_dir / "cmu_bvh").glob("*.bvh")):
        j = read_bvh_motion(path, path.stem, options).joints.astype(np.float64)
        length = sum(np.median(np.linalg.norm(j[:, J[a]] - j[:, J[b]], axis=-1)) for a, b in zip(chain[:-1], chain[1:]))
        ankles = np.minimum(j[:, J["left_ankle"], 2], j[:, J["right_ankle"], 2])
        ratio = np.percentile(j[:, J["head"], 2] - ankles, 95) / length
        assert 0.9 < ratio < 0.98 and abs(ratio - STANDING_PER_CHAIN) < 0.04, (path.stem, ratio)


def test_a_renamed_bvh_file_keeps_the_lines_of_every_shared_name():
    """Reading a file's joints by their names without namespaces keeps, for each name several
    joints share, the lines of all of them, also where two shared names fall together."""
    from pipeline.readers.bvh import BvhFile, BvhJoint

    joints = [BvhJoint(n, -1 if i == 0 else 0, np.zeros(3), ()) for i, n in enumerate(
        ["a:Hips", "a:X (line 3)", "a:X (line 9)", "b:X (line 12)", "b:X (line 15)"])]
    parsed = BvhFile(joints, np.zeros((2, 0)), 30.0, {"a:X": (3, 9), "b:X": (12, 15)})
    renamed = parsed.renamed(["Hips", "X (line 3)", "X (line 9)", "X (line 12)", "X (line 15)"])
    assert renamed.names[0] == "Hips" and renamed.ambiguous == {"X": (3, 9, 12, 15)}
    assert parsed.renamed(parsed.names) is parsed
