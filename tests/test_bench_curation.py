"""The curation benchmark's accounting: the calls it times apart are timed exclusively, restored
afterwards (also when a timed call raises), and on the real text sources they are a part of the
ingest, never more."""

from __future__ import annotations

import importlib
import sys
import time
import types

import pytest

from pipeline.bench.curation import TIMED_CALLS, time_source, timed_calls
from pipeline.config import compose


@pytest.fixture
def nested_module():
    """A module whose ``outer`` (10 ms of its own) calls ``inner`` (150 ms) twice through the
    module; ``inner`` raises after its sleep when the module's ``fail`` is set."""
    module = types.ModuleType("nested_timing_probe")
    module.fail = False

    def inner() -> None:
        time.sleep(0.15)
        if module.fail:
            raise RuntimeError("inner failed")

    def outer() -> None:
        time.sleep(0.01)
        module.inner()
        module.inner()

    module.inner, module.outer = inner, outer
    sys.modules[module.__name__] = module
    yield module
    del sys.modules[module.__name__]


def _probe_calls(module: types.ModuleType) -> tuple[tuple[str, str, str], ...]:
    return (("outer", module.__name__, "outer"), ("inner", module.__name__, "inner"))


def test_a_timed_call_inside_another_counts_for_its_own_key_only(nested_module):
    originals = (nested_module.outer, nested_module.inner)
    with timed_calls(_probe_calls(nested_module)) as spent:
        nested_module.outer()
    assert spent["inner"] >= 0.3
    assert 0.01 <= spent["outer"] < 0.1  # either of inner's 0.15 s counted again would put it past 0.16
    assert (nested_module.outer, nested_module.inner) == originals  # restored on exit


def test_a_timed_call_that_raises_keeps_the_accounting_and_the_restore(nested_module):
    originals = (nested_module.outer, nested_module.inner)
    with pytest.raises(RuntimeError, match="inner failed"):
        with timed_calls(_probe_calls(nested_module)) as spent:
            nested_module.fail = True
            try:
                nested_module.outer()
            except RuntimeError:
                pass
            nested_module.fail = False
            nested_module.outer()  # timed as if nothing had failed before it
            assert spent["inner"] >= 0.45
            assert 0.02 <= spent["outer"] < 0.1
            nested_module.fail = True
            nested_module.outer()  # the exception leaves the context
    assert (nested_module.outer, nested_module.inner) == originals


@pytest.mark.parametrize("source, functions", [("cmu_bvh", {"read_bvh", "forward_kinematics"}),
                                               ("cmu_asfamc", {"read_asf", "read_amc", "_forward_kinematics"})])
def test_text_reading_is_timed_on_a_real_text_source_and_is_part_of_its_ingest(source, functions):
    """Every timed reader function of the source is called through the attribute the benchmark
    wraps (timed again, one key per function, around the benchmark's own wrappers), and the
    text and kinematics are a part of the ingest."""
    originals = [getattr(importlib.import_module(module), name) for _, module, name in TIMED_CALLS]
    each = tuple((f"{module}.{name}", module, name) for _, module, name in TIMED_CALLS if name in functions)
    assert len(each) == len(functions)
    with timed_calls(each) as per_function:
        row = time_source(compose(["dataset=shared"]), source, 0.0)
    assert all(seconds > 0.0 for seconds in per_function.values()), per_function
    assert [getattr(importlib.import_module(module), name) for _, module, name in TIMED_CALLS] == originals
    assert row["repeats"] == 1 and row["frames_out"] > 0
    assert row["text_read_s"] > 0.0 and row["source_kinematics_s"] > 0.0
    assert row["text_read_s"] + row["source_kinematics_s"] < row["ingest_s"]
    assert row["parquet_encode_s"] > 0.0 and row["parquet_read_s"] > 0.0
