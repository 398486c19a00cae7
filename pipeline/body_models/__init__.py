"""Body models behind one interface (:class:`pipeline.body_models.base.BodyModel`).

* ``anny``: free, Apache-2.0, the default (:mod:`pipeline.body_models.anny_body`);
* ``smplx``: the licensed SMPL-X model through the ``smplx`` package
  (:mod:`pipeline.body_models.smplx_body`); fails with a message naming the missing file.

Models are built once per process and reused (each dask worker builds its own).
"""

from __future__ import annotations

import functools

from pipeline.body_models.base import BodyModel, PosedBody

__all__ = ["BodyModel", "PosedBody", "get_body_model"]


def get_body_model(name: str, model_dir: str | None = None, gender: str = "neutral",
                   num_betas: int = 10) -> BodyModel:
    """The body model ``name`` ("anny" or "smplx"), built once per process for each set of the
    arguments that define it: Anny has no gender, model files or beta count (its shape is its
    phenotypes), so every call for it returns the same model whatever those arguments are."""
    if name == "anny":
        return _anny()
    if name == "smplx":
        return _smplx(model_dir, gender, num_betas)
    raise ValueError(f"unknown body model {name!r}; expected 'anny' or 'smplx'")


@functools.lru_cache(maxsize=1)
def _anny() -> BodyModel:
    from pipeline.body_models.anny_body import AnnyBody

    return AnnyBody()


@functools.lru_cache(maxsize=8)
def _smplx(model_dir: str | None, gender: str, num_betas: int) -> BodyModel:
    from pipeline.body_models.smplx_body import MissingModelFile, SmplxBody

    if not model_dir:
        raise MissingModelFile("body_model=smplx needs body_model.model_dir: the folder with "
                               "the licensed SMPLX_<GENDER>.npz files")
    return SmplxBody(model_dir, gender=gender, num_betas=num_betas)
