"""Per-shard parallelism through dask.distributed: processes, one thread each.

By default a :class:`distributed.LocalCluster` of ``workers`` processes is started for the
stage, when it first maps more than one work unit (a single unit runs in the stage's own process:
starting a cluster costs seconds, more than most single shards); with ``scheduler_address`` set,
the stage joins an existing cluster instead; with ``workers: 0`` the work runs in this process
(debugging, tests). Numerical libraries are held to
one thread per worker (:func:`single_thread`): parallelism comes from shards, not from threads.
Work units must be idempotent (they are: every shard is written atomically under a deterministic
name), so dask may rerun a unit whose worker died; a unit run in the stage's own process has no
such second chance (a crash there fails the stage, which reruns cleanly).
"""

from __future__ import annotations

import logging
import os
import sys
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Sequence

from tqdm import tqdm

WORKER_ENV = {
    "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
    # keep numpy's large temporaries on the heap instead of an mmap/munmap (page faults) each time
    "MALLOC_MMAP_THRESHOLD_": "268435456", "MALLOC_TRIM_THRESHOLD_": "268435456",
}


@dataclass(frozen=True)
class ParallelConfig:
    workers: int = 2
    scheduler_address: str | None = None
    memory_limit: str = "auto"
    progress: bool = True


def single_thread() -> None:
    """Hold BLAS/OpenMP and torch to one thread in this process: the libraries already loaded
    through threadpoolctl and torch's own setting, those loaded later through the environment
    (torch and OpenMP read ``OMP_NUM_THREADS`` when they load; torch is not imported here, so
    that work which does not need it does not pay its second of import)."""
    from threadpoolctl import threadpool_limits

    os.environ.update({k: v for k, v in WORKER_ENV.items() if "THREADS" in k})
    threadpool_limits(1)
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)


def _call(fn: Callable[[Any], Any], item: Any) -> Any:
    single_thread()
    return fn(item)


MapFn = Callable[[Callable[[Any], Any], Sequence[Any], str], list[Any]]


@contextmanager
def executor(cfg: ParallelConfig, start_cluster: bool = False) -> Iterator[MapFn]:
    """A ``map(fn, items, description) -> results in input order`` over the configured cluster
    (started on the first map of more than one item, or on entry with ``start_cluster``, as
    benchmarks that time the maps alone want; closed on exit). With ``workers: 0`` and no
    scheduler every map runs in this process and ``start_cluster`` does nothing."""

    def local_map(fn: Callable[[Any], Any], items: Sequence[Any], desc: str) -> list[Any]:
        single_thread()
        return [fn(item) for item in tqdm(items, desc=desc, disable=not cfg.progress)]

    if cfg.workers == 0 and not cfg.scheduler_address:
        yield local_map
        return

    clients: list[Any] = []
    closing = ExitStack()  # closes the client, then the cluster, whatever either raises

    def client() -> Any:
        if not clients:
            from distributed import Client

            for name in ("distributed", "tornado", "asyncio"):
                logging.getLogger(name).setLevel(logging.WARNING)
            if cfg.scheduler_address:
                clients.append(closing.enter_context(Client(cfg.scheduler_address)))
            else:
                import dask
                from distributed import LocalCluster

                # set before the worker processes start (dask's own default trims malloc at 64 kB,
                # which turns every large numpy temporary into page faults)
                with dask.config.set({"distributed.nanny.pre-spawn-environ": WORKER_ENV}):
                    # no dashboard; the scheduler's own HTTP server on a free port, not 8787
                    # (which another stage's or user's cluster may hold)
                    cluster = closing.enter_context(LocalCluster(
                        n_workers=cfg.workers, threads_per_worker=1, processes=True,
                        memory_limit=cfg.memory_limit, dashboard_address=None,
                        scheduler_kwargs={"dashboard_address": ":0"}))
                clients.append(closing.enter_context(Client(cluster)))
        return clients[0]

    def dask_map(fn: Callable[[Any], Any], items: Sequence[Any], desc: str) -> list[Any]:
        if len(items) <= 1 and not clients and not cfg.scheduler_address:
            return local_map(fn, items, desc)
        from distributed import as_completed

        futures = [client().submit(_call, fn, item, pure=False) for item in items]
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * len(futures)
        with tqdm(total=len(futures), desc=desc, disable=not cfg.progress) as bar:
            for future in as_completed(futures):
                results[index[future.key]] = future.result()
                bar.update()
        return results

    with closing:
        if start_cluster:
            client()
        yield dask_map
