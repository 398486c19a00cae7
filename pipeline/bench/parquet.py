"""Benchmark ``parquet``: what the stored layout of per-frame arrays costs ingest and curation.

A source's human-motion and curated-chunk shards are made exactly as the stages make them
(ingest, then curation, into a temporary directory), and each table is encoded into memory and
decoded back (``pyarrow.parquet.write_table`` / ``read_table``, best of ``--repeats`` (20), one
thread) in the stored layout and in alternatives that keep the same values:

* ``nested``: what the stages write, a ``list<fixed_size_list<float32, width>>`` per row (each
  frame one fixed-size list: pandas sees a list of frames), zstd level 1 with the options of
  :func:`pipeline.io.parquet.write_table` (:data:`STORED`: its codec, level and row-group size
  are that module's constants; the benchmark checks that they write the first shard of each
  table with the stage's codecs, encodings, dictionary and statistics settings and compressed
  sizes); also with lz4 and uncompressed;
* ``flat``: one ``list<float32>`` per row, the frames concatenated (the width is the schema's);
* ``binary``: one ``large_binary`` per row, the frames' float32 bytes (opaque to pandas and to
  Parquet's own statistics), zstd level 1 and uncompressed.

Boolean per-frame arrays are converted the same way (bytes for ``binary``). Reported per table
and layout: megabytes, encode and decode milliseconds, and the microseconds per frame of human
motion of the stages' three large Parquet operations (ingest encodes the human motion,
curation decodes it and encodes the curated chunks; the skeleton checks and the chunk report
they also write are small and left out), against the 10 microseconds a frame has in all at
100,000 output frames per second per core. Each table is timed as one file (the stages write
one per shard), so per-file overheads are left out.

    python -m pipeline.bench parquet [--source synthetic] [--repeats 20] [--json out.json] [overrides ...]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from pipeline.bench import machine
from pipeline.io.parquet import COMPRESSION, COMPRESSION_LEVEL, ROW_GROUP_SIZE, shard_paths


def _per_frame(column: pa.ChunkedArray) -> tuple[pa.ListArray, int] | None:
    """The column as one ``list<fixed_size_list>`` array starting at offset 0 and its width,
    or ``None`` for a column of another type."""
    if not (pa.types.is_list(column.type) and pa.types.is_fixed_size_list(column.type.value_type)):
        return None
    array = column.combine_chunks()
    if array.offset or array.offsets[0].as_py():
        array = pa.concat_arrays([array])  # a copy that starts at 0
    return array, column.type.value_type.list_size


def _values(array: pa.ListArray) -> np.ndarray:
    """The leaf values of a ``list<fixed_size_list>`` array, frame after frame."""
    return array.values.flatten().to_numpy(zero_copy_only=False)


def _per_frame_columns(table: pa.Table, convert: Callable[[pa.ListArray, int], pa.Array]) -> pa.Table:
    """``table`` with every per-frame column replaced by ``convert(array, width)``."""
    columns = {}
    for name in table.column_names:
        found = _per_frame(table.column(name))
        columns[name] = table.column(name) if found is None else convert(*found)
    return pa.table(columns)


def _value_offsets(array: pa.ListArray, width: int, itemsize: int = 1) -> np.ndarray:
    """Each row's first value (times ``itemsize`` bytes) in the concatenated values, int64."""
    return array.offsets.to_numpy().astype(np.int64) * width * itemsize


def _flat(array: pa.ListArray, width: int) -> pa.Array:
    """One ``list<value>`` per row: the row's frames concatenated."""
    offsets = _value_offsets(array, width)
    if offsets[-1] > np.iinfo(np.int32).max:
        raise ValueError(f"{offsets[-1]} values do not fit a list array's int32 offsets")
    offsets = pa.array(offsets.astype(np.int32))
    return pa.ListArray.from_arrays(offsets, pa.array(_values(array), array.type.value_type.value_type),
                                    mask=array.is_null() if array.null_count else None)


def _binary(array: pa.ListArray, width: int) -> pa.Array:
    """One ``large_binary`` per row: the row's values as bytes."""
    values = _values(array)
    values = values.astype(np.uint8) if values.dtype == np.bool_ else values
    offsets = _value_offsets(array, width, values.itemsize)
    validity = array.buffers()[0] if array.null_count else None
    return pa.Array.from_buffers(pa.large_binary(), len(array),
                                 [validity, pa.py_buffer(offsets), pa.py_buffer(values.tobytes())])


def flat_lists(table: pa.Table) -> pa.Table:
    """Every per-frame column as one ``list<value>`` per row (the frames concatenated)."""
    return _per_frame_columns(table, _flat)


def binary_rows(table: pa.Table) -> pa.Table:
    """Every per-frame column as one ``large_binary`` per row: the frames' values as bytes
    (float32, or one byte per boolean)."""
    return _per_frame_columns(table, _binary)


#: The options :func:`pipeline.io.parquet.write_table` writes with.
STORED: dict[str, Any] = {"compression": COMPRESSION, "compression_level": COMPRESSION_LEVEL,
                          "row_group_size": ROW_GROUP_SIZE, "use_dictionary": False, "write_statistics": False}

#: (layout, conversion from the stored table, options over STORED)
LAYOUTS: tuple[tuple[str, Callable[[pa.Table], pa.Table], dict[str, Any]], ...] = (
    ("nested, zstd 1 (stored)", lambda t: t, {}),
    ("nested, lz4", lambda t: t, {"compression": "lz4", "compression_level": None}),
    ("nested, uncompressed", lambda t: t, {"compression": "none", "compression_level": None}),
    ("flat, zstd 1", flat_lists, {}),
    ("binary, zstd 1", binary_rows, {}),
    ("binary, uncompressed", binary_rows, {"compression": "none", "compression_level": None}),
)


def time_layout(table: pa.Table, options: dict[str, Any], repeats: int) -> dict[str, float]:
    """Megabytes, and the best encode and decode seconds over ``repeats`` (at least 1), of
    ``table`` written into memory with ``options`` and read back."""
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1, not {repeats}")
    encode = decode = float("inf")
    for _ in range(repeats):
        sink = pa.BufferOutputStream()
        start = time.perf_counter()
        pq.write_table(table, sink, **options)
        buffer = sink.getvalue()
        middle = time.perf_counter()
        back = pq.read_table(pa.BufferReader(buffer))
        end = time.perf_counter()
        encode, decode = min(encode, middle - start), min(decode, end - middle)
    if not back.equals(table):
        raise AssertionError("a table did not read back equal to what was written")
    return {"megabytes": buffer.size / 1e6, "encode_s": encode, "decode_s": decode}


def _layout(metadata: pq.FileMetaData) -> list[tuple[Any, ...]]:
    """How a Parquet file is laid out: per row group its rows and, per column chunk, the codec,
    the encodings, whether it has a dictionary page and statistics, and its compressed size
    (which a different compression level or page size changes)."""
    out = []
    for g in range(metadata.num_row_groups):
        group = metadata.row_group(g)
        columns = (group.column(i) for i in range(group.num_columns))
        out.append((group.num_rows, *((c.path_in_schema, c.compression, c.encodings, c.has_dictionary_page,
                                       c.is_stats_set, c.total_compressed_size) for c in columns)))
    return out


def stage_tables(overrides: list[str], source: str, root: Path) -> dict[str, pa.Table]:
    """The human-motion and curated-chunk tables of ``source``, made by the stages' own shard
    functions under ``root``; fails if :data:`STORED` does not lay out the first shard of each
    as the stage did (:func:`_layout`)."""
    from pipeline.config import compose
    from pipeline.curation.shards import curate_shard, curate_tasks
    from pipeline.readers.shards import ingest_shard, ingest_tasks

    cfg = compose(overrides)
    human, curated, report = (root / d for d in ("human", "curated", "report"))
    for task in ingest_tasks(cfg, source, human, root / "checks"):
        ingest_shard(task)
    for task in curate_tasks(cfg, source, shard_paths(human), curated, report):
        curate_shard(task)
    tables = {}
    for kind, directory in (("human_motion", human), ("curated", curated)):
        paths = shard_paths(directory)
        first = pq.read_table(paths[0])
        sink = pa.BufferOutputStream()
        pq.write_table(first, sink, **STORED)
        written = pq.ParquetFile(pa.BufferReader(sink.getvalue())).metadata
        if _layout(written) != _layout(pq.ParquetFile(paths[0]).metadata):
            raise AssertionError(f"{paths[0]}: the benchmark's stored-layout options do not write the stage's "
                                 "layout; update STORED to pipeline.io.parquet.write_table's options")
        tables[kind] = pa.concat_tables([first] + [pq.read_table(p) for p in paths[1:]])
    return tables


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Every layout of :data:`LAYOUTS` on the source's two tables; prints and returns them."""
    from pipeline.parallel import single_thread

    single_thread()
    pa.set_cpu_count(1)
    pa.set_io_thread_count(1)
    with tempfile.TemporaryDirectory() as tmp:
        tables = stage_tables(list(args.overrides), args.source, Path(tmp))
    frames = {kind: int(pc.sum(t.column("num_frames")).as_py()) for kind, t in tables.items()}
    rows = []
    for layout, convert, options in LAYOUTS:
        row: dict[str, Any] = {"layout": layout}
        for kind, table in tables.items():
            row[kind] = time_layout(convert(table), {**STORED, **options}, args.repeats)
        human, curated = row["human_motion"], row["curated"]
        row["stage_us_per_human_frame"] = 1e6 * (human["encode_s"] + human["decode_s"]
                                                 + curated["encode_s"]) / frames["human_motion"]
        rows.append(row)
    print(f"{args.source}: human motion {frames['human_motion']} frames in {tables['human_motion'].num_rows} rows, "
          f"curated chunks {frames['curated']} frames in {tables['curated'].num_rows} rows; "
          "MB, encode ms, decode ms per table; the stages' Parquet microseconds per human frame "
          "(10 in all at 100,000 frames/s)")
    for row in rows:
        cells = [f"{kind} {row[kind]['megabytes']:6.2f} MB {1e3 * row[kind]['encode_s']:7.1f} "
                 f"{1e3 * row[kind]['decode_s']:7.1f}" for kind in tables]
        print(f"  {row['layout']:26s}  " + "  ".join(cells) + f"   {row['stage_us_per_human_frame']:6.2f} us/frame")
    return {"benchmark": "parquet", "machine": machine(), "source": args.source,
            "overrides": list(args.overrides), "frames": frames,
            "rows_per_table": {k: t.num_rows for k, t in tables.items()}, "layouts": rows}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--source", default="synthetic")
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("overrides", nargs="*", help="Hydra overrides (dataset=shared for the real samples)")
