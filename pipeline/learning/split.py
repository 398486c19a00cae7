"""Train/test split and motion categories of retargeted clips (paper 5.2).

**Split**: a clip is held out when the first 8 bytes of ``sha256("<source>/<clip id>")``, read as an
integer, fall in the lowest ``test_fraction`` of their range. It depends on nothing but the clip's
own name, so it is stable under re-runs and under adding or removing sources, and all chunks of a
clip fall on the same side.

**Categories** from the reference root trajectory of a clip (Z-up, metres, seconds), first match:

* ``horizontal``: mean horizontal pelvis speed >= ``horizontal_speed`` (0.4 m/s): walk, run;
* ``vertical``: pelvis height range >= ``vertical_range`` (0.08 m): squat, lunge, jump;
* ``angular``: total heading change >= ``angular_yaw`` (45 deg), or pelvis tilt range >=
  ``angular_tilt`` (20 deg), or a foot raised >= ``foot_lift`` (0.25 m) above its lowest point:
  bend, twist, turn, kick;
* ``stationary``: otherwise (stand, reach).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

CATEGORIES = ("stationary", "angular", "vertical", "horizontal")


def is_test_clip(source: str, clip_id: str, test_fraction: float = 0.1) -> bool:
    digest = hashlib.sha256(f"{source}/{clip_id}".encode()).digest()
    return int.from_bytes(digest[:8], "big") < test_fraction * 2**64


@dataclass(frozen=True)
class CategoryThresholds:
    horizontal_speed: float = 0.4
    vertical_range: float = 0.08
    angular_yaw_deg: float = 45.0
    angular_tilt_deg: float = 20.0
    foot_lift: float = 0.25


def motion_features(root_pos: np.ndarray, root_rot: np.ndarray, feet_z: np.ndarray, fps: float) -> dict[str, float]:
    """Features of a clip: root positions (T, 3), root rotations (T, 3, 3), foot heights (T, F)."""
    duration = max((len(root_pos) - 1) / fps, 1e-6)
    path = np.linalg.norm(np.diff(root_pos[:, :2], axis=0), axis=-1).sum()
    heading = np.unwrap(np.arctan2(root_rot[:, 1, 0], root_rot[:, 0, 0]))
    tilt = np.degrees(np.arccos(np.clip(root_rot[:, 2, 2], -1.0, 1.0)))
    return {
        "horizontal_speed": float(path / duration),
        "vertical_range": float(np.ptp(root_pos[:, 2])),
        "yaw_change_deg": float(np.degrees(np.abs(np.diff(heading)).sum())),
        "tilt_range_deg": float(np.ptp(tilt)),
        "foot_lift": float(np.max(feet_z - feet_z.min(axis=0))),
    }


def categorize(features: dict[str, float], t: CategoryThresholds) -> str:
    if features["horizontal_speed"] >= t.horizontal_speed:
        return "horizontal"
    if features["vertical_range"] >= t.vertical_range:
        return "vertical"
    if (features["yaw_change_deg"] >= t.angular_yaw_deg or features["tilt_range_deg"] >= t.angular_tilt_deg
            or features["foot_lift"] >= t.foot_lift):
        return "angular"
    return "stationary"
