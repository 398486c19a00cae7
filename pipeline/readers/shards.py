"""The ingest work unit: one shard of a source's files (or synthetic clip specs) read into
canonical human motion and written as one Parquet shard (:func:`ingest_shard`), and the units of
a configured source (:func:`ingest_tasks`). Bad inputs are recorded as rejections, never fatal."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline.body_models.smplx_body import model_file
from pipeline.config import build
from pipeline.errors import map_recording_failures
from pipeline.foot_geometry import SoleModel
from pipeline.io import schema
from pipeline.io.parquet import shard_name, write_table
from pipeline.io.tables import motions_to_table, skeleton_checks_table
from pipeline.readers import clip_id_for, discover_files, reader_for
from pipeline.readers.options import ReadOptions
from pipeline.readers.skeleton_map import load_skeleton_maps
from pipeline.synthetic import ClipSpec, SyntheticConfig, clip_specs, generate


@dataclass(frozen=True)
class IngestTask:
    """Read ``files`` (path, clip id) with ``reader`` -- or generate ``specs`` -- into one shard."""

    shard: int
    out_path: str
    checks_path: str
    reader: str
    files: tuple[tuple[str, str], ...] = ()
    options: ReadOptions = field(default_factory=ReadOptions)
    specs: tuple[ClipSpec, ...] = ()
    synthetic: SyntheticConfig | None = None
    sole: SoleModel = field(default_factory=SoleModel)


@dataclass(frozen=True)
class IngestResult:
    """Counts of one shard: canonical ``frames`` (at the target rate) and ``source_frames``
    (at the sources' own rates)."""

    shard: int
    clips: int
    frames: int
    source_frames: int
    seconds: float
    rejects: list[dict[str, str]]


def ingest_shard(task: IngestTask) -> IngestResult:
    if task.synthetic is not None:
        synthetic = task.synthetic
        motions, rejects = map_recording_failures(
            lambda spec: generate(spec, synthetic, task.sole), task.specs, "ingest",
            lambda spec: f"synthetic://{spec.clip_id}")
    else:
        read = reader_for(task.reader)
        motions, rejects = map_recording_failures(
            lambda file: read(Path(file[0]), file[1], task.options), task.files, "ingest",
            lambda file: file[0])
    write_table(motions_to_table(motions), task.out_path, schema.HUMAN_MOTION)
    write_table(skeleton_checks_table(motions), task.checks_path, schema.SKELETON_CHECKS)
    return IngestResult(
        task.shard, len(motions), sum(m.num_frames for m in motions),
        sum(int(round((m.num_frames - 1) * m.source_fps / m.fps)) + 1 for m in motions),
        sum(m.duration_s for m in motions), rejects)


def _shards(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)] or [[]]


#: What a catalog entry's ``read`` may hold, by reader (``reader`` itself always).
READ_KEYS = {"synthetic": (), "bvh": ("skeleton_map", "fps"), "asf_amc": ("skeleton_map", "fps"),
             "joint_array": ("skeleton_map", "fps"), "smpl_params": ("fps", "up_axis")}


def read_settings(source: str, read: object) -> dict:
    """A catalog entry's ``read`` settings, checked before any file is read: a known reader, only
    the keys that reader uses, a positive ``fps``, an ``up_axis`` of y or z. A ValueError names
    the entry and the key."""
    if not isinstance(read, dict) or "reader" not in read:
        raise ValueError(f"catalog entry {source!r}: read must be a mapping with a reader, e.g. "
                         f"{{reader: bvh, skeleton_map: auto}}, not {read!r}")
    reader = read["reader"]
    if not isinstance(reader, str) or reader not in READ_KEYS:
        raise ValueError(f"catalog entry {source!r}: unknown reader {reader!r}; known: {sorted(READ_KEYS)}")
    unknown = sorted(set(read) - {"reader", *READ_KEYS[reader]})
    if unknown:
        raise ValueError(f"catalog entry {source!r}: reader {reader} takes {list(READ_KEYS[reader])}, not {unknown}")
    fps = read.get("fps")
    if fps is not None and (isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 0 < fps < math.inf):
        raise ValueError(f"catalog entry {source!r}: fps must be a positive number (Hz), not {fps!r}")
    if not isinstance(read.get("skeleton_map", "auto"), str):
        raise ValueError(f"catalog entry {source!r}: skeleton_map must be a map's name or auto, not {read['skeleton_map']!r}")
    if read.get("up_axis") not in (None, "y", "z"):
        raise ValueError(f"catalog entry {source!r}: up_axis must be y or z, not {read['up_axis']!r}")
    return dict(read)


def _chosen_map(source: str, reader: str, name: str, maps: dict) -> str:
    """A catalog entry's ``skeleton_map``: ``auto`` or a loaded map of the reader's format (a
    joint-array source needs a named map with ``joint_names``)."""
    if reader == "smpl_params":
        return name
    if name == "auto":
        if reader == "joint_array":
            raise ValueError(f"catalog entry {source!r}: joint arrays need a named skeleton_map with joint_names, "
                             f"not auto; known: {sorted(n for n, m in maps.items() if m.joint_names)}")
        return name
    if name not in maps:
        raise ValueError(f"catalog entry {source!r}: unknown skeleton_map {name!r}; known: {sorted(maps)}")
    chosen = maps[name]
    if chosen.format != reader or (reader == "joint_array" and chosen.joint_names is None):
        raise ValueError(f"catalog entry {source!r}: skeleton_map {name!r} is a {chosen.format} map"
                         + (" without joint_names" if chosen.format == reader else "") + f", not one for reader {reader}")
    return name


def ingest_tasks(cfg: DictConfig, source: str, out_dir: Path, checks_dir: Path) -> list[IngestTask]:
    """Work units of a configured source (the composed config, see ``conf/``): its files, or
    its synthetic clip specs, in shards of ``ingest.clips_per_shard``, written to ``out_dir``
    (motion) and ``checks_dir`` (skeleton checks)."""
    src = OmegaConf.to_container(cfg.sources[source], resolve=True)
    read = read_settings(source, src.get("read"))
    reader = read.pop("reader")
    per_shard = int(cfg.ingest.clips_per_shard)
    if reader == "synthetic":
        generator = dict(src["generator"])
        sole = build(SoleModel, generator.pop("sole", {}))
        synthetic = build(SyntheticConfig, generator)
        return [IngestTask(shard=i, out_path=str(out_dir / shard_name(i)), checks_path=str(checks_dir / shard_name(i)),
                           reader=reader, specs=tuple(part), synthetic=synthetic, sole=sole)
                for i, part in enumerate(_shards(clip_specs(synthetic), per_shard))]
    body = OmegaConf.to_container(cfg.body_model, resolve=True)
    if reader == "smpl_params" and body["name"] == "smplx":
        model_file(body["model_dir"], "neutral")  # fail now, naming the missing file
    maps = load_skeleton_maps(list(cfg.ingest.skeleton_map_dirs))
    skeleton_map = _chosen_map(source, reader, read.get("skeleton_map", "auto"), maps)
    options = ReadOptions(
        target_fps=float(cfg.ingest.target_fps), min_fps=float(cfg.ingest.min_fps),
        max_fps=float(cfg.ingest.max_fps), fps=read.get("fps"), skeleton_map=skeleton_map, skeleton_maps=maps,
        body_model=body["name"], body_model_dir=body["model_dir"], up_axis=read.get("up_axis"),
    )
    root = Path(src["path"])
    files = [(str(p), clip_id_for(root, p)) for p in discover_files(root, reader)]
    return [IngestTask(shard=i, out_path=str(out_dir / shard_name(i)), checks_path=str(checks_dir / shard_name(i)),
                       reader=reader, files=tuple(part), options=options)
            for i, part in enumerate(_shards(files, per_shard))]
