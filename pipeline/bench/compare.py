"""Benchmark ``compare``: another benchmark run at a base commit and at the working tree,
alternated, so that a shared machine's slow spells fall on both alike.

``python -m pipeline.bench compare --base REV [--runs 3] -- retarget --robots g1,h1_2 --methods
ik,physink`` checks ``REV`` out into a temporary git worktree and runs the benchmark there and
here in turn (base first), ``--runs`` times each, every run in a fresh process with the same
interpreter, environment and shared data (``$PHUMA_SHARED``, default ``../shared``, resolved
here). The speed figures of every run (:func:`speeds`), their means and the ratio of the means
(working tree over base) are printed and written with ``--json``; so are the other numeric
figures that differ between the two (quality that moved), from the first run of each.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from pipeline.bench import machine

#: Leaf names that are speeds (higher is faster), by benchmark.
SPEED_KEYS = {"retarget": ("frames_per_second_per_core", "ik_ratio"),
              "curation": ("fps_out_per_core", "ingest_fps_out", "curate_fps_out")}
#: Parts of leaf names that mark timings and run bookkeeping, never compared as figures.
TIMING_WORDS = ("second", "fps", "ratio", "rss", "speedup", "repeats")


def _is_timing(key: str) -> bool:
    leaf = key.rsplit(".", 1)[-1]
    return key.startswith("machine.") or leaf.endswith("_s") or any(word in leaf for word in TIMING_WORDS)


def flatten(value: Any, prefix: str = "") -> dict[str, float]:
    """Numeric leaves of a benchmark's JSON by dotted path; list items are named by their
    ``source`` field where they have one (the curation benchmark's rows), by index otherwise."""
    out: dict[str, float] = {}
    if isinstance(value, dict):
        for key, item in value.items():
            out.update(flatten(item, f"{prefix}{key}."))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            name = item.get("source", index) if isinstance(item, dict) else index
            out.update(flatten(item, f"{prefix}{name}."))
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        out[prefix[:-1]] = float(value)
    return out


def speeds(benchmark: str, result: dict[str, Any]) -> dict[str, float]:
    """The speed figures of one run (per source or robot and method, not per source within)."""
    names = SPEED_KEYS.get(benchmark, ())
    return {k: v for k, v in flatten(result).items()
            if k.rsplit(".", 1)[-1] in names and ".by_source." not in k}


def moved(base: dict[str, Any], new: dict[str, Any], tolerance: float = 1e-9) -> dict[str, tuple[float, float]]:
    """The non-timing figures that differ between two runs by more than ``tolerance``
    (relative), as (base, new)."""
    a, b = flatten(base), flatten(new)
    out = {}
    for key in sorted(set(a) & set(b)):
        if _is_timing(key):
            continue
        if abs(a[key] - b[key]) > tolerance * max(abs(a[key]), abs(b[key]), 1e-300):
            out[key] = (a[key], b[key])
    return out


def _git(*args: str) -> str:
    done = subprocess.run(["git", *args], capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"compare: git {' '.join(args)} failed: {done.stderr.strip()}")
    return done.stdout.strip()


def _run(tree: Path, argv: list[str], out: Path, env: dict[str, str]) -> dict[str, Any]:
    """One benchmark run in ``tree`` (its own ``pipeline`` package first on the path)."""
    command = [sys.executable, "-m", "pipeline.bench", *argv, "--json", str(out)]
    done = subprocess.run(command, cwd=tree, env={**env, "PYTHONPATH": str(tree)})
    if done.returncode:
        raise SystemExit(f"compare: {' '.join(command)} failed in {tree} (exit code {done.returncode})")
    return json.loads(out.read_text())


def run(args: argparse.Namespace) -> dict[str, Any]:
    argv = [a for a in args.benchmark if a != "--"]
    if not argv:
        raise SystemExit("compare: name the benchmark to run after '--', e.g. -- retarget --robots g1")
    if any(a == "--json" or a.startswith("--json=") for a in argv):
        raise SystemExit("compare: give --json to compare itself, not to the compared benchmark")
    here = Path(_git("rev-parse", "--show-toplevel"))
    base_commit = _git("rev-parse", "--verify", f"{args.base}^{{commit}}")
    env = {**os.environ, "PHUMA_SHARED": os.path.abspath(os.environ.get("PHUMA_SHARED", "../shared"))}
    runs: dict[str, list[dict[str, Any]]] = {"base": [], "new": []}
    with tempfile.TemporaryDirectory() as tmp:
        worktree = Path(tmp) / "base"
        _git("worktree", "add", "--detach", str(worktree), base_commit)
        try:
            for i in range(args.runs):
                for label, tree in (("base", worktree), ("new", here)):
                    print(f"compare: run {i + 1} of {args.runs}, {label} ({tree})", flush=True)
                    runs[label].append(_run(tree, argv, Path(tmp) / f"{label}_{i}.json", env))
        finally:
            _git("worktree", "remove", "--force", str(worktree))
    figures = {label: [speeds(argv[0], r) for r in results] for label, results in runs.items()}
    table = {}
    for key in sorted(figures["base"][0]):
        base = [f[key] for f in figures["base"] if key in f]
        new = [f[key] for f in figures["new"] if key in f]
        if len(base) == len(new) == args.runs:
            mean_base, mean_new = sum(base) / len(base), sum(new) / len(new)
            table[key] = {"base": base, "new": new, "mean_base": mean_base, "mean_new": mean_new,
                          "ratio": mean_new / mean_base if mean_base else float("nan")}
            print(f"{key:60s} base {' '.join(f'{v:9.2f}' for v in base)}  new {' '.join(f'{v:9.2f}' for v in new)}"
                  f"  means {mean_base:9.2f} -> {mean_new:9.2f} ({table[key]['ratio']:.3f}x)")
    changed = moved(runs["base"][0], runs["new"][0])
    print(f"figures that differ between base and new (first runs): {len(changed)}")
    for key, (a, b) in list(changed.items())[:args.show_moved]:
        print(f"  {key}: {a:.6g} -> {b:.6g}")
    return {"benchmark": "compare", "machine": machine(), "base": base_commit,
            "new": _git("rev-parse", "HEAD") + (" + working tree changes" if _git("status", "--porcelain") else ""),
            "compared": argv, "runs": args.runs, "speeds": table,
            "moved": {k: {"base": a, "new": b} for k, (a, b) in changed.items()}, "results": runs}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--base", required=True, help="the git revision to compare the working tree with")
    parser.add_argument("--runs", type=int, default=3, help="runs of each, alternated")
    parser.add_argument("--show-moved", type=int, default=40, help="how many moved figures to print")
    parser.add_argument("benchmark", nargs=argparse.REMAINDER, help="-- NAME [its arguments]")
