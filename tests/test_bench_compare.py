"""The compare benchmark's bookkeeping: which figures of a benchmark's JSON are its timed ones,
and which quality figures moved between a base run and a new one."""

from pipeline.bench.compare import flatten, moved, timed_figures

RETARGET = {
    "benchmark": "retarget", "machine": {"cpu": "x", "logical_cores": 2}, "chunks": 59,
    "robots": {"g1": {
        "ik": {"frames_per_second_per_core": 400.0, "non_skating": 72.4, "by_source": {
            "cmu_bvh": {"frames_per_second_per_core": 1.0, "non_skating": 70.0}}},
        "physink": {"frames_per_second_per_core": 1700.0, "ik_ratio": 4.25, "non_skating": 99.99,
                    "non_skating_planted": 99.37, "non_penetration": 100.0, "seconds": 3.5,
                    "goals_met": {"ik_ratio": True}},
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


def test_timed_figures_are_each_robot_and_method_s_speeds_not_per_source():
    assert timed_figures("retarget", RETARGET) == {"robots.g1.ik.frames_per_second_per_core": 400.0,
                                                   "robots.g1.physink.frames_per_second_per_core": 1700.0,
                                                   "robots.g1.physink.ik_ratio": 4.25}
    assert timed_figures("curation", CURATION) == {"sources.synthetic.fps_out_per_core": 21000.0,
                                                   "sources.cmu_bvh.fps_out_per_core": 4100.0}
    profile = {"ms_per_iteration": 11.2, "ms_per_iteration_by_group": {"assembly": 2.9},
               "calls_per_chunk": {"banded_solves": 3.73}, "chunks": 59}
    assert timed_figures("profile", profile) == {"ms_per_iteration": 11.2, "ms_per_iteration_by_group.assembly": 2.9,
                                                 "calls_per_chunk.banded_solves": 3.73}
    assert timed_figures("sim", {"steps_per_second": 1.0}) == {}


def test_moved_lists_quality_that_changed_and_never_timings():
    new = {**RETARGET, "machine": {"cpu": "y", "logical_cores": 2}}
    new["robots"] = {"g1": {**RETARGET["robots"]["g1"], "physink": {
        **RETARGET["robots"]["g1"]["physink"], "frames_per_second_per_core": 1900.0, "ik_ratio": 4.6,
        "seconds": 3.1, "non_skating_planted": 99.30}}}
    assert moved("retarget", RETARGET, new) == {"robots.g1.physink.non_skating_planted": (99.37, 99.30)}
    assert moved("retarget", RETARGET, RETARGET) == {}
    lifted = {"robots": {"g1": {"physink": {**RETARGET["robots"]["g1"]["physink"], "non_penetration": float("nan")}}}}
    assert list(moved("retarget", RETARGET, lifted)) == ["robots.g1.physink.non_penetration"]  # not a "ratio"
    assert moved("curation", CURATION, {"sources": [{**CURATION["sources"][0], "ingest_s": 0.5, "kept_chunks": 81},
                                                    CURATION["sources"][1]]}) == {"sources.synthetic.kept_chunks": (80.0, 81.0)}
    profile = {"ms_per_iteration": 11.2, "ms_per_iteration_by_group": {"assembly": 2.9}, "iterations": 330}
    faster = {"ms_per_iteration": 9.0, "ms_per_iteration_by_group": {"assembly": 2.0}, "iterations": 331}
    assert moved("profile", profile, faster) == {"iterations": (330.0, 331.0)}
