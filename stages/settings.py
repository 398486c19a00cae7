"""Stage ``settings``: the resolved robot, source and training settings every later stage runs
with, one small JSON file each, under the profile's data tree: ``settings/robot=<name>.json``
(``robots.<name>``), ``settings/sources.json`` (``sources``) and ``settings/readers.json`` (the
readers the configured sources use); ``train_settings/training.json``
(``train`` without its list of trained robots and its evaluation settings) and
``train_settings/evaluation.json`` (``train.evaluation``).

The files are a fingerprint: the stages still read their settings from the composed
configuration (``params.yaml``), and depend on these files instead of declaring the settings as
DVC parameters. DVC copies every declared parameter into ``dvc.lock`` for each stage that
declares it and rewrites the whole lock after every stage, so a robot's settings declared by
each of its stages made the lock grow with robots times stages and every stage's bookkeeping
slower. Each file holds the resolved settings of its part of the composition (keys sorted), so
a changed setting reruns this stage first and then the stages of what changed:

* one robot's file (its settings without ``model_dir``, which names the folder ``robot_model``
  watches: a model edit reruns what it changes through the model's fingerprint): that robot's
  stages; ``sources.json``: those that read the configured
  sources; ``readers.json``: the shape fits, which fit a body model only when some source
  holds SMPL parameters, so a source added or removed with a reader already in use reruns no
  fit; any of them: the stages over every robot, which depend on the whole ``settings`` folder;
* ``training.json``: the learning stages; ``evaluation.json``: the tracking evaluation alone
  (an evaluation setting retrains nothing). They are a folder of their own, so a training
  setting does not rerun the stages over every robot. ``train.robots`` is in neither: a
  learning stage of one robot reads that list only to refuse a robot that is not on it, so
  adding a trained robot leaves the others' learning stages alone.

A robot taken out of the configuration loses its file (DVC clears a stage's outputs before it
runs; a direct run writes every new file first, then removes those of robots no longer
configured). ``dvc repro -s <stage>`` runs that stage alone, without this one: after a settings
change, run without ``-s`` (or with ``settings`` first).
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from pipeline.io.parquet import write_json
from stages._common import HYDRA, dataset_path, log, plain


@hydra.main(**HYDRA)
def main(cfg: DictConfig) -> None:
    out, train_out = dataset_path(cfg, "settings"), dataset_path(cfg, "train_settings")
    for folder in (out, train_out):
        folder.mkdir(parents=True, exist_ok=True)
    for name in sorted(cfg.robots):
        robot = plain(cfg.robots[name])
        robot.pop("model_dir", None)  # which folder robot_model watches, not the model (its fingerprint is)
        write_json(out / f"robot={name}.json", robot)
    write_json(out / "sources.json", plain(cfg.sources))
    write_json(out / "readers.json", sorted({str(source.read.reader) for source in cfg.sources.values()}))
    train = plain(cfg.train)
    write_json(train_out / "evaluation.json", train.pop("evaluation"))
    train.pop("robots")
    write_json(train_out / "training.json", train)
    configured = {f"robot={name}.json" for name in cfg.robots}
    for old in out.glob("robot=*.json"):   # robots an earlier configuration had
        if old.name not in configured:
            old.unlink()
    log.info("settings of %d robots and %d sources in %s, of the training in %s",
             len(cfg.robots), len(cfg.sources), out, train_out)


if __name__ == "__main__":
    main()
