"""Benchmark ``compare``: another benchmark run at a base commit and at the working tree,
alternated, so that a shared machine's slow spells fall on both alike.

``python -m pipeline.bench compare --base REV [--runs 3] -- retarget --robots g1,h1_2 --methods
ik,physink`` checks ``REV`` out into a temporary git worktree and runs the benchmark there and
here in turn (base first), ``--runs`` times each, every run in a fresh process with the same
interpreter, environment and shared data (``$PHUMA_SHARED``, default ``../shared``, resolved
here), its working directory the tree it measures and ``PYTHONPATH`` that tree alone (so a
relative path among the benchmark's arguments names a file of that tree). A figure counts
when every run has it. The timed figures of every run (:func:`timed_figures`: speeds of ``retarget`` and
``curation``, milliseconds and call counts of ``profile``), their means and the ratio of the
means (working tree over base: above 1 is faster for a speed, below 1 for a time) are printed
and written with ``--json``; so are the other numeric figures that differ between the two
(quality that moved), from the first run of each.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable

from pipeline.bench import machine

#: Which dotted keys of a benchmark's JSON are its timed figures.
TIMED: dict[str, Callable[[str], bool]] = {
    "retarget": lambda key: key.rsplit(".", 1)[-1] in ("frames_per_second_per_core", "ik_ratio")
    and ".by_source." not in key,
    "curation": lambda key: key.rsplit(".", 1)[-1] in ("fps_out_per_core", "ingest_fps_out", "curate_fps_out"),
    "profile": lambda key: key.startswith(("ms_per_iteration", "calls_per_chunk.")),
}
#: Words of leaf names (split at "_") that mark timings and run bookkeeping, never compared as
#: figures: ``ingest_s``, ``frames_per_second_per_core``, ``ik_ratio``, ``peak_rss_mb``, ...
TIMING_WORDS = frozenset({"s", "ms", "second", "seconds", "fps", "ratio", "rss", "speedup", "share", "repeats"})


def _timed(benchmark: str) -> Callable[[str], bool]:
    """:data:`TIMED`'s test of ``benchmark`` (no key is timed for a benchmark it does not name)."""
    return TIMED.get(benchmark, lambda key: False)


def _is_timing(benchmark: str, key: str) -> bool:
    """Whether ``key`` is a timing of ``benchmark``: a key :data:`TIMED` names, the machine's
    description, or a leaf with a timing word (whole words: ``non_penetration`` is quality)."""
    leaf = key.rsplit(".", 1)[-1]
    return _timed(benchmark)(key) or key.startswith("machine.") or bool(TIMING_WORDS & set(leaf.split("_")))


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


def timed_figures(benchmark: str, result: dict[str, Any]) -> dict[str, float]:
    """The timed figures of one run (:data:`TIMED`; none for a benchmark it does not name)."""
    timed = _timed(benchmark)
    return {k: v for k, v in flatten(result).items() if timed(k)}


def moved(benchmark: str, base: dict[str, Any], new: dict[str, Any],
          tolerance: float = 1e-9) -> dict[str, tuple[float, float]]:
    """The figures other than timings (:func:`_is_timing`) that differ between two runs of
    ``benchmark`` by more than ``tolerance`` (relative), or are NaN in one run only, as (base,
    new)."""
    a, b = flatten(base), flatten(new)
    out = {}
    for key in sorted(set(a) & set(b)):
        if _is_timing(benchmark, key):
            continue
        x, y = a[key], b[key]
        if math.isnan(x) != math.isnan(y) or abs(x - y) > tolerance * max(abs(x), abs(y), 1e-300):
            out[key] = (x, y)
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
    argv = args.benchmark[1:] if args.benchmark[:1] == ["--"] else list(args.benchmark)
    if args.runs < 1:
        raise SystemExit(f"compare: --runs must be at least 1, not {args.runs}")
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
            removed = subprocess.run(["git", "worktree", "remove", "--force", str(worktree)], capture_output=True,
                                     text=True)
            if removed.returncode:
                print(f"compare: could not remove the worktree {worktree}: {removed.stderr.strip()} "
                      "(`git worktree prune` clears it)", file=sys.stderr)
    figures = {label: [timed_figures(argv[0], r) for r in results] for label, results in runs.items()}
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
    changed = moved(argv[0], runs["base"][0], runs["new"][0])
    print(f"figures that differ between base and new (first runs): {len(changed)}")
    for key, (a, b) in list(changed.items())[:args.show_moved]:
        print(f"  {key}: {a:.6g} -> {b:.6g}")
    return {"benchmark": "compare", "machine": machine(), "base": base_commit,
            "new": _git("rev-parse", "HEAD") + (" + working tree changes" if _git("status", "--porcelain") else ""),
            "compared": argv, "runs": args.runs, "timed": table,
            "moved": {k: {"base": a, "new": b} for k, (a, b) in changed.items()}, "results": runs}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--base", required=True, help="the git revision to compare the working tree with")
    parser.add_argument("--runs", type=int, default=3, help="runs of each, alternated")
    parser.add_argument("--show-moved", type=int, default=40, help="how many moved figures to print")
    parser.add_argument("benchmark", nargs=argparse.REMAINDER, help="-- NAME [its arguments]")
