"""The banded Cholesky solve at its own half-bandwidth and widened to the one LAPACK factorises
in blocks: where widening the band (:func:`pipeline.retarget.banded.storage_bandwidth`) pays;
and a step's solve with variables fixed at their bounds on the factor it has against a new
factorisation: up to how many fixed variables the first pays
(:data:`pipeline.retarget.banded_cholesky.FIX_ON_FACTOR`).

For each half-bandwidth ``u`` it times ``dpbsv`` (factorise and solve) on a diagonally dominant
band of ``--size`` unknowns stored ``u`` wide and stored
:data:`~pipeline.retarget.banded.BLOCKED_HALF_BANDWIDTH` wide (zero rows below). Then, on the
band of ``--fix-half-bandwidth`` (PhySINK's G1 band) as it is stored, for each count in
``--fixed`` it times :meth:`~pipeline.retarget.banded_cholesky.BandedCholesky.fix` on the
factor (its triangular solves) and by elimination and a new factorisation, for that many
variables drawn from the first fifth of the unknowns (where a trajectory's steps mostly cross
their bounds first: the solves on the factor run from there to the end). Best of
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
    from pipeline.retarget.banded_cholesky import FIX_ON_FACTOR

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
    fixes = _fixes(args, rng, rhs)
    return {"benchmark": "banded", "machine": machine(), "size": args.size, "repeats": args.repeats,
            "blocked_half_bandwidth": BLOCKED_HALF_BANDWIDTH, "widen_from": WIDEN_FROM, "rows": rows,
            "fix_half_bandwidth": args.fix_half_bandwidth, "fix_on_factor": FIX_ON_FACTOR, "fixes": fixes}


def _fixes(args: argparse.Namespace, rng: np.random.Generator, rhs: np.ndarray) -> list[dict[str, Any]]:
    from pipeline.retarget.banded import storage_bandwidth
    from pipeline.retarget.banded_cholesky import FIX_ON_FACTOR, BandedCholesky

    u = args.fix_half_bandwidth
    band = _band(u, args.size, storage_bandwidth(u), rng)
    cholesky = BandedCholesky(band, np.zeros(args.size))
    step = cholesky.solve(rhs)
    rows = []
    print(f"a step with variables fixed, u {u} stored as {storage_bandwidth(u)} (ms): on the factor, "
          f"eliminated and factorised anew (FIX_ON_FACTOR = {FIX_ON_FACTOR})")
    for count in args.fixed:
        fixed = np.zeros(args.size, dtype=bool)
        fixed[rng.choice(args.size // 5, size=count, replace=False)] = True
        values = np.where(fixed, step + 0.1, 0.0)
        timings = {"on_factor": _best_ms(lambda: cholesky.fix_on_factor(step, fixed, values), args.repeats),
                   "eliminated": _best_ms(lambda: cholesky.eliminate(rhs, fixed, values), args.repeats)}
        rows.append({"fixed": count, "on_factor_ms": timings["on_factor"], "eliminated_ms": timings["eliminated"]})
        print(f"  {count:3d} fixed: on the factor {timings['on_factor']:6.3f}  eliminated {timings['eliminated']:6.3f}")
    return rows


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--size", type=int, default=3240, help="unknowns (frames x variables per frame)")
    parser.add_argument("--half-bandwidths", type=int, nargs="+", default=[32, 40, 44, 48, 52, 56, 60, 64],
                        help="the half-bandwidths to time")
    parser.add_argument("--fix-half-bandwidth", type=int, default=60,
                        help="the half-bandwidth of the band the fixed-variable solves are timed on")
    parser.add_argument("--fixed", type=int, nargs="+", default=[1, 4, 8, 16, 24, 32, 48],
                        help="how many variables to fix")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", type=Path, help="write the results here")
