"""Benchmark ``scale``: the data stages end to end (ingest, curation, PhySINK on every robot of
``--robots``) on at least 100 hours of synthetic motion, with 1 and 2 dask workers, peak memory
per worker, hours of motion per core-hour and the projected wall time for the PHUMA dataset.

Ingest and curation process the whole synthetic dataset (``--hours``); retargeting processes
the first ``--retarget-chunks`` kept chunks for each robot (retargeting 100 hours takes hours of
CPU: its throughput per core is what matters, and a few hundred chunks, one curated shard of
8 clips' chunks per task, are enough to keep 2 workers balanced). Each (stage, workers) run gets a fresh ``LocalCluster`` (one
thread per worker), so a worker's peak resident memory (``ru_maxrss``, reported by every task)
is that stage's.

End to end per core: the core-seconds one frame of input motion costs, summed over stages, with
retargeting charged for the kept chunk frames per input frame that curation measured (chunks
overlap, and rejected motion is never retargeted); hours of motion per core-hour follow. The
projection for PHUMA (73 h, 76,000 clips, 7.9 million frames at 30 fps) on 64 cores: per stage,
its frames / (throughput of one worker x 64 x the parallel efficiency measured with 2 workers),
summed over stages. Storage: the Parquet bytes each stage wrote per frame it processed
(ingest and curation per input frame, retargeting per retargeted frame), and the projection for
PHUMA's frames (retargeting charged, as above, for the kept chunk frames per input frame).
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

from pipeline.bench import machine

PHUMA = {"hours": 73.0, "clips": 76_000, "frames": 7_900_000}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--hours", type=float, default=100.0, help="synthetic motion to ingest and curate")
    parser.add_argument("--retarget-chunks", type=int, default=480, help="kept chunks retargeted per robot")
    parser.add_argument("--robots", default="g1,h1_2")
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--cores", type=int, default=64, help="cores of the projected machine")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--workdir", type=Path,
                        help="a folder for the stages' shards: each pass (worker count) writes them into a "
                             "temporary folder inside it, removed after the pass (default: the system's "
                             "temporary directory; a 100-hour pass holds about 13 GB)")


def _measured(job: tuple[Callable[[Any], Any], Any]) -> tuple[Any, int, int]:
    """Run ``fn(item)``; return its result, this worker's peak RSS (bytes) and its pid."""
    fn, item = job
    result = fn(item)
    return result, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, os.getpid()


def _parquet_bytes(*directories: Path) -> int:
    """Bytes of the Parquet files under ``directories``."""
    return sum(p.stat().st_size for d in directories for p in d.rglob("*.parquet"))


def _stage(fn, items: list, workers: int, name: str) -> tuple[list, dict[str, float]]:
    from pipeline.parallel import ParallelConfig, executor

    with executor(ParallelConfig(workers=workers, progress=False), start_cluster=True) as run:
        start = time.perf_counter()
        out = run(_measured, [(fn, item) for item in items], name)
        seconds = time.perf_counter() - start
    peaks: dict[int, int] = {}
    for _, rss, pid in out:
        peaks[pid] = max(peaks.get(pid, 0), rss)
    return [r for r, _, _ in out], {"seconds": seconds, "peak_rss_mb_per_worker": max(peaks.values()) / 2**20}


def run(args: argparse.Namespace) -> dict[str, Any]:
    import pyarrow.parquet as pq
    from omegaconf import OmegaConf

    from pipeline.config import build, compose
    from pipeline.io.parquet import shard_name
    from pipeline.retarget.run import RetargetConfig
    from pipeline.robots.config import RobotConfig
    from pipeline.synthetic import SyntheticConfig
    from pipeline.curation.shards import curate_shard, curate_tasks
    from pipeline.readers.shards import ingest_shard, ingest_tasks
    from pipeline.retarget.shards import RetargetTask, retarget_shard

    mean_clip_s = sum(SyntheticConfig().duration_s) / 2
    kinds = len(SyntheticConfig().kinds)
    per_kind = max(1, int(round(args.hours * 3600 / mean_clip_s / kinds)))
    cfg = compose([f"sources.synthetic.generator.clips_per_kind={per_kind}"])
    robots = {name: build(RobotConfig, OmegaConf.to_container(cfg.robots[name], resolve=True))
              for name in args.robots.split(",")}
    retarget_cfg = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    workers = [int(w) for w in args.workers.split(",")]
    result: dict[str, Any] = {"benchmark": "scale", "machine": machine(), "clips_per_kind": per_kind,
                              "stages": {}, "phuma": PHUMA, "cores": args.cores}
    if args.workdir:
        args.workdir.mkdir(parents=True, exist_ok=True)
    for n in workers:
        with tempfile.TemporaryDirectory(dir=args.workdir) as tmp:
            dirs = {d: Path(tmp) / d for d in ("human", "checks", "curated", "report", "robot", "metrics", "frames")}
            for d in dirs.values():
                d.mkdir()
            ingested, ingest = _stage(ingest_shard, ingest_tasks(cfg, "synthetic", dirs["human"], dirs["checks"]), n, "ingest")
            frames = sum(r.frames for r in ingested)
            result["input_hours"] = sum(r.seconds for r in ingested) / 3600
            result["input_clips"] = sum(r.clips for r in ingested)
            curated, curate = _stage(curate_shard, curate_tasks(cfg, "synthetic", sorted(dirs["human"].glob("part-*.parquet")),
                                                                dirs["curated"], dirs["report"]), n, "curate")
            stages = [("ingest", ingest, frames, _parquet_bytes(dirs["human"], dirs["checks"])),
                      ("curate", curate, frames, _parquet_bytes(dirs["curated"], dirs["report"]))]
            for name, robot in robots.items():
                tasks, chunks = [], 0
                for i, path in enumerate(sorted(dirs["curated"].glob("part-*.parquet"))):
                    if chunks >= args.retarget_chunks:
                        break
                    chunks += pq.ParquetFile(path).metadata.num_rows
                    out = {d: dirs[d] / name / shard_name(i) for d in ("robot", "metrics", "frames")}
                    tasks.append(RetargetTask(shard=i, chunks_path=str(path), motion_path=str(out["robot"]),
                                              metrics_path=str(out["metrics"]), frames_path=str(out["frames"]),
                                              robot=robot, config=retarget_cfg, evaluate_chunks=0))
                retargeted, retarget = _stage(retarget_shard, tasks, n, f"retarget {name}")
                stages.append((f"retarget_{name}", retarget, sum(r.frames for r in retargeted),
                               _parquet_bytes(*(dirs[d] / name for d in ("robot", "metrics", "frames")))))
                result.setdefault("retarget_chunks", {})[name] = sum(r.chunks for r in retargeted)
            for name, stats, count, written in stages:
                entry = result["stages"].setdefault(name, {"frames": count, "bytes_written": written,
                                                           "bytes_per_frame": written / count})
                if entry["bytes_written"] != written:  # the stages write the same bytes with any worker count
                    raise RuntimeError(f"{name} wrote {written} bytes with {n} workers, {entry['bytes_written']} "
                                       f"with {workers[0]}")
                entry[f"workers_{n}"] = {**stats, "frames_per_second": count / stats["seconds"]}
            result["stages"]["curate"]["kept_chunks"] = sum(r.kept_chunks for r in curated)
            result["kept_chunk_frames_per_input_frame"] = sum(r.kept_frames for r in curated) / frames
        print(f"{n} worker(s): " + ", ".join(
            f"{s} {e[f'workers_{n}']['frames_per_second']:.0f} frames/s (peak {e[f'workers_{n}']['peak_rss_mb_per_worker']:.0f} MB)"
            for s, e in result["stages"].items()))
    total, core_seconds_per_frame, stored = 0.0, 0.0, 0.0
    kept = result["kept_chunk_frames_per_input_frame"]
    for name, entry in result["stages"].items():
        one = entry[f"workers_{workers[0]}"]["frames_per_second"] / workers[0]
        many = entry[f"workers_{workers[-1]}"]["frames_per_second"]
        efficiency = many / (one * workers[-1]) if len(workers) > 1 else 1.0
        share = kept if name.startswith("retarget") else 1.0  # stage frames per input frame
        seconds = PHUMA["frames"] * share / (one * args.cores * min(efficiency, 1.0))
        entry["parallel_efficiency"] = efficiency
        entry["projected_phuma_seconds"] = seconds
        entry["projected_phuma_gb"] = PHUMA["frames"] * share * entry["bytes_per_frame"] / 1e9
        total += seconds
        stored += entry["projected_phuma_gb"]
        core_seconds_per_frame += share / one
    result["projected_phuma_seconds"] = total
    result["projected_phuma_gb"] = stored
    result["core_seconds_per_input_frame"] = core_seconds_per_frame
    result["hours_of_motion_per_core_hour"] = 1.0 / (30.0 * core_seconds_per_frame)
    print(f"end to end ({', '.join(result['stages'])}): {result['hours_of_motion_per_core_hour']:.2f} hours of "
          f"motion per core-hour ({kept:.2f} kept chunk frames per input frame)")
    print(f"projected PHUMA ({PHUMA['frames']:,} frames) on {args.cores} cores: {total / 60:.1f} min "
          + ", ".join(f"{s} {e['projected_phuma_seconds'] / 60:.1f} min (efficiency {e['parallel_efficiency']:.2f})"
                      for s, e in result["stages"].items()))
    print("Parquet written per frame of each stage: " + ", ".join(
        f"{s} {e['bytes_per_frame'] / 1e3:.2f} kB" for s, e in result["stages"].items())
          + f"; projected for PHUMA: {stored:.1f} GB (" + ", ".join(
              f"{s} {e['projected_phuma_gb']:.1f}" for s, e in result["stages"].items()) + ")")
    return result
