"""Benchmark ``profile``: where the time of one PhySINK Levenberg-Marquardt iteration goes.

PhySINK (every term) on the kept chunks of the shared samples for one robot, each chunk solved
once under :mod:`cProfile`, one thread, with the Hydra overrides given (as ``retarget``'s, e.g.
``retarget.solver.pin_bounds=true``). The profile's own time is grouped by the code that
runs (:data:`GROUPS`): Pinocchio (its calls and the array code around them), the linear solves
(the banded Cholesky and its solves with variables fixed, the frame-wise batched solves), the
objective terms (residuals and Jacobian blocks), the assembly of the banded normal equations, the
Levenberg-Marquardt loop and its bookkeeping, and the per-chunk work outside the iterations
(targets, metrics). numpy's time goes to the group of the code that called it.
Milliseconds per iteration = milliseconds per chunk / iterations per chunk (frame-wise and
banded iterations alike). The calls per chunk of the costly steps (linearisations, banded
factorisations, solves of a step with variables fixed at their bounds, cost evaluations,
frame-wise cost evaluations, kinematics evaluations (with or without Jacobians), and the
Pinocchio passes
that ran in the whole chunk, metrics included: placement passes (the kinematics workspace
reuses the last configurations' placements, so an evaluation at the same configurations runs
none) and Jacobian passes) are counted too: they do not vary with the machine's load.
cProfile's own overhead inflates the Python groups, so the split is a guide to where the time
goes; ``retarget`` measures the speed. A second pass, not profiled, tells why banded steps are
rejected (:func:`rejected_candidates`).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from pipeline.bench import machine

#: (group, path fragment, function name or "" for any) in order of precedence. Code that matches
#: none (numpy's and the pipeline's helpers, such as rotations) counts for its callers.
GROUPS = (
    ("linear_solves", "scipy/linalg", ""),
    ("linear_solves", "numpy/linalg/_linalg.py", "solve"),
    ("linear_solves", "numpy/linalg/_linalg.py", "cholesky"),
    # LAPACK's and BLAS's f2py routines, unseen by cProfile, run in BandedCholesky's own time
    ("linear_solves", "pipeline/retarget/banded_cholesky.py", ""),
    ("terms", "pipeline/retarget/terms.py", ""),
    ("assembly", "pipeline/retarget/normal_equations.py", ""),
    ("assembly", "pipeline/retarget/banded.py", ""),
    ("lm_loop", "pipeline/retarget/levenberg_marquardt.py", ""),
    ("lm_loop", "pipeline/retarget/physink.py", ""),
    ("pinocchio", "pipeline/robots/", ""),
    ("per_chunk_targets_metrics", "pipeline/retarget/", ""),
)


def _own_group(function: tuple[str, int, str]) -> str | None:
    """The group of a profiled function by its file (and name), ``None`` for code that counts
    for its callers. Pinocchio's Boost.Python calls are not seen by cProfile: their time is the
    own time of the Python that calls them (``pipeline/robots/``)."""
    filename, _, name = function
    return next((group for group, fragment, function_name in GROUPS
                 if fragment in filename and function_name in ("", name)), None)


def grouped_seconds(stats: pstats.Stats) -> dict[str, float]:
    """Own time (s) per group; a C function's own time is shared among its callers by the time
    spent in it from each, and goes to their groups (recursively for C callers)."""
    table = stats.stats  # type: ignore[attr-defined]

    def shares(function: tuple[str, int, str], seconds: float, depth: int = 0) -> dict[str, float]:
        group = _own_group(function)
        if group is not None:
            return {group: seconds}
        callers = table[function][4]
        total = sum(c[2] for c in callers.values())
        if depth > 12 or total <= 0.0:
            return {"other": seconds}
        out: dict[str, float] = {}
        for caller, timing in callers.items():
            for g, s in shares(caller, seconds * timing[2] / total, depth + 1).items():
                out[g] = out.get(g, 0.0) + s
        return out

    seconds: dict[str, float] = {}
    for function, (_, _, own, _, _) in table.items():
        for group, s in shares(function, own).items():
            seconds[group] = seconds.get(group, 0.0) + s
    return seconds


#: Calls counted per chunk (deterministic, unlike the times on a shared machine): (label, path
#: fragment, function name).
COUNTED = (
    ("linearisations", "pipeline/retarget/physink.py", "linearize"),
    ("banded_factorisations", "pipeline/retarget/banded_cholesky.py", "__init__"),
    ("banded_fixes", "pipeline/retarget/banded_cholesky.py", "fix"),
    ("cost_evaluations", "pipeline/retarget/physink.py", "cost"),
    ("frame_cost_evaluations", "pipeline/retarget/physink.py", "frame_costs"),
    ("kinematics_evaluations", "pipeline/retarget/physink.py", "iterate"),
    ("placement_passes", "pipeline/robots/kinematics.py", "_placement_pass"),
    ("jacobian_passes", "pipeline/robots/kinematics.py", "points_and_jacobians"),
)


def call_counts(stats: pstats.Stats) -> dict[str, int]:
    """Calls of each :data:`COUNTED` function in the profile."""
    table = stats.stats  # type: ignore[attr-defined]
    return {label: sum(calls for (filename, _, name), (_, calls, *_) in table.items()
                       if fragment in filename and name == function)
            for label, fragment, function in COUNTED}


@contextmanager
def rejected_candidates() -> Iterator[dict[str, Any]]:
    """While open, every candidate of a banded step (a cost evaluation with the reweighting of
    the linearisation it was tried from) whose cost is not below the cost at that iterate is a
    rejected candidate: the returned dict counts them (``rejected``, and ``accepted`` for the
    others), sums, term by term, how much each term's cost rose or fell on them (``rises``),
    and counts on how many each term's cost rose the most (``largest_rise``). Each
    linearisation and each rejected candidate costs one more evaluation of the terms, so the
    times of a pass under it mean nothing."""
    from pipeline.retarget.physink import Problem

    found: dict[str, Any] = {"rejected": 0, "accepted": 0, "rises": {}, "largest_rise": {}}
    at_iterate: list[tuple[Any, float, dict[str, float]]] = []  # the latest (reweighting, cost, terms)
    linearize, cost = Problem.linearize, Problem.cost

    def term_costs(problem: Problem, x: Any, irls: Any) -> dict[str, float]:
        blocks = problem.blocks(problem.iterate(x, jacobians=False), irls, temporal=True)
        return {name: float(np.sum(b.residual**2)) for name, b in blocks.items()}

    def linearize_and_note(problem: Problem, x: Any, temporal: bool = True) -> Any:
        lin = linearize(problem, x, temporal)
        if temporal:
            at_iterate[:] = [(lin.reweighting, lin.cost, term_costs(problem, x, lin.reweighting))]
        return lin

    def cost_and_note(problem: Problem, x: Any, irls: Any, temporal: bool = True) -> float:
        value = cost(problem, x, irls, temporal)
        if temporal and at_iterate and irls is at_iterate[0][0]:
            _, before, terms = at_iterate[0]
            if value < before:
                found["accepted"] += 1
            else:
                found["rejected"] += 1
                changes = {name: c - terms[name] for name, c in term_costs(problem, x, irls).items()}
                for name, change in changes.items():
                    found["rises"][name] = found["rises"].get(name, 0.0) + change
                largest = max(changes, key=changes.get)
                found["largest_rise"][largest] = found["largest_rise"].get(largest, 0) + 1
        return value

    Problem.linearize, Problem.cost = linearize_and_note, cost_and_note  # type: ignore[method-assign]
    try:
        yield found
    finally:
        Problem.linearize, Problem.cost = linearize, cost  # type: ignore[method-assign]


def run(args: argparse.Namespace) -> dict[str, Any]:
    from pipeline.bench.retarget import curated_chunks, posed_chunks
    from pipeline.config import build
    from pipeline.parallel import single_thread
    from pipeline.retarget.run import RetargetConfig

    single_thread()
    overrides = ["dataset=shared", *args.overrides]
    with tempfile.TemporaryDirectory() as tmp:
        cfg, chunks = curated_chunks(overrides, Path(tmp))
    config = build(RetargetConfig, OmegaConf.to_container(cfg.retarget, resolve=True))
    rt, posed = posed_chunks(cfg, config, args.robot, chunks)
    for (joints, feet), contacts, planted, fps, _ in posed[:2]:  # warm caches and allocations
        rt.run("physink", joints, feet, contacts, fps, planted)
    profiler = cProfile.Profile()
    iterations = 0
    for (joints, feet), contacts, planted, fps, _ in posed:
        profiler.enable()
        out = rt.run("physink", joints, feet, contacts, fps, planted)
        profiler.disable()
        iterations += out.iterations
    with rejected_candidates() as rejected:
        for (joints, feet), contacts, planted, fps, _ in posed:
            rt.run("physink", joints, feet, contacts, fps, planted)
    rises = rejected["rises"]
    rise_total = sum(max(v, 0.0) for v in rises.values())
    rise_shares = {name: max(v, 0.0) / rise_total if rise_total > 0 else 0.0
                   for name, v in sorted(rises.items(), key=lambda kv: -kv[1])}
    led = dict(sorted(rejected["largest_rise"].items(), key=lambda kv: -kv[1]))
    stats = pstats.Stats(profiler)
    seconds = grouped_seconds(stats)
    per_chunk = {label: calls / len(posed) for label, calls in call_counts(stats).items()}
    total = sum(seconds.values())
    per_iteration = {g: 1e3 * s / iterations for g, s in sorted(seconds.items(), key=lambda kv: -kv[1])}
    print(f"{args.robot}: {len(posed)} chunks, {iterations / len(posed):.1f} iterations per chunk, "
          f"{1e3 * total / iterations:.2f} ms per iteration (profiled)")
    for group, ms in per_iteration.items():
        print(f"  {group:18s} {ms:7.2f} ms  {100 * ms * iterations / (1e3 * total):5.1f} %")
    print("  per chunk: " + ", ".join(f"{label.replace('_', ' ')} {n:.2f}" for label, n in per_chunk.items()))
    print(f"  banded candidates per chunk: {rejected['rejected'] / len(posed):.2f} rejected, "
          f"{rejected['accepted'] / len(posed):.2f} accepted; the term whose cost rose the most on each: "
          + ", ".join(f"{name} {n / max(rejected['rejected'], 1):.0%}" for name, n in led.items())
          + "; of the summed rises: "
          + ", ".join(f"{name} {share:.0%}" for name, share in rise_shares.items() if share >= 0.005))
    return {"benchmark": "profile", "machine": machine(), "robot": args.robot, "overrides": overrides,
            "chunks": len(posed),
            "iterations": iterations, "ms_per_iteration": 1e3 * total / iterations,
            "ms_per_iteration_by_group": per_iteration, "calls_per_chunk": per_chunk,
            "rejected_candidates_per_chunk": rejected["rejected"] / len(posed),
            "accepted_candidates_per_chunk": rejected["accepted"] / len(posed),
            "rejected_cost_rises": rises, "rejected_cost_rise_shares": rise_shares,
            "rejected_largest_rise_counts": led}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--robot", default="g1")
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides (e.g. retarget.solver.pin_bounds=true)")
