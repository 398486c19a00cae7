"""Stage ``shape@<robot>``: shape adaptation (SINK) of the human body to one robot.

Writes ``body_shape/robot=<robot>/shape.json``: the robot's proportions (the per-bone scaling of
every source uses them) and, when a configured source holds SMPL parameters, the body model
(``body_model``) fitted to them: Anny phenotypes or SMPL-X betas.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from pipeline.io.parquet import write_json
from pipeline.retarget.body_fit import fit_anny, fit_smplx
from pipeline.retarget.shape import robot_proportions
from pipeline.robots.model import load_robot
from stages._common import HYDRA, dataset_path, log, require_robot, robot_config


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    name = require_robot(cfg)
    robot = load_robot(robot_config(cfg, name))
    proportions = robot_proportions(robot)
    needs_body = any(src.read.reader == "smpl_params" for src in cfg.sources.values())
    fit = None
    if needs_body:
        if cfg.body_model.name == "anny":
            fit = fit_anny(proportions)
        else:
            fit = fit_smplx(proportions, cfg.body_model.model_dir)
    out = dataset_path(cfg, "body_shape") / f"robot={name}" / "shape.json"
    write_json(out, {"robot": name, "proportions": proportions.lengths, "leg_m": proportions.leg,
                     "pelvis_offset_m": proportions.pelvis_offset.tolist(), "ankle_height_m": proportions.ankle_height,
                     "body_fit": fit})
    log.info("shape %s: leg %.3f m, body fit %s", name, proportions.leg,
             "none (no SMPL-parameter source)" if fit is None else
             f"{fit['body_model']} rms {100 * fit['rms_length_error_m']:.1f} cm")


if __name__ == "__main__":
    main()
