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


@functools.lru_cache(maxsize=8)
def get_body_model(name: str, model_dir: str | None = None, gender: str = "neutral",
                   num_betas: int = 10) -> BodyModel:
    """The body model ``name`` ("anny" or "smplx"), cached per process."""
    if name == "anny":
        from pipeline.body_models.anny_body import AnnyBody

        return AnnyBody()
    if name == "smplx":
        from pipeline.body_models.smplx_body import SmplxBody

        if not model_dir:
            from pipeline.body_models.smplx_body import MissingModelFile

            raise MissingModelFile("body_model=smplx needs body_model.model_dir: the folder with "
                                   "the licensed SMPLX_<GENDER>.npz files")
        return SmplxBody(model_dir, gender=gender, num_betas=num_betas)
    raise ValueError(f"unknown body model {name!r}; expected 'anny' or 'smplx'")
