"""DVC orchestration on a throw-away copy of the repository: repro, no-op, incrementality, exps."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from tests.chromium import chromium_binary, load_page
from tests.conftest import ROOT, SHARED

pytestmark = pytest.mark.slow


def run(cmd: list[str], cwd: Path) -> str:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}",
           "PHUMA_SHARED": str(SHARED)}
    out = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    assert out.returncode == 0, f"{' '.join(cmd)} failed:\n{out.stdout}\n{out.stderr}"
    return out.stdout + out.stderr


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """The working tree's tracked and untracked (not ignored) files, committed in a new repo."""
    dest = tmp_path_factory.mktemp("repo")
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        src = ROOT / name
        if src.is_file() or src.is_symlink():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name, follow_symlinks=False)
    for args in (["init", "-q"], ["add", "-A"], ["-c", "user.name=t", "-c", "user.email=t@t",
                                                  "commit", "-qm", "copy"]):
        run(["git", *args], dest)
    reset(dest)
    return dest


#: Orchestration tests keep every stage but shrink the expensive ones: 2 training iterations on
#: 16 environments (tests/test_learning.py checks cpu_demo's learning), the baseline retargeting
#: methods measured on 4 chunks per source (PhySINK still retargets every chunk), 1 s previews.
FAST = ["train.teacher.iterations=2", "train.student.iterations=2", "train.env.num_envs=16", "train.probe_envs=8",
        "retarget.max_eval_chunks=4", "report.preview_seconds=1.0"]
#: ... and half the synthetic dataset (2 clips of each kind, 16 in all; 2 of them held out).
SYNTHETIC = ["sources.synthetic.generator.clips_per_kind=2"]


def reset(repo: Path) -> None:
    """Committed conf/ and params.yaml, recomposed for this machine's $PHUMA_SHARED (the copy
    does not sit beside ../shared) with short training."""
    run(["git", "checkout", "-q", "--", "conf", "params.yaml"], repo)
    run([sys.executable, "-m", "stages.compose", *FAST, *SYNTHETIC], repo)


def exp_run(repo: Path, *overrides: str) -> str:
    return run(["dvc", "exp", "run", *[a for o in (*overrides, *FAST) for a in ("-S", o)]], repo)


LEARNING = {"motion_library@g1", "train_teacher@g1", "distill_student@g1", "evaluate_tracking@g1",
            "tracking_summary"}
RETARGET = {"retarget@g1", "retarget@h1_2", "retarget_summary", *LEARNING, "previews", "report"}


def _ran(log: str) -> set[str]:
    return {line.split("'")[1] for line in log.splitlines() if line.startswith("Running stage")}


def test_repro_noop_and_incremental_rerun(repo):
    first = run(["dvc", "repro"], repo)
    assert _ran(first) == {"ingest@synthetic", "curate@synthetic", "curation_summary", *RETARGET,
                           "shape@g1", "shape@h1_2"}
    metrics = json.loads((repo / "metrics" / "curation.json").read_text())["synthetic"]
    assert metrics["input_clips"] == 16 and 0 < metrics["kept_chunks"] < metrics["chunks"]
    assert sum(metrics["rejections"].values()) > 0
    quality = json.loads((repo / "metrics" / "retarget_quality.json").read_text())
    assert set(quality) == {"g1", "h1_2"}
    for robot, methods in quality.items():
        assert set(methods) == {"ik", "sink", "sink_feasibility", "sink_feasibility_ground", "physink"}
        physink = methods["physink"]
        assert physink["clips"] == metrics["kept_chunks"] and physink["joint_feasibility"] >= 99.0
        assert physink["motion_fidelity"] >= 95.0 and physink["non_floating"] >= 99.0
    tracking = json.loads((repo / "metrics" / "tracking.json").read_text())
    assert set(tracking) == {"g1"} and set(tracking["g1"]) == {"pd_replay", "teacher", "student"}
    for policy, sets in tracking["g1"].items():
        assert set(sets) == {"held_out"} and set(sets["held_out"]) == {"15cm", "50cm"}
        for rates in sets["held_out"].values():
            assert set(rates) == {"total", "stationary", "angular", "vertical", "horizontal"}
            assert 0.0 <= rates["total"] <= 100.0
    clips = pd.read_parquet(repo / "data" / "tracking" / "robot=g1")
    assert set(clips.policy) == {"pd_replay", "teacher", "student"} and (clips.split == "held_out").all()
    for name in ("teacher", "student"):
        assert (repo / "data" / "policies" / "robot=g1" / f"{name}.pt").stat().st_size > 0

    second = run(["dvc", "repro"], repo)
    assert _ran(second) == set() and "Data and pipelines are up to date" in second

    conf = repo / "conf" / "curation" / "default.yaml"
    conf.write_text(conf.read_text().replace("root_jerk_max: 50.0", "root_jerk_max: 20.0"))
    run([sys.executable, "-m", "stages.compose", *FAST, *SYNTHETIC], repo)
    third = run(["dvc", "repro"], repo)
    # and what uses them; tracking_summary only when a success rate changed (DVC skips a stage
    # whose inputs are byte-identical)
    assert {"curate@synthetic", "curation_summary", *RETARGET} - {"tracking_summary"} <= _ran(third)
    assert _ran(third) <= {"curate@synthetic", "curation_summary", *RETARGET}
    stricter = json.loads((repo / "metrics" / "curation.json").read_text())["synthetic"]
    assert stricter["rejections"]["root_jerk"] > metrics["rejections"]["root_jerk"]
    assert stricter["input_clips"] == metrics["input_clips"]
    check_report(repo)


def test_queries_over_the_outputs(repo):
    """The README's ways of querying: pandas with partition filters (robot, source, category,
    pass/fail of a curation criterion), dask.dataframe over the same files; and every Parquet
    file of every catalog table matches the schema and version the catalog names."""
    import dask.dataframe as dd
    import yaml

    from pipeline.io import schema
    from pipeline.io.parquet import read_partitioned

    data = repo / "data"
    report = pd.read_parquet(data / "chunk_report", filters=[("source", "=", "synthetic"), ("pass_root_jerk", "=", False)])
    assert len(report) > 0 and not report.pass_root_jerk.any() and "root_jerk" in ",".join(report.reject_reasons)
    limit = yaml.safe_load((repo / "params.yaml").read_text())["curation"]["thresholds"]["root_jerk_max"]
    assert (report.root_jerk >= limit).all()
    motion = pd.read_parquet(data / "retargeted", filters=[("robot", "=", "g1"), ("source", "=", "synthetic")],
                             columns=["chunk_id", "num_frames", "robot"])
    clips = pd.read_parquet(data / "motion_clips", filters=[("category", "=", "horizontal")])
    assert len(clips) > 0 and set(clips.category) == {"horizontal"} and set(clips.chunk_id) <= set(motion.chunk_id)
    walking = motion.merge(clips, on="chunk_id")
    assert walking.num_frames.sum() > 0
    lazy = dd.read_parquet(data / "chunk_report", filters=[("source", "=", "synthetic")])
    kept = lazy.groupby("kept").size().compute()
    assert kept[True] == len(motion) and kept.sum() == len(pd.read_parquet(data / "chunk_report"))
    catalog = yaml.safe_load((repo / "data_catalog.yaml").read_text())["datasets"]
    checked = 0
    for name, entry in catalog.items():
        if entry.get("format") != "parquet":
            continue
        expected = schema.SCHEMAS[entry["schema"]]
        assert int(expected.metadata[b"phuma.schema_version"]) == entry["schema_version"], name
        root = repo / entry["path"].replace("${...roots.data}", "data")
        if root.exists():
            read_partitioned(root, expected)  # checks every file's schema and version
            checked += 1
    assert checked >= 10


def check_report(repo: Path) -> None:
    """The report renders in headless Chromium: every figure loads, no console errors."""
    previews = json.loads((repo / "data" / "previews" / "index.json").read_text())
    page = repo / "data" / "report" / "index.html"
    assert "Tracking success rates" in page.read_text()
    if chromium_binary() is None:
        pytest.skip("Chromium is not installed (apt-get install chromium): the report was built but not loaded")
    seen = load_page(page)
    assert seen["errors"] == [] and seen["broken_images"] == [], seen
    radars, bars = 2, 2
    assert seen["images"] == radars + bars + len(previews["previews"]) and seen["height"] > 1000


def test_dvc_exp_run_with_a_hydra_override(repo):
    reset(repo)
    out = exp_run(repo, "curation.thresholds.foot_contact_min=0.9", *SYNTHETIC)
    assert "curate@synthetic" in out and "ingest@synthetic" not in _ran(out)
    params = (repo / "params.yaml").read_text()
    assert "foot_contact_min: 0.9" in params
    shown = run(["dvc", "exp", "show", "--json"], repo)
    assert "foot_contact_min" in shown


def test_one_line_switch_to_the_real_samples(repo):
    """`dvc exp run -S dataset=shared` runs the same stages over every sample in ../shared."""
    reset(repo)
    out = exp_run(repo, "dataset=shared")
    sources = {"cmu_bvh", "cmu_asfamc", "phuma_smplx", "humanml3d", "holosoma_climb"}
    assert {f"ingest@{s}" for s in sources} <= _ran(out)
    metrics = json.loads((repo / "metrics" / "curation.json").read_text())
    assert set(metrics) == sources
    expected_clips = {"cmu_bvh": 5, "cmu_asfamc": 11, "phuma_smplx": 1, "humanml3d": 1,
                      "holosoma_climb": 5}
    for source, stats in metrics.items():
        assert stats["input_clips"] == expected_clips[source] and stats["rejected_inputs"] == 0
        assert stats["chunks"] > 0
    assert sum(s["kept_chunks"] for s in metrics.values()) > 0
    # the video-derived source has the catalog role `test`: a tracking test set, never trained on
    library = pd.read_parquet(repo / "data" / "motion_clips" / "robot=g1")
    assert (library.split[library.clip_source == "phuma_smplx"] == "test_source").all()
    assert (library.split[library.clip_source != "phuma_smplx"] != "test_source").all()
    tracking = json.loads((repo / "metrics" / "tracking.json").read_text())["g1"]["teacher"]
    assert set(tracking) == {"held_out"} | ({"phuma_smplx"} if (library.clip_source == "phuma_smplx").any() else set())
