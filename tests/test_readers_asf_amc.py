import numpy as np
import pytest

from pipeline.readers.asf_amc import read_amc, read_asf
from pipeline.readers.positional import read_amc_motion
from tests.test_readers_bvh import check_plausible_human

TRIALS = ["02_01", "02_02", "02_03", "02_04", "02_05", "02_06", "02_07", "02_08", "02_09", "02_10",
          "11_01"]


@pytest.mark.parametrize("trial", TRIALS)
def test_every_cmu_amc_reads_as_a_plausible_human(motions_dir, options, trial):
    m = read_amc_motion(motions_dir / "cmu_asfamc" / f"{trial}.amc", trial, options)
    assert m.fps == 30.0 and m.source_fps == 120.0
    check_plausible_human(m)


def test_asf_units_give_metres_and_crlf_is_read(motions_dir):
    path = motions_dir / "cmu_asfamc" / "02.asf"
    assert b"\r\n" in path.read_bytes()
    skeleton = read_asf(path)
    assert np.isclose(skeleton.length_to_metres, 0.0254 / 0.45)
    # femur length 7.59371 units -> 0.428 m
    assert np.isclose(skeleton.bones["lfemur"].length * skeleton.length_to_metres, 0.4286, atol=1e-3)
    motion = read_amc(motions_dir / "cmu_asfamc" / "02_01.amc", skeleton, 120.0)
    names = list(motion.names)
    knee, ankle = names.index("ltibia"), names.index("lfoot")
    shin = np.linalg.norm(motion.positions[:, ankle] - motion.positions[:, knee], axis=-1)
    assert np.allclose(shin, skeleton.bones["ltibia"].length * skeleton.length_to_metres)


def test_frame_count_matches_the_amc(motions_dir, options):
    path = motions_dir / "cmu_asfamc" / "02_03.amc"
    frames = sum(1 for ln in path.read_text().splitlines() if ln.strip().isdigit())
    m = read_amc_motion(path, "02_03", options)
    assert m.num_frames == (frames - 1) // 4 + 1


def test_a_point_in_a_bone_frame_lands_where_the_child_bone_starts(motions_dir, skeleton_maps):
    """The toe given as the foot bone plus the foot's vector in its own axis frame (metres)
    reproduces the toe bone's start of the plain map on a real CMU ASF/AMC trial."""
    import dataclasses

    import yaml

    from pipeline.readers.asf_amc import read_asf
    from pipeline.readers.options import ReadOptions
    from pipeline.readers.positional import read_amc_motion
    from pipeline.readers.skeleton_map import parse_skeleton_map
    from tests.conftest import ROOT

    path = motions_dir / "cmu_asfamc" / "02_01.amc"
    skeleton = read_asf(motions_dir / "cmu_asfamc" / "02.asf")
    data = yaml.safe_load((ROOT / "conf" / "skeletons" / "cmu_asf.yaml").read_text())
    plain = skeleton_maps[data["name"]]
    for side in ("l", "r"):
        foot = skeleton.bones[f"{side}foot"]
        vector = foot.axis.T @ (foot.direction * foot.length * skeleton.length_to_metres)
        data["joints"][f"{'left' if side == 'l' else 'right'}_foot"] = {"joint": f"{side}foot",
                                                                       "offset": [float(v) for v in vector]}
    pointed = dataclasses.replace(parse_skeleton_map(data, "test"), name="pointed")
    read = {m.name: read_amc_motion(path, "02_01", ReadOptions(skeleton_maps={m.name: m}, skeleton_map=m.name))
            for m in (plain, pointed)}
    assert np.allclose(read["pointed"].joints, read[plain.name].joints, atol=1e-5)


def test_a_root_without_rotation_dofs_reads_as_an_unturned_root(motions_dir, tmp_path):
    """A real skeleton and motion, rewritten so the root has translation dofs only: every bone
    lands where the original file puts it with the root's rotation values set to zero."""
    folder = motions_dir / "cmu_asfamc"
    asf = (folder / "02.asf").read_text()
    amc_lines = (folder / "02_01.amc").read_text().splitlines()
    assert "order TX TY TZ RX RY RZ" in asf
    (tmp_path / "02.asf").write_text(asf.replace("order TX TY TZ RX RY RZ", "order TX TY TZ"))
    roots = [k for k, line in enumerate(amc_lines) if line.split()[:1] == ["root"]]
    translated, zeroed = list(amc_lines), list(amc_lines)
    for k in roots:
        values = amc_lines[k].split()[1:]
        translated[k] = " ".join(["root"] + values[:3])
        zeroed[k] = " ".join(["root"] + values[:3] + ["0", "0", "0"])
    (tmp_path / "translated.amc").write_text("\n".join(translated) + "\n")
    (tmp_path / "zeroed.amc").write_text("\n".join(zeroed) + "\n")
    only = read_amc(tmp_path / "translated.amc", read_asf(tmp_path / "02.asf"), 120.0)
    reference = read_amc(tmp_path / "zeroed.amc", read_asf(folder / "02.asf"), 120.0)
    assert only.names == reference.names and len(roots) == only.positions.shape[0]
    assert np.allclose(only.positions, reference.positions, atol=1e-12)
    assert np.allclose(only.rotations, reference.rotations, atol=1e-12)


def test_amc_values_wrapped_onto_a_second_line_read_as_the_original(motions_dir, tmp_path):
    """A bone's values continued on the next line (a line that starts with a number is no bone):
    the same motion as the shared file."""
    folder = motions_dir / "cmu_asfamc"
    lines = []
    for line in (folder / "02_01.amc").read_text().splitlines():
        tokens = line.split()
        lines += [" ".join(tokens[:4]), " ".join(tokens[4:])] if tokens[:1] == ["root"] else [line]
    (tmp_path / "02_01.amc").write_text("\n".join(lines) + "\n")
    skeleton = read_asf(folder / "02.asf")
    got, expected = read_amc(tmp_path / "02_01.amc", skeleton, 120.0), read_amc(folder / "02_01.amc", skeleton, 120.0)
    assert got.names == expected.names and np.array_equal(got.positions, expected.positions)


def amc_frames(text: str) -> tuple[list[str], list[list[str]]]:
    """An AMC's header lines and its frames, each a frame-number line and its bone lines."""
    lines = text.splitlines()
    starts = [k for k, line in enumerate(lines) if line.strip().isdigit()]
    return lines[:starts[0]], [lines[a:b] for a, b in zip(starts, starts[1:] + [len(lines)])]


def shuffled_amc(text: str, seed: int = 0) -> list[str]:
    """The lines of an AMC whose frames list their bone lines in a random order, frame by frame."""
    rng = np.random.default_rng(seed)
    header, frames = amc_frames(text)
    return header + [line for frame in frames
                     for line in [frame[0]] + [frame[1:][k] for k in rng.permutation(len(frame) - 1)]]


def test_amc_bones_in_any_order_read_as_the_original(motions_dir, tmp_path):
    """Every frame of a real CMU trial with its bone lines shuffled (and the root's values wrapped
    onto a second line): the same motion as the shared file, to the bit."""
    folder = motions_dir / "cmu_asfamc"
    original = (folder / "02_01.amc").read_text()
    lines = []
    for line in shuffled_amc(original):
        tokens = line.split()
        lines += [" ".join(tokens[:4]), " ".join(tokens[4:])] if tokens[:1] == ["root"] else [line]
    _, frames = amc_frames("\n".join(lines))
    assert len({tuple(ln.split()[0] for ln in frame[1:]) for frame in frames}) > len(frames) // 2
    (tmp_path / "02_01.amc").write_text("\n".join(lines) + "\n")
    skeleton = read_asf(folder / "02.asf")
    got, expected = read_amc(tmp_path / "02_01.amc", skeleton, 120.0), read_amc(folder / "02_01.amc", skeleton, 120.0)
    assert got.names == expected.names and np.array_equal(got.positions, expected.positions)
    assert np.array_equal(got.rotations, expected.rotations)
