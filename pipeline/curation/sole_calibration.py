"""Per-clip calibration of the sole model's heights: where each foot region actually stands.

Positional sources (BVH, ASF/AMC, joint arrays, synthetic) have no mesh: their foot points come
from a sole model (:mod:`pipeline.foot_geometry`) with adult defaults for the ankle height and
the toe region, and a flat-foot pitch estimated per clip at ingest. A skeleton whose markers sit
higher on one foot, or whose toe joint is not at the ball of the foot, then stands that region a
centimetre or two above (or in) the floor on every stance, and the region's contact labels miss
those stances.

Calibration reads, on the filtered clip, where each region stands above the estimated ground
(Z-up metres): its **stance height** is the median height of the region's lowest point over its
*stance frames near the ground* -- frames where the region moves horizontally slower than the
contact speed limit (its source point centroid, central differences) and its lowest point is
within ``window`` of the ground. The region's points are then moved down by that height (up, where
it is negative), at most ``max_shift`` either way; a region with fewer than ``min_frames`` such
frames is not moved (its offset is reported as NaN). The offsets correct the sole model's ankle
height (heel regions) and toe height (toe regions) for this clip. Stances on raised
platforms lie farther than ``window`` from the floor and do not count; artifacts of whole-body
floating or sinking (tens of centimetres) are beyond ``max_shift`` and stay for curation to reject.

Mesh vertices of body-model sources are not calibrated: they are the body's surface, and a body
hovering over the floor is a defect of the motion that curation must see.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SoleCalibrationConfig:
    enabled: bool = True
    window: float = 0.04
    max_shift: float = 0.03
    min_frames: int = 15


def stance_offsets(foot_points: np.ndarray, slow: np.ndarray, cfg: SoleCalibrationConfig,
                   ground: float = 0.0) -> np.ndarray:
    """Stance height (R,) in metres above ``ground`` of each region of foot points (T, R, K, 3)
    (Z-up) over the frames where ``slow`` (T, R) (:func:`pipeline.curation.contacts.slow_regions`
    of the points before filtering): see the module docstring. NaN for regions with too few
    stance frames near the ground. The clip's :class:`~pipeline.foot_geometry.Sole` moves its
    regions down by these (:meth:`~pipeline.foot_geometry.Sole.calibrated`)."""
    lowest = foot_points[..., 2].min(axis=-1).astype(np.float64) - ground  # (T, R)
    stance = slow & (np.abs(lowest) <= cfg.window)
    out = np.full(foot_points.shape[1], np.nan)
    for r in range(out.size):
        if stance[:, r].sum() >= cfg.min_frames:
            out[r] = np.clip(np.median(lowest[stance[:, r], r]), -cfg.max_shift, cfg.max_shift)
    return out
