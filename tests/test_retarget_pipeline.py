"""Retargeting end to end: the ablation ordering, the shard task and its outputs."""

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from pipeline.config import build, compose
from pipeline.curation.curate import CurationConfig, curate_clip
from pipeline.foot_geometry import SoleModel
from pipeline.io import schema
from pipeline.io.parquet import read_table, write_table
from pipeline.io.tables import chunks_to_table
from pipeline.retarget.metrics import aggregate
from pipeline.retarget.run import RetargetConfig, Retargeter
from pipeline.robots.config import RobotConfig
from pipeline.robots.model import load_robot
from pipeline.synthetic import SyntheticConfig, clip_specs, generate
from pipeline.retarget.shards import RetargetTask, evaluation_budgets, retarget_shard

METHODS = ("ik", "sink", "sink_feasibility", "sink_feasibility_ground", "physink")


@pytest.fixture(scope="module")
def setup():
    cfg = compose([])
    return cfg, build(RetargetConfig, OmegaConf.to_container(cfg.retarget))


@pytest.fixture(scope="module")
def chunks():
    """Kept chunks of a clean walk, a clean run and turning in place with injected foot skating."""
    cfg = SyntheticConfig(clips_per_kind=4)
    wanted = {"walk_000_clean", "run_000_clean", "turn_001_skate"}
    out = []
    for spec in clip_specs(cfg):
        if spec.clip_id in wanted:
            curated = curate_clip(generate(spec, cfg, SoleModel()), CurationConfig())
            out += [(c, curated.ground_offset) for c in curated.chunks if c.kept]
    assert {c.motion.clip_id for c, _ in out} == wanted
    return out


@pytest.mark.parametrize("robot_name", ["g1", "h1_2"])
def test_each_term_improves_what_it_targets(setup, chunks, robot_name):
    """The paper's Table 2 ordering on synthetic clips with known contacts."""
    cfg, config = setup
    rt = Retargeter(load_robot(build(RobotConfig, cfg.robots[robot_name])), config)
    results = {}
    for method in METHODS:
        rows = [rt.run(method, c.motion.joints.astype(np.float64), c.motion.foot_points.astype(np.float64),
                       c.labels, c.motion.fps).quality.as_dict() for c, _ in chunks]
        results[method] = aggregate(rows)
    ik, sink, feas, ground, phys = (results[m] for m in METHODS)
    assert sink["mpjpe_cm"] < ik["mpjpe_cm"] and sink["motion_fidelity"] >= ik["motion_fidelity"]
    assert sink["joint_feasibility"] < 100.0 <= feas["joint_feasibility"] + 1.0
    assert ground["non_floating"] > feas["non_floating"] and ground["non_floating"] >= 99.0
    assert phys["non_skating"] > ground["non_skating"] and phys["non_skating"] >= 95.0
    assert phys["non_penetration"] >= 99.0 and phys["motion_fidelity"] >= 95.0


def test_shard_task_writes_motion_and_metrics(setup, chunks, tmp_path):
    cfg, config = setup
    curated = tmp_path / "curated" / "part-00000.parquet"
    write_table(chunks_to_table(chunks[:3]), curated, schema.CURATED_CHUNK)
    robot = build(RobotConfig, cfg.robots.g1)
    task = RetargetTask(shard=0, chunks_path=str(curated), motion_path=str(tmp_path / "m" / "part-00000.parquet"),
                        metrics_path=str(tmp_path / "q" / "part-00000.parquet"),
                        frames_path=str(tmp_path / "f" / "part-00000.parquet"), robot=robot,
                        config=config, evaluate_chunks=1)
    result = retarget_shard(task)
    assert result.chunks == 3 and not result.rejects
    motion = read_table(task.motion_path, schema.ROBOT_MOTION).to_pandas()
    metrics = read_table(task.metrics_path, schema.RETARGET_METRICS).to_pandas()
    assert list(motion.chunk_id) == [c.chunk_id for c, _ in chunks[:3]]
    assert set(metrics.method) == set(METHODS) and (metrics.method == "physink").sum() == 3
    # the per-keypoint and per-bone figures come back as one value per configured part, their
    # means the chunk's MPJPE and bone angle; pooled, they are the dataset's
    assert all(len(v) == len(robot.keypoints) for v in metrics.keypoint_error_cm)
    assert all(len(v) == len(robot.bones) for v in metrics.bone_angle_deg)
    assert np.allclose([np.mean(v) for v in metrics.keypoint_error_cm], metrics.mpjpe_cm, rtol=1e-12)
    assert np.allclose([np.mean(v) for v in metrics.bone_angle_deg], metrics.orientation_error_deg, rtol=1e-12)
    physink = aggregate(metrics[metrics.method == "physink"].to_dict("records"))
    assert np.mean(physink["keypoint_error_cm"]) == pytest.approx(physink["mpjpe_cm"], rel=1e-12)
    row = motion.iloc[0]
    joints = np.stack(row.joint_pos)
    model = load_robot(robot)
    assert joints.shape == (row.num_frames, 23) and list(row.joint_names) == list(model.joint_names)
    assert np.all(joints >= model.lower - 1e-6) and np.all(joints <= model.upper + 1e-6)  # float32
    quat = np.stack(row.root_quat)
    assert np.allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-5)
    # the per-frame table: the frames each chunk's figures count as failing, the same chunks
    frames = read_table(task.frames_path, schema.RETARGET_FRAMES).to_pandas()
    assert list(frames.chunk_id) == list(motion.chunk_id) and list(frames.num_frames) == list(motion.num_frames)
    physink = metrics[metrics.method == "physink"].set_index("chunk_id")
    for row in frames.itertuples():
        skating = np.stack(row.skating_fails)
        pairs = physink.loc[row.chunk_id, "skating_pairs"]
        assert np.isclose(physink.loc[row.chunk_id, "non_skating"], 100.0 * (1 - skating.sum() / pairs))
        contact = np.stack(row.contacts)
        assert np.array_equal(contact, np.stack(motion.set_index("chunk_id").loc[row.chunk_id, "contacts"]))
        floating = np.stack(row.floating_fails)
        assert not (floating & ~contact).any() and np.all(np.stack(row.robot_foot_height)[floating] > 0.01)



@pytest.mark.slow
def test_smpl_chunks_are_reposed_with_the_fitted_body(motions_dir, setup, tmp_path):
    """The kick (PHUMA SMPL-X layout) through Anny fitted to the G1, then PhySINK."""
    from pipeline.body_models import get_body_model
    from pipeline.readers.options import ReadOptions
    from pipeline.readers.smpl_params import read_smpl_params_motion
    from pipeline.retarget.body_fit import fit_anny
    from pipeline.retarget.shape import robot_proportions

    cfg, config = setup
    robot = build(RobotConfig, cfg.robots.g1)
    fit = fit_anny(robot_proportions(load_robot(robot)))
    assert fit["rms_length_error_m"] < 0.03
    kick = read_smpl_params_motion(motions_dir / "phuma_smplx" / "kick.npy", "kick", ReadOptions())
    curated = curate_clip(kick, CurationConfig(), get_body_model("anny").pose)
    path = tmp_path / "c" / "part-00000.parquet"
    write_table(chunks_to_table([(c, curated.ground_offset) for c in curated.chunks]), path, schema.CURATED_CHUNK)
    task = RetargetTask(0, str(path), str(tmp_path / "m.parquet"), str(tmp_path / "q.parquet"), str(tmp_path / "f.parquet"), robot,
                        config, body_fit=fit, evaluate_chunks=0)
    result = retarget_shard(task)
    assert result.chunks == 2 and not result.rejects
    metrics = pd.read_parquet(tmp_path / "q.parquet")
    assert (metrics.joint_feasibility == 100.0).all() and (metrics.non_penetration >= 99.0).all()
    # the per-link error against the body model's joint rotations (its forearm twists, which no
    # keypoint sees, make it several times the bone angle)
    link = metrics.link_orientation_error_deg
    assert link.notna().all() and (link < 30.0).all() and (link > metrics.orientation_error_deg).all()


def test_the_evaluation_budget_is_spread_over_a_sources_shards():
    """``retarget.max_eval_chunks`` of a source is shared by its shards in proportion to their
    sizes (whole chunks, exactly the budget in all), so no one worker takes every evaluation."""
    assert evaluation_budgets([40, 40], 24) == [12, 12]
    assert evaluation_budgets([40, 20], 24) == [16, 8]
    assert evaluation_budgets([3, 3, 3], 4) == [2, 1, 1]  # ties: the earlier shard
    assert evaluation_budgets([4, 1, 1], 2) == [2, 0, 0]  # exact ties, not float ones
    assert evaluation_budgets([1, 2, 7], 4) == [0, 1, 3]  # the largest remainders get the leftovers
    assert evaluation_budgets([], 5) == [] and evaluation_budgets([0, 0], 3) == [0, 0]
    assert evaluation_budgets([5, 30, 1], 100) == [5, 30, 1]
    assert evaluation_budgets([7, 2], None) == [None, None]
    assert evaluation_budgets([7, 2], 0) == [0, 0]
    with pytest.raises(ValueError, match="max_eval_chunks"):
        RetargetConfig(max_eval_chunks=-1)
    rng = np.random.default_rng(0)
    for _ in range(200):
        rows = rng.integers(0, 50, size=rng.integers(1, 6)).tolist()
        budget = int(rng.integers(0, 120))
        shares = evaluation_budgets(rows, budget)
        assert sum(shares) == min(budget, sum(rows)), (rows, budget, shares)
        assert all(0 <= s <= r for s, r in zip(shares, rows)), (rows, budget, shares)
        if budget < sum(rows):  # within one chunk of the exact proportion
            assert all(abs(s - budget * r / sum(rows)) < 1 for s, r in zip(shares, rows)), (rows, budget, shares)
