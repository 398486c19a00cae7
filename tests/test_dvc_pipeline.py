"""The pipeline as a user runs it, through the README's commands in a shell whose PATH does not
hold the virtualenv: the demo's outputs, a second run that does nothing, one threshold change
through both the plain-repro and the `dvc exp run -S` paths, the one-line switch to the real
samples, queries over the outputs and the report in headless Chromium.

Every test reads the demo's outputs (:func:`tests.workspace.demo_copy`: the workspace's own when
``make demo`` has just run, as in ``.ci/run``); tests that change something change their own
copy of it, so no test depends on another's leftovers or on the order they run in."""

import json
import urllib.parse
from pathlib import Path

import pandas as pd
import pytest
import yaml

from pipeline.retarget.metrics import PLANTED_GOALS, QUALITY_GOALS
from pipeline.config import compose
from pipeline.learning.motion_library import MotionLibrary
from tests.chromium import crawl
from stages.export import export_model
from tests.conftest import SHARED
from tests.test_exporters import read_back
from tests.test_robot_model_files import linked_model_copy
from tests.workspace import clone, demo_copy, ran_stages, run

pytestmark = pytest.mark.slow

#: Settings that keep every stage but shrink the expensive ones in the copies the tests change:
#: 2 training iterations on 16 environments, baselines on 1 chunk per source, 1 s previews.
FAST = ("train.teacher.iterations=2 train.student.iterations=2 train.env.num_envs=16 train.probe_envs=8 "
        "retarget.max_eval_chunks=1 report.preview_seconds=1.0 report.clip_pages_per_source=1")
#: The G1 alone: the other robots' defaults deleted.
G1_ONLY = "~robot@robots.h1_2 ~robot@robots.g1_29dof"


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    return demo_copy(tmp_path_factory)


def _params(repo) -> dict:
    return yaml.safe_load((repo / "params.yaml").read_text())


def test_the_demo_wrote_every_output(demo):
    repo, _ = demo
    params = _params(repo)
    generator = params["sources"]["synthetic"]["generator"]
    metrics = json.loads((repo / "metrics" / "curation.json").read_text())
    assert set(metrics) == {"synthetic"}
    synthetic = metrics["synthetic"]
    assert synthetic["input_clips"] == generator["clips_per_kind"] * len(generator["kinds"])
    assert 0 < synthetic["kept_chunks"] < synthetic["chunks"] and sum(synthetic["rejections"].values()) > 0
    quality = json.loads((repo / "metrics" / "retarget_quality.json").read_text())
    assert set(quality) == set(params["robots"])
    for robot, entry in quality.items():
        assert set(entry["methods"]) == set(params["retarget"]["evaluate"]), robot
        compared = {m["clips"] for m in entry["methods"].values()}
        assert compared == {entry["compared_chunks"]} and 0 < entry["compared_chunks"] <= synthetic["kept_chunks"]
        dataset = entry["dataset"]
        assert dataset["clips"] == synthetic["kept_chunks"] and dataset["failed_clips"] == 0, robot
        assert dataset["planted_pairs"] > 0
        for metric, goal in {**QUALITY_GOALS, **PLANTED_GOALS}.items():
            assert dataset[metric] >= goal, (robot, metric, dataset[metric], goal)
    cfg = compose([])
    exported = {robot: export_model(cfg, robot) for robot in params["robots"]}
    for robot in params["robots"]:  # every trainer format, every kept chunk, the model's joint order
        for fmt in params["export"]["formats"]:
            folder = repo / "data" / "synthetic" / "exports" / f"robot={robot}" / fmt
            manifest = json.loads((folder / "manifest.json").read_text())
            assert manifest["robot"] == robot and not manifest["failed"], (robot, fmt)
            assert len(manifest["clips"]) == synthetic["kept_chunks"], (robot, fmt)
            assert all((folder / e["file"]).stat().st_size > 0 for e in manifest["clips"])
            first = manifest["clips"][0]  # read back: the frames and joints the manifest names
            back = read_back(fmt, folder / first["file"], exported[robot])
            assert back["qpos"].shape == (first["frames"], 7 + len(manifest["joint_names"])), (robot, fmt)
    timing = json.loads((repo / "metrics" / "timing" / "retarget-g1.json").read_text())
    assert timing["methods"]["physink"]["frames_per_second_per_core"] > 0
    tracking = json.loads((repo / "metrics" / "tracking.json").read_text())
    thresholds = params["train"]["evaluation"]["thresholds"]
    labels = {f"{round(100 * d)}cm" for d in thresholds}
    assert set(tracking) == set(params["train"]["robots"])
    for robot, policies in tracking.items():
        assert set(policies) == set(params["train"]["evaluation"]["policies"])
        for policy, sets in policies.items():
            assert set(sets) == {"held_out"} and set(sets["held_out"]) == labels
            for rates in sets["held_out"].values():
                assert set(rates) == {"total", "stationary", "angular", "vertical", "horizontal"}
                assert 0.0 <= rates["total"] <= 100.0
    clips = pd.read_parquet(repo / "data" / "synthetic" / "tracking" / "robot=g1")
    assert len(clips) > 0 and set(clips.policy) == set(params["train"]["evaluation"]["policies"])
    assert (clips.split == "held_out").all() and sorted(set(clips.threshold_m)) == sorted(thresholds)
    per_clip = clips.groupby(["policy", "chunk_id"]).size()
    assert (per_clip == len(thresholds)).all()
    for name in ("teacher", "student"):
        assert (repo / "data" / "synthetic" / "policies" / "robot=g1" / f"{name}.pt").stat().st_size > 0


def test_a_second_make_demo_does_nothing(demo):
    repo, env = demo
    out = run("make demo", repo, env)
    assert ran_stages(out) == set() and "Data and pipelines are up to date" in out


def test_a_threshold_change_reruns_only_what_it_affects(demo, tmp_path_factory):
    """A stricter root-jerk limit through `make repro S=...` (plain `dvc repro` of the recomposed
    params.yaml) reruns curation and what depends on it, not ingest or the shape fits; the same
    setting through `make exp S=...` (`dvc exp run -S`) then finds nothing to do, because it
    composes the same parameters, and records the experiment. The G1 alone (the other robots'
    defaults deleted, as a user would): every robot's stages come from one `foreach`. The
    short settings change the retargeting, training and report parameters too, so those stages
    rerun whatever the threshold; what the threshold alone decides is that ingest and the shape
    fits do not, that curation rejects more, and that the retargeted set follows it."""
    repo = clone(tmp_path_factory, demo[0], "threshold")
    env = demo[1]
    before = json.loads((repo / "metrics" / "curation.json").read_text())["synthetic"]
    settings = f"curation.thresholds.root_jerk_max=20 {FAST} {G1_ONLY}"
    out = run(f'make repro S="{settings}"', repo, env)
    ran = ran_stages(out)
    assert "ingest@synthetic" not in ran and not any(s.startswith("shape@") for s in ran), ran
    assert {"curate@synthetic", "curation_summary", "retarget@g1", "export@g1", "retarget_summary",
            "motion_library@g1", "train_teacher@g1", "distill_student@g1", "evaluate_tracking@g1",
            "report"} <= ran, ran
    stricter = json.loads((repo / "metrics" / "curation.json").read_text())["synthetic"]
    assert stricter["rejections"]["root_jerk"] > before["rejections"]["root_jerk"]
    assert stricter["input_clips"] == before["input_clips"] and stricter["kept_chunks"] < before["kept_chunks"]
    assert _params(repo)["curation"]["thresholds"]["root_jerk_max"] == 20
    quality = json.loads((repo / "metrics" / "retarget_quality.json").read_text())
    assert set(quality) == {"g1"} and quality["g1"]["dataset"]["clips"] == stricter["kept_chunks"]
    # the report covers the configured robot alone (the others' stage outputs stay on disk)
    report = repo / "data" / "synthetic" / "report"
    index = (report / "index.html").read_text()
    assert (report / "clips" / "g1").is_dir() and "g1" in index
    for other in ("h1_2", "g1_29dof"):
        assert not (report / "clips" / other).exists() and other not in index, other
    out = run(f'make exp S="{settings}"', repo, env)
    assert ran_stages(out) == set(), out
    shown = json.loads(_exp_show(repo, env))
    assert "root_jerk_max" in json.dumps(shown)


def test_a_robot_setting_reruns_that_robots_stages_alone(demo, tmp_path_factory):
    """Each robot's stages depend on its own settings file (``settings/robot=<r>.json``, written
    by the ``settings`` stage), not on every robot's settings: a changed H1-2 setting reruns the
    H1-2's shape fit and retargeting and none of the other robots'; a robot taken out of the
    configuration reruns the stages over every robot (the summary), and nothing else."""
    repo = clone(tmp_path_factory, demo[0], "robot-setting")
    env = demo[1]
    settings = repo / "data" / "synthetic" / "settings"
    g1 = (settings / "robot=g1.json").read_bytes()
    targets = "export@g1 export@h1_2 export@g1_29dof retarget_summary"
    out = run(f'make repro S="robots.h1_2.limit_factor=0.95" T="{targets}"', repo, env)
    assert ran_stages(out) == {"settings", "shape@h1_2", "retarget@h1_2", "export@h1_2", "retarget_summary"}, out
    assert json.loads((settings / "robot=h1_2.json").read_text())["limit_factor"] == 0.95
    assert (settings / "robot=g1.json").read_bytes() == g1
    out = run('make repro S="robots.h1_2.limit_factor=0.95 ~robot@robots.g1_29dof" T="retarget_summary"', repo, env)
    assert ran_stages(out) == {"settings", "retarget_summary"}, out
    assert sorted(p.name for p in settings.glob("robot=*.json")) == ["robot=g1.json", "robot=h1_2.json"]
    assert set(json.loads((repo / "metrics" / "retarget_quality.json").read_text())) == {"g1", "h1_2"}


def _changed_stages(repo, env) -> set[str]:
    """The stages ``dvc status`` finds out of date (nothing runs): each stage's own dependencies
    against ``dvc.lock``, so a stage is listed for what it depends on itself."""
    out = run('make --no-print-directory dvc ARGS="status --json"', repo, env)
    lines = [line for line in out.splitlines() if line.startswith("{")]
    assert len(lines) == 1, f"`dvc status --json` printed no single JSON line:\n{out}"
    return set(json.loads(lines[0]))


def test_the_learning_stages_rerun_for_their_own_settings(demo, tmp_path_factory):
    """The learning stages depend on the training settings without the list of trained robots
    (``train_settings/training.json``) and the evaluation on its own settings
    (``train_settings/evaluation.json``): with the H1-2 added to ``train.robots``, DVC finds the
    H1-2's learning stages and the tracking summary to run and none of the G1's; an evaluation
    setting makes the G1's evaluation out of date and not its training; a training setting its
    training stages (not its motion library, which reads ``train.library`` alone) and neither of
    the stages over every robot; a G1 setting every G1 stage, the learning ones included, and no
    H1-2 stage. Only the ``settings`` stage runs: the rest is ``dvc status``."""
    repo = clone(tmp_path_factory, demo[0], "learning-settings")
    env = demo[1]
    learning = ("motion_library", "train_teacher", "distill_student", "evaluate_tracking")
    g1_learning = {f"{stage}@g1" for stage in learning}
    added = "train.robots=[g1,h1_2]"
    out = run(f'make repro S="{added}" T="settings"', repo, env)
    assert ran_stages(out) == {"settings"}, out
    changed = _changed_stages(repo, env)
    assert {f"{stage}@h1_2" for stage in learning} | {"tracking_summary"} <= changed, changed
    assert not g1_learning & changed, changed
    training = repo / "data" / "synthetic" / "train_settings"
    assert "robots" not in json.loads((training / "training.json").read_text())
    assert json.loads((training / "evaluation.json").read_text())["num_envs"] == 32
    run(f'make repro S="{added} train.evaluation.num_envs=16" T="settings"', repo, env)
    changed = _changed_stages(repo, env)
    assert g1_learning & changed == {"evaluate_tracking@g1"}, changed
    run(f'make repro S="{added} train.teacher.seed=1" T="settings"', repo, env)
    changed = _changed_stages(repo, env)
    assert g1_learning & changed == g1_learning - {"motion_library@g1"}, changed
    assert not {"retarget_summary", "previews"} & changed, changed
    run(f'make repro S="{added} robots.g1.limit_factor=0.97" T="settings"', repo, env)
    changed = _changed_stages(repo, env)
    g1 = {f"{stage}@g1" for stage in ("shape", "retarget", "export")} | g1_learning
    assert g1 <= changed and not {"shape@h1_2", "retarget@h1_2", "export@h1_2"} & changed, changed


def test_an_edited_robot_mesh_reruns_what_simulates_or_draws_it(demo, tmp_path_factory):
    """The G1's model in a folder of its own (the shared one's files linked, one mesh copied),
    named by one override (``model_dir``; the MJCF's path follows it): once DVC has recorded it
    (``dvc commit``, nothing rerun), an edit to a file of that folder the model does not load
    (``scene.xml``) reruns ``robot_model@g1`` alone, whose fingerprint stays byte for byte the
    same, so nothing after it reruns; an edit to one mesh reruns it and finds the asset
    fingerprint changed: the G1's training, evaluation and the previews are out of date; its
    shape fit, retargeting, export and motion library (the model's kinematics, ``xml.json``)
    are not, nor any H1-2 stage."""
    repo = clone(tmp_path_factory, demo[0], "robot-model")
    env = demo[1]
    model = linked_model_copy(SHARED / "robots" / "g1", tmp_path_factory.mktemp("g1-model"), {"pelvis.STL"})
    run(f'make repro S="catalog.datasets.robot_g1.model_dir={model}" T="settings robot_model@g1"', repo, env)
    run('make dvc ARGS="commit -f"', repo, env)
    assert _changed_stages(repo, env) == set()
    settings = json.loads((repo / "data" / "synthetic" / "settings" / "robot=g1.json").read_text())
    assert settings["mjcf"] == f"{model}/custom.xml" and "model_dir" not in settings  # the model, not what is watched
    fingerprints = repo / "data" / "synthetic" / "robot_models" / "robot=g1"
    xml, assets = (fingerprints / "xml.json").read_bytes(), (fingerprints / "assets.json").read_bytes()
    scene = model / "scene.xml"
    scene.write_text(scene.read_text() + "<!-- edited -->\n")
    assert _changed_stages(repo, env) == {"robot_model@g1"}
    out = run('make dvc ARGS="repro robot_model@g1"', repo, env)
    assert ran_stages(out) == {"robot_model@g1"}, out
    assert (fingerprints / "xml.json").read_bytes() == xml and (fingerprints / "assets.json").read_bytes() == assets
    assert _changed_stages(repo, env) == set()
    mesh = model / "meshes" / "pelvis.STL"
    mesh.write_bytes(b"edited".ljust(80) + mesh.read_bytes()[80:])  # the binary-STL header
    assert _changed_stages(repo, env) == {"robot_model@g1"}
    out = run('make dvc ARGS="repro robot_model@g1"', repo, env)
    assert ran_stages(out) == {"robot_model@g1"}, out
    assert (fingerprints / "xml.json").read_bytes() == xml and (fingerprints / "assets.json").read_bytes() != assets
    changed = _changed_stages(repo, env)
    assert {"train_teacher@g1", "distill_student@g1", "evaluate_tracking@g1", "previews"} <= changed, changed
    kinematic = {f"{stage}@g1" for stage in ("shape", "retarget", "export", "motion_library")}
    assert not kinematic & changed and not any(s.endswith("@h1_2") for s in changed), changed


def _exp_show(repo, env) -> str:
    out = run('make --no-print-directory dvc ARGS="exp show --json"', repo, env)
    return out[out.index("["):]


def test_one_line_switch_to_the_real_samples(demo, tmp_path_factory):
    """`make shared` (`dvc exp run -S dataset=shared`) runs the same stages over every sample in
    ../shared, in the profile's own data tree; the summaries and the motion library read exactly
    its sources. Here with short settings, the G1 alone (the other robots' defaults deleted, as a
    user would) and up to the motion library."""
    repo = clone(tmp_path_factory, demo[0], "shared")
    env = demo[1]
    out = run(f'make shared S="{FAST} {G1_ONLY}" T="curation_summary retarget_summary motion_library@g1"', repo, env)
    sources = {"cmu_bvh", "cmu_asfamc", "phuma_smplx", "humanml3d", "holosoma_climb"}
    assert {f"ingest@{s}" for s in sources} <= ran_stages(out)
    metrics = json.loads((repo / "metrics" / "curation.json").read_text())
    assert set(metrics) == sources
    expected_clips = {"cmu_bvh": 5, "cmu_asfamc": 11, "phuma_smplx": 1, "humanml3d": 1, "holosoma_climb": 5}
    for source, stats in metrics.items():
        assert stats["input_clips"] == expected_clips[source] and stats["rejected_inputs"] == 0, source
        assert stats["kept_chunks"] > 0, source
    data = repo / "data" / "shared"
    assert sorted(p.name for p in (data / "curated").glob("source=*")) == sorted(f"source={s}" for s in sources)
    quality = json.loads((repo / "metrics" / "retarget_quality.json").read_text())
    kept = sum(s["kept_chunks"] for s in metrics.values())
    assert set(quality) == {"g1"} and quality["g1"]["dataset"]["clips"] == kept
    library = pd.read_parquet(data / "motion_clips" / "robot=g1")
    assert len(library) == kept and set(library.clip_source) == sources
    # the video-derived source is the profile's test source: a tracking test set, never trained on
    video = library.clip_source == "phuma_smplx"
    assert video.sum() == metrics["phuma_smplx"]["kept_chunks"] > 0
    assert (library.split[video] == "test_source").all() and (library.split[~video] != "test_source").all()
    # the demo's profile keeps its own tree, untouched by the switch
    assert sorted(p.name for p in (repo / "data" / "synthetic" / "curated").glob("source=*")) == ["source=synthetic"]
    # a source taken out of the configuration drops out of the summaries and of the retargeting
    # tables (whose stages read the configured sources; its own stages' outputs stay on disk)
    out = run(f'make shared S="{FAST} {G1_ONLY} ~sources.humanml3d" T="curation_summary motion_library@g1"', repo, env)
    assert {"curation_summary", "retarget@g1", "motion_library@g1"} <= ran_stages(out), out
    assert "shape@g1" not in ran_stages(out), out  # holosoma's joint arrays still use the same reader
    rest = sources - {"humanml3d"}
    assert set(json.loads((repo / "metrics" / "curation.json").read_text())) == rest
    for table in ("retargeted", "retarget_metrics", "retarget_frames"):
        partitions = sorted(p.name for p in (data / table / "robot=g1").glob("source=*"))
        assert partitions == sorted(f"source={s}" for s in rest), (table, partitions)
    # another test source (a parameter the motion library declares) rebuilds it alone, and the
    # library records it for the evaluation
    out = run(f'make shared S="{FAST} {G1_ONLY} ~sources.humanml3d test_sources=[cmu_bvh]" '
              'T="motion_library@g1"', repo, env)
    assert ran_stages(out) == {"motion_library@g1"}, out
    library = pd.read_parquet(data / "motion_clips" / "robot=g1")
    mocap = library.clip_source == "cmu_bvh"
    assert mocap.sum() == metrics["cmu_bvh"]["kept_chunks"] > 0 and set(library.clip_source) == rest
    assert (library.split[mocap] == "test_source").all() and (library.split[~mocap] != "test_source").all()
    assert MotionLibrary.load(data / "motion_library" / "robot=g1" / "library.npz").test_sources == ("cmu_bvh",)
    # a test source that is not a configured source is refused, naming it
    out = run(f'make shared S="{FAST} {G1_ONLY} ~sources.humanml3d test_sources=[humanml3d]" '
              'T="motion_library@g1"', repo, env, check=False)
    assert "Error" in out and "test_sources ['humanml3d'] are not configured sources" in out, out


def test_queries_over_the_outputs(demo):
    """The README's ways of querying: pandas with partition filters (robot, source, category,
    pass/fail of a curation criterion), dask.dataframe over the same files; and every Parquet
    file of every catalog table matches the schema and version the catalog names."""
    import dask.dataframe as dd

    from pipeline.io import schema
    from pipeline.io.parquet import read_partitioned

    repo, _ = demo
    data = repo / "data" / "synthetic"
    report = pd.read_parquet(data / "chunk_report", filters=[("source", "=", "synthetic"), ("pass_root_jerk", "=", False)])
    assert len(report) > 0 and not report.pass_root_jerk.any() and "root_jerk" in ",".join(report.reject_reasons)
    limit = _params(repo)["curation"]["thresholds"]["root_jerk_max"]
    assert (report.root_jerk >= limit).all()
    motion = pd.read_parquet(data / "retargeted", filters=[("robot", "=", "g1"), ("source", "=", "synthetic")],
                             columns=["chunk_id", "num_frames", "robot"])
    clips = pd.read_parquet(data / "motion_clips", filters=[("category", "=", "horizontal")])
    assert len(clips) > 0 and set(clips.category) == {"horizontal"} and set(clips.chunk_id) <= set(motion.chunk_id)
    walking = motion.merge(clips, on="chunk_id")
    assert len(walking) == len(clips) and walking.num_frames.sum() > 0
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
        root = repo / entry["path"].replace("${...roots.data}", "data/synthetic")
        if root.exists():
            read_partitioned(root, expected)  # checks every file's schema and version
            checked += 1
    assert checked >= 10


def test_the_report_opens_in_chromium_on_every_page(demo):
    """Every page of the report (the summary, the clip lists, a page per selected chunk), reached
    by following its links from index.html, renders in headless Chromium: no console errors, no
    broken images, no link to a missing file or anchor; the summary rows lead to the clips. A
    machine without Chromium fails this test (``make setup`` installs it)."""
    repo, _ = demo
    params = _params(repo)
    report = repo / "data" / "synthetic" / "report"
    previews = json.loads((repo / "data" / "synthetic" / "previews" / "index.json").read_text())
    assert previews["rendered"] and len(previews["previews"]) > 0, previews
    assert "Tracking success rates" in (report / "index.html").read_text()
    seen = crawl([report / "index.html"])
    for page, view in seen.items():
        assert view["errors"] == [] and view["broken_images"] == [], (page, view)
        for link in view["links"]:
            parts = urllib.parse.urlparse(link)
            target = Path(urllib.parse.unquote(parts.path))
            assert target.exists(), (page, link)
            if parts.fragment and target.suffix == ".html":
                assert parts.fragment in seen[target.resolve()]["ids"], (page, link)
    robots = sorted(params["robots"])
    kept = json.loads((repo / "metrics" / "curation.json").read_text())["synthetic"]["kept_chunks"]
    per_source = params["report"]["clip_pages_per_source"]
    pages = [p for p in seen if p.parents[2].name == "clips"]  # clips/<robot>/<source>/<chunk>.html
    assert len(pages) == len(robots) * min(per_source, kept) == len(previews["previews"])
    for page in pages:  # its distributions, its foot series, its preview
        assert seen[page]["images"] == 3 and seen[page]["height"] > 1500, page
    index = seen[(report / "index.html").resolve()]
    assert index["images"] == 2 * len(robots) + 1  # radar charts, rejections, one preview per robot
    for robot in robots:  # the dataset method's row of each robot leads to its clip list, and on to pages
        listing = (report / "clips" / f"{robot}.html").resolve()
        assert any(urllib.parse.unquote(link).endswith(f"clips/{robot}.html#method-physink") for link in index["links"])
        assert len({link for link in seen[listing]["links"] if f"/clips/{robot}/" in link}) == min(per_source, kept)
