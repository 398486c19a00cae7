"""Stage ``robot_model@<robot>``: the fingerprint of one robot's MuJoCo model.

Writes ``robot_models/robot=<robot>/xml.json`` (the sha256 of the MJCF and of every XML file it
includes) and ``robot_models/robot=<robot>/assets.json`` (of every mesh, skin, height-field and
texture file it loads; :mod:`pipeline.robots.model_files`), names relative to the MJCF's
folder. The shape fit, the retargeting, the export and the motion library, which use the
model's kinematics, depend on ``xml.json``; training and evaluation (which simulate the robot)
and the previews (which draw its meshes) on both: an edit to the model's dynamics or meshes can
leave every retargeted motion byte for byte the same, and would otherwise rerun no training.
The stage depends on the robot's ``model_dir``, the folder that holds the MJCF and every file it
includes or loads, so DVC reruns it after an edit to any of them (or to another file there: the
fingerprint then stays the same and nothing after it reruns). A model with a file outside
``model_dir``, or in a folder linked into it (DVC's walk does not enter those; linked files it
reads), is refused, naming the file: DVC would not see that file's edits; so is a ``model_dir``
that holds this stage's own outputs.
"""

from __future__ import annotations

import os
from pathlib import Path

import hydra
from omegaconf import DictConfig

from pipeline.io.parquet import write_json
from pipeline.robots.model import mjcf_path
from pipeline.robots.model_files import files_outside, fingerprint, model_asset_files, model_xml_files
from stages._common import HYDRA, dataset_path, log, require_robot, robot_config


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    name = require_robot(cfg)
    robot = robot_config(cfg, name)
    mjcf = mjcf_path(robot)
    if robot.model_dir is None:
        raise ValueError(f"robot {name}: give `model_dir`, the folder that holds its MJCF ({mjcf}) and every "
                         f"file it loads (robot_model@{name} depends on it)")
    xml, assets = model_xml_files(mjcf), model_asset_files(mjcf)
    outside = files_outside(xml + assets, robot.model_dir)
    if outside:
        raise ValueError(f"robot {name}: {len(outside)} file(s) its model loads lie outside its model_dir "
                         f"{robot.model_dir}, or in a folder linked into it ({', '.join(map(str, outside[:3]))}), "
                         f"so DVC would not rerun robot_model@{name} after editing them: set "
                         f"robots.{name}.model_dir to a folder that holds them all (linked files are fine)")
    out = dataset_path(cfg, "robot_models") / f"robot={name}"
    if Path(os.path.realpath(out)).is_relative_to(os.path.realpath(robot.model_dir)):
        raise ValueError(f"robot {name}: its model_dir {robot.model_dir} holds this stage's own output {out}, "
                         f"which DVC would then find changed after every run: give the folder of the model alone")
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "xml.json", {"robot": name, "files": fingerprint(xml, mjcf.parent)})
    write_json(out / "assets.json", {"robot": name, "files": fingerprint(assets, mjcf.parent)})
    log.info("robot model %s: %d XML files, %d asset files", name, len(xml), len(assets))


if __name__ == "__main__":
    main()
