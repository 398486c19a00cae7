import dataclasses
import stat

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from pipeline.curation.curate import CurationConfig, curate_clip
from pipeline.foot_geometry import SoleModel
from pipeline.io import schema
from pipeline.io.parquet import read_partitioned, read_table, write_table
from pipeline.io.tables import (
    chunk_report_table, chunks_to_table, frames_column, frames_values, motions_to_table,
    table_to_motions,
)
from pipeline.motion import SmplParams
from pipeline.synthetic import SyntheticConfig, clip_specs, generate


@pytest.fixture(scope="module")
def motions():
    cfg = SyntheticConfig(clips_per_kind=1)
    return [generate(s, cfg, SoleModel()) for s in clip_specs(cfg)[:4]]


def test_frames_column_round_trip_with_nulls():
    arrays = [np.arange(6, dtype=np.float32).reshape(2, 3), None, np.ones((1, 3), np.float32)]
    back = frames_values(frames_column(arrays, 3), 3)
    assert np.array_equal(back[0], arrays[0]) and back[1] is None and np.array_equal(back[2], arrays[2])


def test_human_motion_round_trip(tmp_path, motions):
    m0 = motions[0]
    t = m0.num_frames
    with_params = m0.replace(params=SmplParams(
        np.random.default_rng(0).normal(size=(t, 3)), np.zeros((t, 3)), np.zeros((t, 21, 3)),
        np.arange(10.0), "female", "y"), body_model="anny", sole=None,  # mesh points: stored as they are
        global_rot=np.tile(np.array([1, 0, 0, 0], np.float32), (t, 22, 1)))
    clips = [with_params] + motions[1:]
    path = tmp_path / "part-00000.parquet"
    table = motions_to_table(clips)
    # the sole-model clips store their sole, not their 264 foot-point values per frame
    assert table.column("foot_points").is_null().to_pylist() == [False] + [True] * (len(clips) - 1)
    assert table.column("sole").is_null().to_pylist() == [True] + [False] * (len(clips) - 1)
    write_table(table, path, schema.HUMAN_MOTION)
    back = table_to_motions(read_table(path, schema.HUMAN_MOTION))
    for a, b in zip(clips, back, strict=True):
        assert a.clip_id == b.clip_id and np.array_equal(a.joints, b.joints)
        assert np.array_equal(a.foot_points, b.foot_points)  # derived on read, bit for bit
        assert (a.sole is None) == (b.sole is None)
        if a.sole is not None:
            assert a.sole.model == b.sole.model and np.array_equal(a.sole.flat_pitch, b.sole.flat_pitch)
            assert np.array_equal(a.sole.offsets, b.sole.offsets)
        assert np.array_equal(a.truth.contacts, b.truth.contacts) and a.truth.artifacts == b.truth.artifacts
    assert np.allclose(back[0].params.transl, with_params.params.transl, atol=1e-6)
    assert back[0].params.gender == "female" and back[1].params is None and back[1].global_rot is None


def test_curated_chunks_derive_their_calibrated_foot_points_on_read(tmp_path, motions):
    """A chunk's foot points come back from its joints and its clip's calibrated sole exactly as
    curation held them (with the offsets it applied; a region the calibration left, NaN in
    ``sole_offsets_m``, is moved by nothing), and a row with neither points nor a sole is
    refused by name."""
    pairs = [(c, cur.ground_offset) for m in motions for cur in [curate_clip(m, CurationConfig())]
             for c in cur.chunks]
    assert all(np.all(np.isfinite(c.motion.sole.offsets)) for c, _ in pairs)
    assert any(np.all(c.motion.sole.offsets != 0.0) for c, _ in pairs)
    chunk, ground = pairs[0]
    uncalibrated = chunk.motion.sole.calibrated(-chunk.motion.sole.offsets)
    partly = dataclasses.replace(chunk, sole_offsets=np.array([np.nan, 0.01, np.nan, -0.01]),
                                 motion=chunk.motion.replace(sole=uncalibrated.calibrated([np.nan, 0.01, np.nan, -0.01])))
    pairs.append((partly, ground))
    path = tmp_path / "part-00000.parquet"
    write_table(chunks_to_table(pairs), path, schema.CURATED_CHUNK)
    table = read_table(path, schema.CURATED_CHUNK)
    assert table.column("foot_points").null_count == table.num_rows
    back = table_to_motions(table, "chunk_id")
    for (chunk, _), motion in zip(pairs, back, strict=True):
        assert motion.clip_id == chunk.chunk_id
        assert np.array_equal(motion.foot_points, chunk.motion.foot_points)
        assert np.array_equal(motion.sole.offsets, chunk.motion.sole.offsets)
    assert np.allclose(back[-1].sole.offsets, [0.0, 0.01, 0.0, -0.01], atol=1e-12)
    assert np.isnan(table.column("sole_offsets_m")[len(pairs) - 1].as_py()[0])
    heights = back[-1].foot_points[..., 2] - uncalibrated.points(back[-1].joints)[..., 2]
    assert np.allclose(heights, -np.array([0.0, 0.01, 0.0, -0.01])[:, None], atol=1e-6)
    broken = table.set_column(table.schema.get_field_index("sole"), schema.SOLE,
                              pa.nulls(table.num_rows, schema.SOLE.type))
    with pytest.raises(ValueError, match="neither foot points nor a sole"):
        table_to_motions(broken, "chunk_id")
    rows = table.column("sole").to_pylist()
    rows[0]["offsets_m"] = rows[0]["offsets_m"][:3]
    short = table.set_column(table.schema.get_field_index("sole"), schema.SOLE, pa.array(rows, schema.SOLE.type))
    first = table.column("source_file")[0].as_py()
    with pytest.raises(ValueError, match=f"{first}: row .*its sole has 2 flat pitches and 3 offsets"):
        table_to_motions(short, "chunk_id")


def test_a_sole_model_clip_s_foot_points_follow_its_joints_and_cannot_be_set(motions):
    from pipeline.curation.filtering import FilterConfig, filter_motion

    motion = motions[0]
    points = motion.foot_points  # derived now, if no earlier test read them: a copy must not keep them
    moved = motion.replace(joints=motion.joints + np.float32(0.5))
    assert "foot_points" not in moved.__dict__  # derived when first read, not when made
    assert np.allclose(moved.foot_points, points + np.float32(0.5), atol=1e-6)
    lowered = motion.replace(sole=motion.sole.calibrated(np.full(4, 0.01)))
    assert np.allclose(lowered.foot_points[..., 2], points[..., 2] - 0.01, atol=1e-6)
    fresh = dataclasses.replace(moved, joints=moved.joints[3:9])  # a clip of those frames alone
    assert np.array_equal(moved.slice(3, 9).foot_points, fresh.foot_points)
    assert np.shares_memory(moved.replace(clip_id="renamed").foot_points, moved.foot_points)  # not derived again
    with pytest.raises(ValueError, match="come from its sole model"):
        motion.replace(mesh_points=motion.foot_points + 1.0)
    with pytest.raises(ValueError, match="come from its sole model"):
        motion.replace(joints=motion.joints, mesh_points=motion.foot_points)
    bare = motion.replace(sole=None)  # points without a sole model or body-model parameters
    assert np.array_equal(bare.mesh_points, motion.foot_points)
    assert np.array_equal(bare.replace(mesh_points=motion.foot_points + 1.0).foot_points, motion.foot_points + 1.0)
    with pytest.raises(ValueError, match="has both mesh foot points and a sole"):
        dataclasses.replace(motion, mesh_points=motion.foot_points)
    with pytest.raises(ValueError, match=f"{motion.source_file}: a positional clip needs its sole model"):
        filter_motion(bare, FilterConfig())


def test_writes_are_deterministic_and_atomic(tmp_path, motions):
    table = motions_to_table(motions)
    a, b = tmp_path / "a" / "part-00000.parquet", tmp_path / "b" / "part-00000.parquet"
    write_table(table, a, schema.HUMAN_MOTION)
    write_table(table, b, schema.HUMAN_MOTION)
    assert a.read_bytes() == b.read_bytes()
    assert sorted(p.name for p in a.parent.iterdir()) == ["part-00000.parquet"]  # no temp file left
    # the mode a plain open() gives (0644 under the usual umask), not a temporary file's 0600
    (tmp_path / "plain").write_bytes(b"")
    assert stat.S_IMODE(a.stat().st_mode) == stat.S_IMODE((tmp_path / "plain").stat().st_mode) != 0o600


def test_schema_is_enforced(tmp_path, motions):
    table = motions_to_table(motions).drop_columns(["gt_ground_z"])
    with pytest.raises(schema.SchemaError, match="columns"):
        write_table(table, tmp_path / "x.parquet", schema.HUMAN_MOTION)
    assert not (tmp_path / "x.parquet").exists()
    with pytest.raises(schema.SchemaError, match="human_motion"):
        write_table(motions_to_table(motions), tmp_path / "y.parquet", schema.CURATED_CHUNK)


def test_pandas_can_ask_why_a_chunk_was_dropped(tmp_path, motions):
    pairs = [(c, cur.ground_offset) for m in motions
             for cur in [curate_clip(m, CurationConfig())] for c in cur.chunks]
    root = tmp_path / "chunk_report"
    write_table(chunk_report_table(pairs), root / "source=synthetic" / "part-00000.parquet",
                schema.CHUNK_REPORT)
    write_table(chunks_to_table([p for p in pairs if p[0].kept]),
                tmp_path / "curated" / "source=synthetic" / "part-00000.parquet", schema.CURATED_CHUNK)
    df = pd.read_parquet(root, filters=[("source", "=", "synthetic"), ("kept", "=", False)])
    assert len(df) == sum(not c.kept for c, _ in pairs) > 0
    assert set(df.reject_reasons.str.split(",").explode()) <= set(schema.MEASURES)
    assert (~df.filter(like="pass_").all(axis=1)).all()
    # a stale partition of another source: reading the configured sources does not see it
    write_table(chunks_to_table([p for p in pairs if p[0].kept][:1]),
                tmp_path / "curated" / "source=old" / "part-00000.parquet", schema.CURATED_CHUNK)
    table = read_partitioned(tmp_path / "curated", schema.CURATED_CHUNK, sources=["synthetic"])
    assert table.num_rows == sum(c.kept for c, _ in pairs) and set(table.column("source").to_pylist()) == {"synthetic"}
    assert read_partitioned(tmp_path / "curated", schema.CURATED_CHUNK).num_rows == table.num_rows + 1
    assert read_partitioned(tmp_path / "curated", schema.CURATED_CHUNK, sources=["none"]).num_rows == 0
    joints = np.stack(table.column("joints")[0].as_py()).reshape(-1, 22, 3)
    assert joints.shape[0] == table.column("num_frames")[0].as_py()
    # robot partitions: a stale robot's shard of another schema (an older version) is not opened
    # when the configured robots are named, and is refused when it is read
    kept = chunks_to_table([p for p in pairs if p[0].kept])
    write_table(kept, tmp_path / "by_robot" / "robot=g1" / "source=synthetic" / "part-00000.parquet", schema.CURATED_CHUNK)
    write_table(chunk_report_table(pairs), tmp_path / "by_robot" / "robot=old" / "source=synthetic" / "part-00000.parquet",
                schema.CHUNK_REPORT)
    ours = read_partitioned(tmp_path / "by_robot", schema.CURATED_CHUNK, robots=["g1"], sources=["synthetic"])
    assert ours.num_rows == kept.num_rows
    assert set(ours.column("robot").to_pylist()) == {"g1"} and set(ours.column("source").to_pylist()) == {"synthetic"}
    with pytest.raises(schema.SchemaError, match="robot=old"):
        read_partitioned(tmp_path / "by_robot", schema.CURATED_CHUNK)


def test_a_killed_writer_s_temporary_file_goes_with_the_next_write(tmp_path):
    """A writer killed outright (SIGKILL) leaves its temporary file; the rerun of its task writes
    the target and removes it, and nothing else in the folder."""
    import os
    import signal
    import subprocess
    import sys

    from pipeline.io.parquet import atomic_write_bytes

    target = tmp_path / "part-00000.parquet"
    other = tmp_path / "part-00001.parquet"
    atomic_write_bytes(other, b"other shard")
    killer = ("import os, signal, tempfile, sys; "
              "fd, tmp = tempfile.mkstemp(prefix='.part-00000.parquet.', suffix='.tmp', dir=sys.argv[1]); "
              "os.write(fd, b'half'); os.kill(os.getpid(), signal.SIGKILL)")
    proc = subprocess.run([sys.executable, "-c", killer, str(tmp_path)])
    assert proc.returncode == -signal.SIGKILL
    assert len(list(tmp_path.glob(".part-00000.parquet.*.tmp"))) == 1
    atomic_write_bytes(target, b"whole")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["part-00000.parquet", "part-00001.parquet"]
    assert target.read_bytes() == b"whole" and other.read_bytes() == b"other shard"
    assert os.stat(target).st_mode & 0o777 == os.stat(other).st_mode & 0o777


def test_the_parquet_benchmark_s_layouts_hold_the_stages_values(tmp_path):
    """pipeline.bench.parquet on the real CMU BVH samples, made into shards by the stages' own
    functions: its stored-layout options lay the files out as the stages do (the check raises
    otherwise), and the flat-list and bytes-per-row layouts hold, row by row, exactly the values
    of every per-frame column (nulls where the stored column has them, booleans as bytes)."""
    import pyarrow as pa

    from pipeline.bench.parquet import binary_rows, flat_lists, stage_tables

    tables = stage_tables(["dataset=shared"], "cmu_bvh", tmp_path)
    assert tables["human_motion"].num_rows == 5 and tables["curated"].num_rows > 0
    checked = 0
    for table in tables.values():
        flat, binary = flat_lists(table), binary_rows(table)
        assert flat.column_names == binary.column_names == table.column_names
        for name in table.column_names:
            column = table.column(name)
            if not (pa.types.is_list(column.type) and pa.types.is_fixed_size_list(column.type.value_type)):
                assert flat.column(name).equals(column) and binary.column(name).equals(column)
                continue
            width = column.type.value_type.list_size
            dtype = np.bool_ if column.type.value_type.value_type == pa.bool_() else np.float32
            for row, frames in enumerate(frames_values(column, width)):
                listed, raw = flat.column(name)[row].as_py(), binary.column(name)[row].as_py()
                if frames is None:
                    assert listed is None and raw is None
                    continue
                assert listed is not None and raw is not None and len(listed) == frames.size
                np.testing.assert_array_equal(np.asarray(listed, dtype=dtype), frames.reshape(-1))
                np.testing.assert_array_equal(np.frombuffer(raw, dtype=np.uint8 if dtype == np.bool_ else dtype)
                                              .astype(dtype), frames.reshape(-1))
                checked += 1
            assert flat.column(name).type == pa.list_(column.type.value_type.value_type)
            assert binary.column(name).type == pa.large_binary()
    assert checked > 50


def test_the_parquet_benchmark_s_layouts_hold_chunked_sliced_and_null_rows():
    """The same conversions on a per-frame column built to need every path the stages' tables
    do not (rows of differing lengths with nulls between them, two chunks, a slice that starts
    inside the first chunk)."""
    import pyarrow as pa

    from pipeline.bench.parquet import binary_rows, flat_lists

    rows = [np.arange(6, dtype=np.float32).reshape(2, 3), None, np.full((3, 3), 7.5, np.float32), None,
            -np.ones((1, 3), np.float32)]
    column = pa.chunked_array([frames_column(rows[:3], 3), frames_column(rows[3:], 3)])
    table = pa.table({"x": column, "n": pa.array(range(5))}).slice(1)
    flat, binary = flat_lists(table), binary_rows(table)
    for row, frames in enumerate(rows[1:]):
        listed, raw = flat.column("x")[row].as_py(), binary.column("x")[row].as_py()
        if frames is None:
            assert listed is None and raw is None
        else:
            assert np.array_equal(np.asarray(listed, np.float32), frames.reshape(-1))
            assert np.array_equal(np.frombuffer(raw, np.float32), frames.reshape(-1))
    assert flat.column("n").to_pylist() == binary.column("n").to_pylist() == [1, 2, 3, 4]
