"""Benchmark ``dialect``: the same recordings through another BVH dialect retarget the same.

Every clip of a BVH source (default: the CMU samples) is read as usual, then written by
:mod:`pipeline.export.bvh` into the ``cmu_daz`` dialect (a hip-height root, DAZ names, the toe
only as the foot's End Site, centimetres, a 0.5 s T-pose lead-in), read back through that
dialect's plain map (the skeleton checks calibrate the pelvis and cut the lead-in), and both
versions are curated and retargeted with PhySINK. Reported per robot: every quality figure of
both and their difference in percentage points (the goal is at most 1 point on each), and the
difference over the chunks both versions kept (a chunk is the same chunk when it starts at the
same frame of the same clip), which separates the retargeting's difference from curation's
(a chunk near a criterion's threshold may be kept in one version only).

A control reads the difference against the measurement's own resolution: the original clips
again, each joint moved by a smooth offset of ``--control-mm`` millimetres per axis (sines of
0.3-1 Hz, a fresh draw per ``--controls`` seed, each foot's toe base moved with its ankle and
the sole following the joints: :func:`wobbled`), well below the joint-centre error of motion
capture but not below every threshold (it adds up to 1.9 cm/s per axis, which can move a foot across the planted labels'
10 cm/s). Printed beside the dialect's difference: the least and greatest difference the
controls give each figure, and how far the re-export and the control move the joints
(:func:`displacement_mm`).

    python -m pipeline.bench dialect [--robots g1,h1_2] [--clips N] [--controls 10] [--control-mm 3]
                                     [--json out.json]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from pipeline.bench import machine
from pipeline.motion import HumanMotion
from pipeline.skeleton import JOINT_INDEX, NUM_JOINTS, SMPL_JOINTS

#: The figures compared (percentages).
FIGURES = ("motion_fidelity", "joint_feasibility", "non_floating", "non_penetration", "non_skating",
           "non_floating_planted", "non_penetration_planted", "non_skating_planted", "non_skating_all_contact")


def retarget_chunks(motions, robot_name: str, cfg,
                    source: str) -> tuple[dict[tuple[str, int], dict[str, float]], dict[tuple[str, int], str]]:
    """PhySINK's quality per kept chunk and the criteria that rejected each other chunk, both
    keyed by (clip id, first frame), on ``motions`` (canonical clips of ``source``) for one
    robot, curated here with the source's curation settings."""
    from pipeline.config import build
    from pipeline.curation.curate import curate_clip
    from pipeline.curation.shards import curation_config
    from pipeline.retarget.run import RetargetConfig, Retargeter
    from pipeline.robots.config import RobotConfig
    from pipeline.robots.model import load_robot

    curation = curation_config(cfg, source)
    config = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    robot = load_robot(build(RobotConfig, OmegaConf.to_container(cfg.robots[robot_name], resolve=True)))
    rt = Retargeter(robot, config)
    rows, rejected = {}, {}
    for motion in motions:
        for chunk in curate_clip(motion, curation).chunks:
            key = (motion.clip_id, chunk.start)
            if not chunk.kept:
                rejected[key] = ",".join(chunk.reasons)
                continue
            m = chunk.motion
            result = rt.run(config.method, m.joints.astype(np.float64), m.foot_points.astype(np.float64),
                            chunk.labels, m.fps, chunk.planted)
            rows[key] = result.quality.as_dict()
    return rows, rejected


def retarget_clips(motions, robot_name: str, cfg, source: str) -> dict[str, float]:
    """PhySINK's aggregate quality over every kept chunk (:func:`retarget_chunks`)."""
    from pipeline.retarget.metrics import aggregate

    return aggregate(list(retarget_chunks(motions, robot_name, cfg, source)[0].values()))


def reexported(motions, dialect, tmp: Path, options, lead_in_s: float = 0.5):
    """The clips written in ``dialect`` and read back through it, at the rate they were written
    with (their ``Frame Time``: a source's ``fps`` in ``options``, which would replace it, is
    dropped)."""
    from dataclasses import replace

    from pipeline.export.bvh import write_bvh
    from pipeline.readers.positional import read_bvh_motion

    options = replace(options, fps=None)
    out = []
    for motion in motions:
        path = write_bvh(motion, dialect, tmp / f"{motion.clip_id.replace('/', '__')}.bvh", lead_in_s=lead_in_s)
        out.append(read_bvh_motion(path, motion.clip_id, options))
    return out


def wobbled(motion: HumanMotion, amplitude_m: float, seed: int) -> HumanMotion:
    """``motion`` (canonical, Z-up, metres; a positional source's) with every joint moved by a
    smooth offset of at most ``amplitude_m`` per axis: ``amplitude_m sin(2 pi f t + phase)``
    with a frequency ``f`` of 0.3-1 Hz and a phase drawn per joint and axis from ``seed``. Each
    foot's toe base takes its ankle's offset, and its sole regions' points, which the clip's
    sole gives from the joints, follow: the foot moves as one rigid body, except on the frames
    whose foot axis is near vertical, where the knee (moved on its own) orients the sole.
    Rotations (``global_rot``) are kept. A clip posed from body-model parameters is refused:
    curation poses it anew from them, which would undo the wobble."""
    if motion.params is not None:
        raise ValueError(f"{motion.source_file}: clip {motion.clip_id} is posed from body-model parameters; "
                         "the wobble control is for positional sources")
    rng = np.random.default_rng(seed)
    frequency = rng.uniform(0.3, 1.0, (NUM_JOINTS, 3))
    phase = rng.uniform(0.0, 2.0 * np.pi, (NUM_JOINTS, 3))
    t = np.arange(motion.num_frames)[:, None, None] / motion.fps
    offset = (amplitude_m * np.sin(2.0 * np.pi * frequency * t + phase)).astype(np.float32)  # (T, 22, 3)
    for side in ("left", "right"):
        offset[:, JOINT_INDEX[f"{side}_foot"]] = offset[:, JOINT_INDEX[f"{side}_ankle"]]
    return motion.replace(joints=motion.joints + offset)


def displacement_mm(moved: list[HumanMotion], original: list[HumanMotion]) -> dict[str, float]:
    """Median over clips and frames of how far (mm, 3D) each SMPL joint of ``moved`` lies from
    the same frame of ``original``, and of the foot points (clips of equal length)."""
    joints = np.concatenate([np.linalg.norm(m.joints - o.joints, axis=-1) for m, o in zip(moved, original)])
    feet = np.concatenate([np.linalg.norm(m.foot_points - o.foot_points, axis=-1).reshape(-1)
                           for m, o in zip(moved, original)])
    out = {name: 1e3 * float(np.median(joints[:, i])) for i, name in enumerate(SMPL_JOINTS)}
    out["foot_points"] = 1e3 * float(np.median(feet))
    return out


def compare(source: str, robots: list[str], clips: int | None, overrides: list[str] = (), controls: int = 0,
            control_m: float = 0.003) -> dict[str, Any]:
    """Both versions' figures and their differences (points) per robot, and with ``controls``
    the differences that :func:`wobbled` originals (seeds 0 .. controls - 1) give."""
    from dataclasses import replace

    from pipeline.config import compose
    from pipeline.readers import reader_for
    from pipeline.readers.shards import ingest_tasks
    from pipeline.retarget.metrics import aggregate

    cfg = compose(["dataset=shared", *overrides])
    with tempfile.TemporaryDirectory() as tmp:
        tasks = ingest_tasks(cfg, source, Path(tmp), Path(tmp))
        files = [f for t in tasks for f in t.files][:clips]
        options = tasks[0].options
        original = [reader_for(tasks[0].reader)(Path(p), c, options) for p, c in files]
        dialect = options.skeleton_maps["cmu_daz"]
        other = reexported(original, dialect, Path(tmp), replace(options, skeleton_map="auto"))
    result: dict[str, Any] = {"source": source, "clips": [c for _, c in files], "dialect": dialect.name,
                              "calibrations": sorted({f"{f.check}: {f.severity}" for m in other for f in m.checks
                                                      if f.severity != "ok"}),
                              "reexport_displacement_mm": displacement_mm(other, original), "robots": {}}
    wobbles = [[wobbled(m, control_m, seed) for m in original] for seed in range(controls)]
    if wobbles:
        result["control_displacement_mm"] = displacement_mm(wobbles[0], original)

    def figures(rows: list[dict[str, float]]) -> dict[str, float]:
        pooled = aggregate(rows)
        return {k: pooled.get(k, float("nan")) for k in FIGURES}

    def only(keys: set, other_rejected: dict) -> list[str]:
        """Chunks one version kept and the other did not, with the other's rejection reasons
        (or "not cut there" where the other has no chunk starting at that frame)."""
        return [f"{c}@{t} ({other_rejected.get((c, t), 'not cut there')})" for c, t in sorted(keys)]

    for robot in robots:
        (rows_a, rejected_a), (rows_b, rejected_b) = (retarget_chunks(original, robot, cfg, source),
                                                      retarget_chunks(other, robot, cfg, source))
        both = sorted(set(rows_a) & set(rows_b))
        a, b = figures(list(rows_a.values())), figures(list(rows_b.values()))
        ca, cb = figures([rows_a[k] for k in both]), figures([rows_b[k] for k in both])
        result["robots"][robot] = {
            "original": a, "reexported": b, "difference_points": {k: b[k] - a[k] for k in FIGURES},
            "chunks": [len(rows_a), len(rows_b)],
            "only_original": only(set(rows_a) - set(rows_b), rejected_b),
            "only_reexported": only(set(rows_b) - set(rows_a), rejected_a),
            "common_chunks": len(both), "common_difference_points": {k: cb[k] - ca[k] for k in FIGURES}}
        if wobbles:
            runs = []
            for seed, motions in enumerate(wobbles):
                rows_c = retarget_chunks(motions, robot, cfg, source)[0]
                c = figures(list(rows_c.values()))
                runs.append({"seed": seed, "chunks": len(rows_c), "kept_by_both": len(set(rows_c) & set(rows_a)),
                             "difference_points": {k: c[k] - a[k] for k in FIGURES}})
            result["robots"][robot]["control"] = {
                "amplitude_m": control_m, "runs": runs,
                "range_points": {k: [min(r["difference_points"][k] for r in runs),
                                     max(r["difference_points"][k] for r in runs)] for k in FIGURES}}
    return result


def run(args: argparse.Namespace) -> dict[str, Any]:
    from pipeline.parallel import single_thread

    single_thread()
    result = compare(args.source, args.robots.split(","), args.clips, controls=args.controls,
                     control_m=args.control_mm / 1000.0)
    result["benchmark"], result["machine"] = "dialect", machine()
    print(f"{len(result['clips'])} clips of {result['source']} re-exported as {result['dialect']}; "
          f"calibrated: {', '.join(result['calibrations']) or 'nothing'}")
    for label, key in (("re-export", "reexport_displacement_mm"), ("control, seed 0", "control_displacement_mm")):
        if key in result:
            moved = result[key]
            print(f"  {label} moves the joints by (median, mm): " + ", ".join(
                f"{name} {moved[name]:.1f}" for name in ("pelvis", "left_hip", "left_knee", "left_ankle", "left_foot",
                                                          "spine1", "left_wrist", "foot_points")))
    for robot, entry in result["robots"].items():
        print(f"{robot}: chunks {entry['chunks'][0]} / {entry['chunks'][1]}, {entry['common_chunks']} kept by both "
              f"(only the original: {', '.join(entry['only_original']) or 'none'}; only the re-export: "
              f"{', '.join(entry['only_reexported']) or 'none'}); columns: original, re-export, difference, "
              f"difference on the chunks both kept" + (f", the {args.controls} controls' differences, least to "
                                                       f"greatest ({args.control_mm:g} mm wobble)" if args.controls else ""))
        control = entry.get("control", {}).get("range_points", {})
        for k in FIGURES:
            print(f"  {k:26s} {entry['original'][k]:6.2f} {entry['reexported'][k]:6.2f}  "
                  f"{entry['difference_points'][k]:+6.2f}  {entry['common_difference_points'][k]:+6.2f}"
                  + (f"  {control[k][0]:+6.2f} .. {control[k][1]:+6.2f}" if control else ""))
    return result


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--source", default="cmu_bvh")
    parser.add_argument("--robots", default="g1,h1_2")
    parser.add_argument("--clips", type=int, help="only the first N clips")
    parser.add_argument("--controls", type=int, default=10,
                        help="control runs of the original clips under a smooth wobble (0: none)")
    parser.add_argument("--control-mm", type=float, default=3.0, help="the control wobble's amplitude (mm)")
