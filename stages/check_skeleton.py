"""Check a source's skeleton map before ingesting it (a command, not a DVC stage).

    python -m stages.check_skeleton ../shared/motions/cmu_bvh
    python -m stages.check_skeleton my_clip.bvh --map my_studio --out skeleton_check/
    python -m stages.check_skeleton arrays/ --reader joint_array --map smpl22 --fps 20

Reads every file (a file, or every matching file under a folder) as ingest would, with the map
(``--map``, default ``auto``: chosen by joint names) and the maps in ``ingest.skeleton_map_dirs``,
then prints, per clip, what the skeleton checks found (:mod:`pipeline.readers.skeleton_checks`:
units, up axis, left/right, spine order, pelvis against the hip joints, limb ratios, stance
heights of the ankle and toe, frame rate, T-pose lead-in), what was calibrated, and why a clip
would be refused, with the fix. For each clip it writes ``<out>/<clip>.png``: the mapped skeleton
(front and side views, left in blue, right in red) on its first frame and on a stance frame.
Trailing arguments are Hydra overrides (``ingest.skeleton_map_dirs=[...]``). Exit status 1 when
any clip is refused.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from pipeline.config import compose
from pipeline.curation.planted import PlantedConfig, planted_labels
from pipeline.errors import InputError
from pipeline.readers import READERS, clip_id_for, discover_files, reader_for
from pipeline.readers.options import ReadOptions
from pipeline.readers.skeleton_map import load_skeleton_maps
from pipeline.skeleton import SMPL_JOINTS, SMPL_PARENTS

SUFFIX_READER = {".bvh": "bvh", ".amc": "asf_amc", ".npy": "joint_array"}


def picture(joints: np.ndarray, fps: float, title: str, path: Path) -> None:
    """Front (y-z) and side (x-z) views of the skeleton on the first frame and on the frame
    with the most planted foot regions (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    planted = planted_labels(joints, fps, PlantedConfig()).sum(axis=1)
    frames = {"first frame": 0, f"stance frame {int(np.argmax(planted))}": int(np.argmax(planted))}
    fig, axes = plt.subplots(1, 4, figsize=(12, 4))
    for col, (label, t) in enumerate(frames.items()):
        for view, (h, name) in enumerate(((1, "front (y, z)"), (0, "side (x, z)"))):
            ax = axes[2 * col + view]
            pose = joints[t] - joints[t, 0] * np.array([1.0, 1.0, 0.0])
            for child, parent in enumerate(SMPL_PARENTS):
                if parent < 0:
                    continue
                name_c = SMPL_JOINTS[child]
                color = "tab:blue" if name_c.startswith("left") else "tab:red" if name_c.startswith("right") else "k"
                ax.plot(pose[[parent, child], h], pose[[parent, child], 2], color=color, lw=2)
            ax.scatter(pose[:, h], pose[:, 2], s=8, color="k")
            ax.axhline(np.min(pose[:, 2]), color="0.7", lw=0.8)
            ax.set_aspect("equal")
            ax.set_title(f"{label}: {name}", fontsize=9)
    fig.suptitle(title, fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m stages.check_skeleton", description=__doc__.splitlines()[0])
    parser.add_argument("path", type=Path, help="a motion file or a folder of them")
    parser.add_argument("--map", default="auto", help="skeleton map name (default: chosen by joint names)")
    parser.add_argument("--reader", choices=sorted(r for r in READERS if r != "smpl_params"),
                        help="reader (default: from the file suffix)")
    parser.add_argument("--fps", type=float, help="frame rate of files that do not store one; for BVH (also when "
                                                    "a folder's BVH files are picked without --reader), the rate "
                                                    "that replaces the files' Frame Time")
    parser.add_argument("--out", type=Path, default=Path("skeleton_check"), help="folder for the pictures")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_intermixed_args(argv)  # Hydra overrides may follow the options
    if not args.path.exists():
        raise SystemExit(f"{args.path} does not exist")
    cfg = compose(args.overrides)
    files = [args.path] if args.path.is_file() else None
    reader = args.reader or (SUFFIX_READER.get(args.path.suffix) if files else None)
    if files is None:
        reader = reader or next((r for r in ("bvh", "asf_amc", "joint_array") if discover_files(args.path, r)), None)
        files = discover_files(args.path, reader) if reader else []
    if not files or reader is None:
        raise SystemExit(f"no motion files found at {args.path}")
    options = replace(ReadOptions(), target_fps=float(cfg.ingest.target_fps), fps=args.fps,
                      skeleton_map=args.map, skeleton_maps=load_skeleton_maps(list(cfg.ingest.skeleton_map_dirs)))
    read = reader_for(reader)
    refused = 0
    for path in files:
        clip = clip_id_for(args.path, path)
        try:
            motion = read(path, clip, options)
        except InputError as exc:
            refused += 1
            print(f"REFUSED {path}: {exc.problem}")
            continue
        print(f"{path} ({motion.num_frames} frames at {motion.fps:g} fps):")
        for finding in motion.checks:
            print(f"  {finding.severity:10s} {finding.check:12s} {finding.message}")
        picture(motion.joints.astype(np.float64), motion.fps, f"{clip} ({motion.source_file})",
                args.out / f"{clip.replace('/', '__')}.png")
    print(f"{len(files) - refused} of {len(files)} clips pass; pictures in {args.out}/")
    return 1 if refused else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
