"""What every reader needs besides the file: target rate, accepted rates, skeleton maps."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pipeline.errors import InputError
from pipeline.readers.skeleton_map import SkeletonMap


@dataclass(frozen=True)
class ReadOptions:
    """Reader settings (from the ``ingest`` config and the source's catalog entry).

    * ``target_fps``: every clip is resampled to this rate (30 Hz, as in PHUMA).
    * ``min_fps`` / ``max_fps``: source rates outside this range are rejected as unsupported.
    * ``fps``: the source rate when files do not store one (``None``: reader default); for BVH,
      whose files always store one (``Frame Time``), the rate that replaces it.
    * ``skeleton_map``: a map name, or ``"auto"`` to detect the dialect from joint names.
    * ``body_model``: name of the body model that poses SMPL-parameter files ("anny", "smplx"),
      ``body_model_dir``: folder of licensed model files (SMPL-X only).
    * ``up_axis``: override of the vertical axis of SMPL-parameter files (``None``: per layout).
    """

    target_fps: float = 30.0
    min_fps: float = 10.0
    max_fps: float = 1000.0
    fps: float | None = None
    skeleton_map: str = "auto"
    skeleton_maps: dict[str, SkeletonMap] = field(default_factory=dict)
    body_model: str = "anny"
    body_model_dir: str | None = None
    up_axis: str | None = None

    def check_fps(self, path: str, fps: float) -> float:
        """Return ``fps`` if supported, else raise :class:`InputError`."""
        if not np.isfinite(fps) or not (self.min_fps <= fps <= self.max_fps):
            raise InputError(path, f"unsupported frame rate {fps:g} Hz (supported: "
                                   f"{self.min_fps:g} to {self.max_fps:g} Hz)")
        return float(fps)
