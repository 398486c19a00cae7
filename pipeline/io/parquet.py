"""Parquet files written atomically, deterministically and checked against their schema.

* Atomic: a file is written to a temporary name in the same directory, flushed, fsync'ed and
  renamed over the target, so a reader (or a rerun after an interruption) never sees half a file.
  A writer killed outright (a lost dask worker) cannot remove its temporary file; the next
  successful write of the same target does (every output file has one writer at a time: its
  shard's task, run again when its worker is lost).
* Deterministic: fixed compression (zstd level 1), fixed row-group size, no timestamps: the same
  rows give the same bytes, so DVC caches hold across reruns. Column statistics are not written:
  per-frame arrays are nested lists whose min/max help no query, and they cost write time.
* Checked: the table must match its versioned schema (:mod:`pipeline.io.schema`).
"""

from __future__ import annotations

import glob
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable

import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

from pipeline.io.schema import check_schema

COMPRESSION = "zstd"
COMPRESSION_LEVEL = 1
ROW_GROUP_SIZE = 64


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: Mode of every written file: what ``open()`` would give (0644 under the usual umask 022), not
#: the 0600 of a temporary file.
FILE_MODE = 0o666 & ~_umask()


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file + fsync + rename): on any failure
    (a full disk, say) the old file, if any, is untouched, the temporary file is removed, and
    the ``OSError`` names ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, FILE_MODE)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
        for stale in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):  # left by a killed writer
            stale.unlink(missing_ok=True)
    except OSError as error:
        Path(tmp).unlink(missing_ok=True)
        raise OSError(error.errno, f"{error.strerror}: writing {path} ({len(data)} bytes) failed; "
                                   f"nothing was written there") from error
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | Path, obj: Any) -> None:
    """Atomic, deterministic (sorted keys, fixed indent) JSON file."""
    atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode())


def write_table(table: pa.Table, path: str | Path, schema: pa.Schema) -> None:
    """Check ``table`` against ``schema`` and write it atomically to ``path``."""
    check_schema(table.schema, schema, str(path))
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression=COMPRESSION, compression_level=COMPRESSION_LEVEL,
                   row_group_size=ROW_GROUP_SIZE, use_dictionary=False, write_statistics=False)
    atomic_write_bytes(path, sink.getvalue().to_pybytes())


def read_table(path: str | Path, schema: pa.Schema) -> pa.Table:
    """Read one Parquet file and check it against ``schema``."""
    table = pq.read_table(path)
    check_schema(table.schema, schema, str(path))
    return table


def shard_name(index: int) -> str:
    return f"part-{index:05d}.parquet"


def shard_paths(directory: str | Path) -> list[Path]:
    """The shards of a partition directory, in order."""
    return sorted(Path(directory).glob("part-*.parquet"))


def read_partitioned(root: str | Path, schema: pa.Schema, sources: Iterable[str] | None = None,
                     columns: list[str] | None = None, where: ds.Expression | None = None,
                     robots: Iterable[str] | None = None) -> pa.Table:
    """Every shard under a hive-partitioned ``root`` (``source=<name>/part-*.parquet``, or
    ``robot=<r>/source=<s>/...``), or with ``sources`` / ``robots`` only those sources' / robots'
    partitions (the others, which an earlier configuration may have left, are not opened), each
    checked against ``schema``, as one table with the partition columns added (an empty table of
    ``schema`` when there are no shards); ``columns`` and ``where`` (a pyarrow dataset
    expression) read only those columns and rows."""
    root = Path(root)
    tops = [root] if robots is None else [root / f"robot={r}" for r in sorted(robots)]
    dirs = tops if sources is None else [top / f"source={s}" for top in tops for s in sorted(sources)]
    paths = sorted(p for d in dirs for p in d.rglob("part-*.parquet"))
    for path in paths:
        check_schema(pq.read_schema(path), schema, str(path))
    if not paths:
        empty = schema.empty_table()
        return empty.select([c for c in columns if c in empty.column_names]) if columns else empty
    dataset = ds.dataset([str(p) for p in paths], format="parquet", partitioning="hive",
                         partition_base_dir=str(root))
    return dataset.to_table(columns=columns, filter=where)
