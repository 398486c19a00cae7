"""The compare benchmark's bookkeeping: which figures of a benchmark's JSON are its speeds, and
which quality figures moved between a base run and a new one."""

from pipeline.bench.compare import flatten, moved, speeds

RETARGET = {
    "benchmark": "retarget", "machine": {"cpu": "x", "logical_cores": 2}, "chunks": 59,
    "robots": {"g1": {
        "ik": {"frames_per_second_per_core": 400.0, "non_skating": 72.4, "by_source": {
            "cmu_bvh": {"frames_per_second_per_core": 1.0, "non_skating": 70.0}}},
        "physink": {"frames_per_second_per_core": 1700.0, "ik_ratio": 4.25, "non_skating": 99.99,
                    "non_skating_planted": 99.37, "seconds": 3.5, "goals_met": {"ik_ratio": True}},
    }},
}
CURATION = {"benchmark": "curation", "sources": [
    {"source": "synthetic", "fps_out_per_core": 21000.0, "ingest_s": 0.7, "kept_chunks": 80},
    {"source": "cmu_bvh", "fps_out_per_core": 4100.0, "ingest_s": 2.0, "kept_chunks": 12}]}


def test_flatten_names_list_rows_by_their_source_and_skips_flags():
    flat = flatten(CURATION)
    assert flat["sources.synthetic.fps_out_per_core"] == 21000.0
    assert flat["sources.cmu_bvh.kept_chunks"] == 12.0
    assert "robots.g1.physink.goals_met.ik_ratio" not in flatten(RETARGET)  # a bool is not a figure


def test_speeds_are_the_speed_leaves_of_each_robot_and_method_not_per_source():
    assert speeds("retarget", RETARGET) == {"robots.g1.ik.frames_per_second_per_core": 400.0,
                                            "robots.g1.physink.frames_per_second_per_core": 1700.0,
                                            "robots.g1.physink.ik_ratio": 4.25}
    assert speeds("curation", CURATION) == {"sources.synthetic.fps_out_per_core": 21000.0,
                                            "sources.cmu_bvh.fps_out_per_core": 4100.0}


def test_moved_lists_quality_that_changed_and_never_timings():
    new = {**RETARGET, "machine": {"cpu": "y", "logical_cores": 2}}
    new["robots"] = {"g1": {**RETARGET["robots"]["g1"], "physink": {
        **RETARGET["robots"]["g1"]["physink"], "frames_per_second_per_core": 1900.0, "ik_ratio": 4.6,
        "seconds": 3.1, "non_skating_planted": 99.30}}}
    assert moved(RETARGET, new) == {"robots.g1.physink.non_skating_planted": (99.37, 99.30)}
    assert moved(RETARGET, RETARGET) == {}
    assert moved(CURATION, {"sources": [{**CURATION["sources"][0], "ingest_s": 0.5, "kept_chunks": 81},
                                        CURATION["sources"][1]]}) == {"sources.synthetic.kept_chunks": (80.0, 81.0)}
