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
