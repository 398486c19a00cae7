"""The curation benchmark's accounting: the calls it times apart are timed exclusively, restored
afterwards, and on a real BVH source they are a part of the ingest, never more."""

from __future__ import annotations

import sys
import time
import types

import pytest

import pipeline.readers.positional as positional
from pipeline.bench.curation import time_source, timed_calls
from pipeline.config import compose


@pytest.fixture
def nested_module():
    """A module whose ``outer`` (10 ms of its own) calls ``inner`` (200 ms) through the module."""
    module = types.ModuleType("nested_timing_probe")

    def inner() -> None:
        time.sleep(0.2)

    def outer() -> None:
        time.sleep(0.01)
        module.inner()

    module.inner, module.outer = inner, outer
    sys.modules[module.__name__] = module
    yield module
    del sys.modules[module.__name__]


def test_a_timed_call_inside_another_counts_for_its_own_key_only(nested_module):
    original = nested_module.outer
    with timed_calls((("outer", nested_module.__name__, "outer"), ("inner", nested_module.__name__, "inner"))) as spent:
        nested_module.outer()
    assert spent["inner"] >= 0.2
    assert 0.01 <= spent["outer"] < 0.1  # inner's 0.2 s counted again would put it past 0.2
    assert nested_module.outer is original  # restored on exit


def test_text_reading_is_timed_on_a_real_bvh_source_and_is_part_of_its_ingest():
    original = positional.read_bvh
    row = time_source(compose(["dataset=shared"]), "cmu_bvh", 0.0)
    assert positional.read_bvh is original
    assert row["repeats"] == 1 and row["frames_out"] > 0
    assert row["text_read_s"] > 0.0 and row["source_kinematics_s"] > 0.0
    assert row["text_read_s"] + row["source_kinematics_s"] < row["ingest_s"]
    assert row["parquet_encode_s"] > 0.0 and row["parquet_read_s"] > 0.0
