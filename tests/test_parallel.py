"""Per-shard work through dask.distributed gives the same bytes as in-process work."""

import pytest
from pipeline.parallel import ParallelConfig, executor
from pipeline.config import compose
from pipeline.readers.shards import ingest_shard, ingest_tasks


@pytest.mark.slow
def test_two_dask_workers_write_identical_shards(tmp_path):
    cfg = compose(["sources.synthetic.generator.clips_per_kind=2"])
    outputs = {}
    for workers in (0, 2):
        out = tmp_path / f"w{workers}"
        tasks = ingest_tasks(cfg, "synthetic", out / "motion", out / "checks")
        assert len(tasks) == 2
        with executor(ParallelConfig(workers=workers, progress=False)) as run:
            results = run(ingest_shard, tasks, "test")
        assert [r.shard for r in results] == [0, 1]
        outputs[workers] = {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*.parquet"))}
    assert outputs[0] == outputs[2] and len(outputs[0]) == 4


def _pid(_: object) -> int:
    import os

    return os.getpid()


@pytest.mark.slow
def test_one_unit_runs_in_this_process_and_several_on_the_cluster_it_closes():
    """A stage's map of a single unit skips the seconds a cluster takes to start; a map of more
    starts it (the units run in worker processes), and leaving the executor stops them."""
    import os
    import time

    import psutil

    with executor(ParallelConfig(workers=2, progress=False)) as run:
        assert run(_pid, [0], "one") == [os.getpid()]
        workers = set(run(_pid, list(range(8)), "several"))
        assert os.getpid() not in workers and 1 <= len(workers) <= 2
        assert run(_pid, [0], "one, cluster up")[0] in workers  # once started, the cluster serves all
    deadline = time.monotonic() + 30
    while any(psutil.pid_exists(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(psutil.pid_exists(p) for p in workers)


@pytest.mark.slow
def test_start_cluster_serves_even_the_first_single_unit_from_a_worker():
    """``start_cluster`` (benchmarks that time the maps alone) starts the cluster on entry, so a
    map of one unit already runs in a worker process."""
    import os

    with executor(ParallelConfig(workers=1, progress=False), start_cluster=True) as run:
        assert run(_pid, [0], "one") != [os.getpid()]
