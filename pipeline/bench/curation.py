"""Benchmark ``curation``: ingest + curation throughput per source, one core, one thread, with the real
samples of ``$PHUMA_SHARED/motions`` (default ``../shared``) and the synthetic source, and the
dask speed-up of 2 workers over 1. Each source runs in a fresh process (so peak memory is that
source's own), writing its Parquet shards to a temporary directory exactly as the stages do:
one first pass, timed apart (``first_pass_s``: the process's first use of its code paths and
its first allocations), then repeatedly until ``--min-seconds`` of work, the throughput a
long-running stage worker has. Frames per second count canonical 30 fps frames
("out") and source frames ("in"); body-model loading is timed apart from the per-frame work.
Reported beside it: the share of the work spent encoding and reading Parquet, and for the text
formats (BVH, ASF/AMC) the share spent reading the text and running the forward kinematics at
the source rate (:data:`TIMED_CALLS`; ``text_and_kinematics_share``), with the out frames/s the
rest of the work alone gives (``fps_out_without_text_and_kinematics``: the most that a faster
text reader and kinematics, compiled or not, could bring).
"""

from __future__ import annotations

import argparse
import multiprocessing
import resource
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.bench import machine


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _result(queue: Any, proc: Any, source: str) -> dict[str, Any]:
    """The child's report, or an error naming the source if the child died without one."""
    import queue as queues

    while True:
        alive = proc.is_alive()  # read before waiting: a row put just before exiting is still got
        try:
            row = queue.get(timeout=1.0)
        except queues.Empty:
            if alive:
                continue
            raise RuntimeError(f"curation benchmark of source {source!r} failed (exit code {proc.exitcode}); "
                               "its traceback is above") from None
        proc.join()
        return row


#: (key, module, function): the calls :func:`timed_calls` times apart in a source's process.
#: Parquet encoding (``pyarrow.parquet.write_table`` into memory, compression included; the
#: file write is not counted) and reading (``read_table``: the file read and its decoding), which
#: the stages call through the ``pyarrow.parquet`` module; the text readers' two costs at the
#: source rate: reading the text into numbers (the file read, decoding, the BVH hierarchy or the
#: ASF skeleton, the motion values; the functions :mod:`pipeline.readers.positional` imports and
#: calls) and the forward kinematics that the anti-aliased resampling needs at that rate (called
#: inside :mod:`pipeline.readers.bvh` and :mod:`pipeline.readers.asf_amc`).
TIMED_CALLS = (
    ("parquet_encode", "pyarrow.parquet", "write_table"),
    ("parquet_read", "pyarrow.parquet", "read_table"),
    ("text_read", "pipeline.readers.positional", "read_bvh"),
    ("text_read", "pipeline.readers.positional", "read_asf"),
    ("text_read", "pipeline.readers.positional", "read_amc"),
    ("source_kinematics", "pipeline.readers.bvh", "forward_kinematics"),
    ("source_kinematics", "pipeline.readers.asf_amc", "_forward_kinematics"),
)


@contextmanager
def timed_calls(calls: tuple[tuple[str, str, str], ...] = TIMED_CALLS) -> Iterator[dict[str, float]]:
    """Seconds spent in the functions of each key of ``calls`` while the context is open,
    accumulated in the yielded dict: each function is replaced in its module by a timing
    wrapper, so only calls through the module's attribute are seen (the stages' and readers'
    own calls are), and restored on exit. Time is exclusive: a timed call inside another (the
    AMC reader's forward kinematics) counts for its own key only."""
    import importlib

    spent = dict.fromkeys((key for key, _, _ in calls), 0.0)
    inner: list[float] = []  # per open timed call: the seconds of the timed calls inside it
    originals = []

    def timed(fn: Any, key: str) -> Any:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            inner.append(0.0)
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - start
                spent[key] += elapsed - inner.pop()
                if inner:
                    inner[-1] += elapsed
        return wrapper

    try:
        for key, module_name, name in calls:
            module = importlib.import_module(module_name)
            originals.append((module, name, getattr(module, name)))
            setattr(module, name, timed(getattr(module, name), key))
        yield spent
    finally:
        for module, name, fn in reversed(originals):
            setattr(module, name, fn)


def time_source(cfg: Any, source: str, min_seconds: float) -> dict[str, Any]:
    """Ingest and curate ``source`` of the composed config ``cfg`` into a temporary directory,
    as the stages do: one first pass (``first_pass_s``), then repeatedly until ``min_seconds``
    of work, once at least; the means per pass of the repeats, and the seconds per pass spent in
    each key of :data:`TIMED_CALLS` (``<key>_s``; the first pass not counted)."""
    from pipeline.curation.planted import contact_validation
    from pipeline.curation.shards import curate_shard, curate_tasks
    from pipeline.readers.shards import ingest_shard, ingest_tasks

    baseline = _rss_mb()
    totals = {"ingest_s": 0.0, "curate_s": 0.0, "repeats": 0}
    first_pass_s = None
    with tempfile.TemporaryDirectory() as tmp, timed_calls() as spent:
        root = Path(tmp)
        while totals["ingest_s"] + totals["curate_s"] < min_seconds or totals["repeats"] == 0:
            human, curated, report = (root / d for d in ("human", "curated", "report"))
            for d in (human, curated, report):
                d.mkdir(exist_ok=True)
            start = time.perf_counter()
            ingested = [ingest_shard(t) for t in ingest_tasks(cfg, source, human, human.parent / "checks")]
            middle = time.perf_counter()
            cured = [curate_shard(t) for t in curate_tasks(cfg, source, sorted(human.glob("part-*.parquet")),
                                                          curated, report)]
            end = time.perf_counter()
            if first_pass_s is None:  # not counted in the throughput, nor in the timed calls
                first_pass_s = end - start
                spent.update(dict.fromkeys(spent, 0.0))
                continue
            totals["ingest_s"] += middle - start
            totals["curate_s"] += end - middle
            totals["repeats"] += 1
    rejects = sum(len(r.rejects) for r in ingested) + sum(len(r.rejects) for r in cured)
    repeats = totals["repeats"]
    return {
        "source": source, "reader": str(cfg.sources[source].read.reader),
        "body_model": str(cfg.body_model.name) if cfg.sources[source].read.reader == "smpl_params" else None,
        "clips": sum(r.clips for r in ingested), "frames_out": sum(r.frames for r in ingested),
        "frames_in": sum(r.source_frames for r in ingested), "hours": sum(r.seconds for r in ingested) / 3600,
        "chunks": sum(r.chunks for r in cured), "kept_chunks": sum(r.kept_chunks for r in cured),
        "rejects": rejects, "repeats": repeats,
        "ingest_s": totals["ingest_s"] / repeats, "curate_s": totals["curate_s"] / repeats,
        "first_pass_s": first_pass_s, **{f"{key}_s": seconds / repeats for key, seconds in spent.items()},
        "peak_rss_mb": _rss_mb(), "rss_over_baseline_mb": _rss_mb() - baseline,
        "contact_validation": contact_validation([r.contact_counts for r in cured]),
    }


def _run_source(overrides: list[str], source: str, min_seconds: float, queue: Any) -> None:
    """Child process: time ingest and curation of one source (:func:`time_source`), the
    body-model load apart; report through ``queue``."""
    from pipeline.config import compose
    from pipeline.parallel import single_thread

    single_thread()
    cfg = compose(overrides)
    loaded = time.perf_counter()
    if cfg.sources[source].read.reader == "smpl_params":
        from pipeline.body_models import get_body_model

        get_body_model(cfg.body_model.name, cfg.body_model.model_dir)
    load_s = time.perf_counter() - loaded
    queue.put({**time_source(cfg, source, min_seconds), "model_load_s": load_s})


def _busy(iterations: int) -> float:
    """Pure single-thread numpy work; returns its own duration."""
    a = np.random.default_rng(0).random((200, 200))
    start = time.perf_counter()
    for _ in range(iterations):
        a = np.tanh(a @ a.T / 200.0)
    return time.perf_counter() - start


def _hardware_scaling(processes: int, iterations: int = 400) -> float:
    """Speed-up the machine itself gives ``processes`` CPU-bound processes (a control for the
    dask figure: shared or throttled virtual cores give much less than ``processes``)."""
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        pool.map(_busy, [1] * processes)
        start = time.perf_counter()
        pool.map(_busy, [iterations])
        one = time.perf_counter() - start
        start = time.perf_counter()
        pool.map(_busy, [iterations] * processes)
        many = time.perf_counter() - start
    return processes * one / many


def _speedup(clips_per_kind: int, workers: list[int]) -> dict[str, Any]:
    """Wall time of ingest + curation of a synthetic dataset with 1..n dask workers (cluster
    start and a warm-up of each kind, one unit per worker, excluded)."""
    from pipeline.config import compose
    from pipeline.parallel import ParallelConfig, executor
    from pipeline.curation.shards import curate_shard, curate_tasks
    from pipeline.readers.shards import ingest_shard, ingest_tasks

    cfg = compose([f"sources.synthetic.generator.clips_per_kind={clips_per_kind}"])
    out: dict[str, Any] = {"clips_per_kind": clips_per_kind}
    for n in workers:
        with tempfile.TemporaryDirectory() as tmp, executor(ParallelConfig(workers=n, progress=False),
                                                         start_cluster=True) as run:
            dirs = {d: Path(tmp) / d for d in ("warm", "warm_out", "human", "curated", "report")}
            for d in dirs.values():
                d.mkdir()
            warm = ingest_tasks(cfg, "synthetic", dirs["warm"], dirs["warm"] / "checks")[:n]
            run(ingest_shard, warm, "warm-up")
            run(curate_shard, curate_tasks(cfg, "synthetic", [Path(t.out_path) for t in warm], dirs["warm_out"],
                                           dirs["warm_out"]), "warm-up")
            start = time.perf_counter()
            ingested = run(ingest_shard, ingest_tasks(cfg, "synthetic", dirs["human"], dirs["human"] / "checks"), "ingest")
            run(curate_shard, curate_tasks(cfg, "synthetic", sorted(dirs["human"].glob("part-*.parquet")),
                                           dirs["curated"], dirs["report"]), "curate")
            out[f"workers_{n}_s"] = time.perf_counter() - start
        out["frames"] = sum(r.frames for r in ingested)
    if len(workers) > 1:
        out["speedup"] = out[f"workers_{workers[0]}_s"] / out[f"workers_{workers[-1]}_s"]
        out["hardware_speedup_control"] = _hardware_scaling(workers[-1])
    return out


def run(args: argparse.Namespace) -> dict[str, Any]:
    ctx = multiprocessing.get_context("spawn")
    sources: list[tuple[list[str], str]] = [
        ([f"sources.synthetic.generator.clips_per_kind={args.synthetic_clips_per_kind}"], "synthetic")]
    if not args.skip_shared:
        from pipeline.config import compose

        shared = ["dataset=shared"]
        sources += [(shared, s) for s in compose(shared).sources]
    rows = []
    for overrides, source in sources:
        queue = ctx.Queue()
        proc = ctx.Process(target=_run_source, args=(overrides, source, args.min_seconds, queue))
        proc.start()
        row = _result(queue, proc, source)
        work = row["ingest_s"] + row["curate_s"]
        row["fps_out_per_core"] = row["frames_out"] / work
        row["fps_in_per_core"] = row["frames_in"] / work
        row["ingest_fps_out"] = row["frames_out"] / row["ingest_s"]
        row["curate_fps_out"] = row["frames_out"] / row["curate_s"]
        row["parquet_share"] = (row["parquet_encode_s"] + row["parquet_read_s"]) / work
        reading = row["text_read_s"] + row["source_kinematics_s"]
        row["text_and_kinematics_share"] = reading / work
        row["fps_out_without_text_and_kinematics"] = row["frames_out"] / (work - reading)
        rows.append(row)
        print(f"{source:16s} {row['frames_out']:8d} frames  ingest {row['ingest_fps_out']:9.0f}/s  "
              f"curate {row['curate_fps_out']:9.0f}/s  total {row['fps_out_per_core']:9.0f} out/s "
              f"({row['fps_in_per_core']:9.0f} in/s)  parquet {row['parquet_share']:4.0%}  "
              f"text and kinematics {row['text_and_kinematics_share']:4.0%} "
              f"({row['fps_out_without_text_and_kinematics']:7.0f} out/s without)  "
              f"peak {row['peak_rss_mb']:6.0f} MB  first pass {row['first_pass_s']:.2f} s  "
              f"contact F1 {row['contact_validation']['f1'] or float('nan'):.3f}", flush=True)
    result = {"benchmark": "curation", "machine": machine(), "sources": rows}
    if args.workers:
        result["dask"] = _speedup(args.speedup_clips_per_kind, [int(w) for w in args.workers.split(",")])
        d = result["dask"]
        print(f"dask: {d['frames']} synthetic frames, " + ", ".join(
            f"{k}={v:.2f}" for k, v in d.items() if k.endswith(("_s", "speedup", "control"))))
    return result


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--min-seconds", type=float, default=3.0,
                        help="repeat each source until this much work was timed")
    parser.add_argument("--synthetic-clips-per-kind", type=int, default=8)
    parser.add_argument("--skip-shared", action="store_true", help="synthetic data only")
    parser.add_argument("--workers", default="1,2", help="dask worker counts for the speed-up ('' to skip)")
    parser.add_argument("--speedup-clips-per-kind", type=int, default=24)
