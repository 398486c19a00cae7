import pytest
import yaml

from pipeline.config import build
from pipeline.curation.curate import CurationConfig
from pipeline.synthetic import SyntheticConfig
from stages.compose import composed_params, main as compose_main
from tests.conftest import ROOT


def test_params_yaml_is_the_composition_of_conf(monkeypatch):
    """dvc repro reads params.yaml: it must equal what `dvc exp run` composes from conf/, for the
    shared-data location it was composed with (`make demo` recomposes it for the machine's
    $PHUMA_SHARED; the committed one has the default ../shared)."""
    text = (ROOT / "params.yaml").read_text()
    monkeypatch.setenv("PHUMA_SHARED", yaml.safe_load(text)["catalog"]["roots"]["shared"])
    assert text == composed_params([]), "params.yaml is stale: run `python -m stages.compose`"


def test_configs_build_the_library_dataclasses():
    params = yaml.safe_load(composed_params(["dataset=shared"]))
    assert build(CurationConfig, params["curation"]) == CurationConfig()
    synthetic = yaml.safe_load(composed_params([]))["sources"]["synthetic"]["generator"]
    synthetic.pop("sole")
    assert build(SyntheticConfig, synthetic).magnitudes.penetrate_depth == (0.18, 0.30)
    assert set(params["sources"]) == {"cmu_bvh", "cmu_asfamc", "phuma_smplx", "humanml3d",
                                      "holosoma_climb"}
    assert params["sources"]["cmu_bvh"]["path"] == params["catalog"]["datasets"]["cmu_bvh"]["path"]


def test_typos_in_config_fail_loudly():
    with pytest.raises(KeyError, match="root_jerk_mx"):
        build(CurationConfig, {"thresholds": {"root_jerk_mx": 40}})


def test_a_source_s_own_curation_settings_override_the_defaults(tmp_path):
    """holosoma's catalog entry sets the floor-under-platforms ground; the other sources keep
    conf/curation."""
    from pipeline.config import compose
    from pipeline.curation.shards import curate_tasks

    cfg = compose(["dataset=shared"])
    level = {s: curate_tasks(cfg, s, [tmp_path / "in.parquet"], tmp_path, tmp_path)[0].config.ground_level
             for s in ("holosoma_climb", "cmu_bvh")}
    assert level == {"holosoma_climb": "lowest", "cmu_bvh": "majority"}


@pytest.mark.parametrize("unset", ["robots.h1_2.model_dir=null", "robots.g1.mjcf=null"])
def test_a_robot_path_dvc_depends_on_left_unset_is_refused_before_dvc_runs(unset):
    """DVC fails every command with an unexpected error on a null path in a stage's
    dependencies: the composition refuses it, naming the robot and the key, and writes no
    ``params.yaml``; ``--check`` on the plain composition accepts it and writes nothing."""
    params = ROOT / "params.yaml"
    before = params.stat().st_mtime_ns
    robot, key = unset.split("=")[0].split(".")[1:]
    with pytest.raises(SystemExit, match=rf"robot {robot}: `{key}` is not set, and the DVC stages depend on it"):
        compose_main([unset])
    compose_main(["--check"])
    assert params.stat().st_mtime_ns == before
