"""The banded Cholesky solve at its own half-bandwidth and widened to the one LAPACK factorises
in blocks: where widening the band (:func:`pipeline.retarget.banded.storage_bandwidth`) pays.

For each half-bandwidth ``u`` it times ``dpbsv`` (factorise and solve, what every PhySINK step
costs) on a diagonally dominant band of ``--size`` unknowns stored ``u`` wide and stored
:data:`~pipeline.retarget.banded.BLOCKED_HALF_BANDWIDTH` wide (zero rows below), best of
``--repeats`` rounds, one thread."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from pipeline.bench import machine


def _band(half_bandwidth: int, size: int, storage: int, rng: np.random.Generator) -> np.ndarray:
    """Lower band storage, ``storage + 1`` rows, of a symmetric positive definite matrix whose
    band is ``half_bandwidth`` wide (rows below it zero)."""
    ab = np.zeros((storage + 1, size), order="F")
    ab[1:half_bandwidth + 1] = rng.uniform(-1.0, 1.0, size=(half_bandwidth, size))
    ab[0] = 2.0 * half_bandwidth + 1.0  # diagonally dominant
    return ab


def _best_ms(solve: Callable[[], Any], repeats: int, per_round: int = 10) -> float:
    solve()
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(per_round):
            solve()
        best = min(best, (time.perf_counter() - start) / per_round)
    return 1e3 * best


def run(args: argparse.Namespace) -> dict[str, Any]:
    from scipy.linalg.lapack import dpbsv

    from pipeline.parallel import single_thread
    from pipeline.retarget.banded import BLOCKED_HALF_BANDWIDTH, WIDEN_FROM, storage_bandwidth

    single_thread()
    rng = np.random.default_rng(0)
    rhs = rng.normal(size=args.size)
    rows = []
    print(f"dpbsv on {args.size} unknowns, best of {args.repeats} rounds (ms): own width, "
          f"widened to {BLOCKED_HALF_BANDWIDTH}, stored as (WIDEN_FROM = {WIDEN_FROM})")
    for u in args.half_bandwidths:
        own = _band(u, args.size, u, rng)
        wide = _band(u, args.size, max(u, BLOCKED_HALF_BANDWIDTH), rng)
        own_ms = _best_ms(lambda: dpbsv(own.copy(order="F"), rhs, lower=1, overwrite_ab=1), args.repeats)
        wide_ms = _best_ms(lambda: dpbsv(wide.copy(order="F"), rhs, lower=1, overwrite_ab=1), args.repeats)
        stored = storage_bandwidth(u)
        rows.append({"half_bandwidth": u, "own_ms": own_ms, "widened_ms": wide_ms, "stored_as": stored})
        print(f"  u {u:3d}: own {own_ms:6.3f}  widened {wide_ms:6.3f}  ({own_ms / wide_ms:4.2f}x)  stored as {stored}")
    return {"benchmark": "banded", "machine": machine(), "size": args.size, "repeats": args.repeats,
            "blocked_half_bandwidth": BLOCKED_HALF_BANDWIDTH, "widen_from": WIDEN_FROM, "rows": rows}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--size", type=int, default=3240, help="unknowns (frames x variables per frame)")
    parser.add_argument("--half-bandwidths", type=int, nargs="+", default=[32, 40, 44, 48, 52, 56, 60, 64],
                        help="the half-bandwidths to time")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", type=Path, help="write the results here")
