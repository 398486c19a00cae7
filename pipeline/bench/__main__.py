"""Benchmarks: ``python -m pipeline.bench <name> --json OUT.json``. They measure speed and
memory on this machine; they are never part of the tests.

* ``curation``: ingest + curation throughput per source and the dask speed-up
  (:mod:`pipeline.bench.curation`).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pipeline.bench import curation


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(prog="python -m pipeline.bench")
    sub = parser.add_subparsers(dest="name", required=True)
    cur = sub.add_parser("curation", help="ingest + curation throughput and memory")
    cur.add_argument("--json", type=Path, help="write the results here")
    cur.add_argument("--min-seconds", type=float, default=3.0,
                     help="repeat each source until this much work was timed")
    cur.add_argument("--synthetic-clips-per-kind", type=int, default=8)
    cur.add_argument("--skip-shared", action="store_true", help="synthetic data only")
    cur.add_argument("--workers", default="1,2", help="dask worker counts for the speed-up ('' to skip)")
    cur.add_argument("--speedup-clips-per-kind", type=int, default=24)
    args = parser.parse_args(argv)
    result = {"curation": curation.run}[args.name](args)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main(sys.argv[1:])
