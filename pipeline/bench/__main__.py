"""Benchmarks: ``python -m pipeline.bench <name> --json OUT.json``. They measure speed and
quality on this machine; they are never part of the tests.

* ``curation``: ingest + curation throughput per source and the dask speed-up
  (:mod:`pipeline.bench.curation`);
* ``retarget``: every retargeting method on G1 and H1-2 over the shared samples
  (:mod:`pipeline.bench.retarget`);
* ``sim``: the tracking environment's steps per second with and without PPO, and evaluation
  rollouts per second (:mod:`pipeline.bench.sim`);
* ``scale``: the data stages on 100 hours of synthetic motion with 1 and 2 workers, peak memory,
  and the projection for the PHUMA dataset on 64 cores (:mod:`pipeline.bench.scale`);
* ``banded``: the banded Cholesky solve at its own width and widened to LAPACK's blocked one
  (:mod:`pipeline.bench.banded`);
* ``profile``: one PhySINK Levenberg-Marquardt iteration's time by part (Pinocchio, banded
  Cholesky, terms, assembly, loop) (:mod:`pipeline.bench.profile`);
* ``dialect``: the CMU samples re-exported into another BVH dialect and read back through its
  plain map retarget as the originals do (:mod:`pipeline.bench.dialect`);
* ``parquet``: what the stored layout of per-frame arrays costs ingest and curation, against
  layouts that keep the same values (:mod:`pipeline.bench.parquet`);
* ``floating``: the contact frames where PhySINK leaves a sole above the floor, with the
  target, hip and joint-limit figures that explain them (:mod:`pipeline.bench.floating`);
* ``compare``: any of the above at a base commit and at the working tree, alternated, with the
  ratio of their mean speeds (:mod:`pipeline.bench.compare`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from pipeline.bench import banded, compare, curation, dialect, floating, parquet, profile, retarget, scale, sim

BENCHMARKS = {"curation": curation, "retarget": retarget, "sim": sim, "scale": scale, "dialect": dialect,
              "profile": profile, "banded": banded, "floating": floating, "parquet": parquet, "compare": compare}


def main(argv: list[str]) -> None:
    from pipeline.parallel import WORKER_ENV

    if any(os.environ.get(k) != v for k, v in WORKER_ENV.items()):
        # measure under the same process environment as the stages' workers (set at start)
        os.execve(sys.executable, [sys.executable, "-m", "pipeline.bench", *argv], {**os.environ, **WORKER_ENV})
    parser = argparse.ArgumentParser(prog="python -m pipeline.bench")
    sub = parser.add_subparsers(dest="name", required=True)
    for name, module in BENCHMARKS.items():
        module.add_arguments(sub.add_parser(name, help=(module.__doc__ or "").splitlines()[0]))
    args = parser.parse_args(argv)
    result = BENCHMARKS[args.name].run(args)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main(sys.argv[1:])
