"""Planted-foot labels from the human's own joints: an independent reference for the contact
labels (which come from the sole model) and for the retargeting metrics on contact frames.

Definition (per clip, Z-up metres, any ground offset): region ``r`` of a foot (the heel, proxied
by the ankle joint, or the toe, proxied by the toe-base joint, SMPL ``*_foot``) is **planted**
at frame ``t`` when

* its joint is within ``height_tolerance`` (2 cm) of the joint's *stance height*, and
* the joint moves horizontally slower than ``speed_max`` (10 cm/s, central differences).

The stance height of a joint is its height when that region stands on the floor, read off the
clip itself: the ``stance_percentile`` (10th) percentile of its height over the clip's slow
frames (horizontal speed under ``speed_max``). Nothing here uses the sole model, the foot
points or the ground estimate, so the labels can judge them. The definition assumes one flat
floor per clip and a clip in which each foot stands at least once (a clip without slow frames
for a joint has no planted frames for that region).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.skeleton import JOINT_INDEX

#: The joint standing in for each region, in the order of every (..., 4) contact array.
REGION_JOINTS: tuple[int, ...] = (JOINT_INDEX["left_ankle"], JOINT_INDEX["left_foot"],
                                  JOINT_INDEX["right_ankle"], JOINT_INDEX["right_foot"])


@dataclass(frozen=True)
class PlantedConfig:
    height_tolerance: float = 0.02
    speed_max: float = 0.10
    stance_percentile: float = 10.0


def horizontal_speed(points: np.ndarray, fps: float) -> np.ndarray:
    """Horizontal speeds (T, ...) of trajectories (T, ..., 3) by central differences (one-sided
    at the ends), m/s."""
    if len(points) < 2:
        return np.zeros(points.shape[:-1])
    return np.linalg.norm(np.gradient(points[..., :2], axis=0), axis=-1) * fps


def _region_tracks(joints: np.ndarray, fps: float, cfg: PlantedConfig) -> tuple[np.ndarray, np.ndarray]:
    """Each region's joint height (T, 4) and whether it is slow (T, 4)."""
    region = joints[:, list(REGION_JOINTS)].astype(np.float64)  # (T, 4, 3)
    return region[..., 2], horizontal_speed(region, fps) < cfg.speed_max


def _stance(height: np.ndarray, slow: np.ndarray, cfg: PlantedConfig) -> np.ndarray:
    out = np.full(height.shape[1], np.nan)
    for r in range(height.shape[1]):
        if slow[:, r].any():
            out[r] = np.percentile(height[slow[:, r], r], cfg.stance_percentile)
    return out


def stance_heights(joints: np.ndarray, fps: float, cfg: PlantedConfig) -> np.ndarray:
    """Stance height (4,) of each region's joint in a clip (joints (T, 22, 3)); NaN where the
    joint is never slow."""
    return _stance(*_region_tracks(joints, fps, cfg), cfg)


def planted_labels(joints: np.ndarray, fps: float, cfg: PlantedConfig,
                   stance: np.ndarray | None = None) -> np.ndarray:
    """Planted labels (T, 4) [LH, LT, RH, RT] of a clip (joints (T, 22, 3)); ``stance`` (4,) from
    :func:`stance_heights` of the whole clip when ``joints`` is a part of it."""
    height, slow = _region_tracks(joints, fps, cfg)
    heights = _stance(height, slow, cfg) if stance is None else np.asarray(stance, dtype=np.float64)
    return (height - heights <= cfg.height_tolerance) & slow  # NaN stance compares False


def label_agreement(labels: np.ndarray, reference: np.ndarray) -> dict[str, float | int | None]:
    """Precision, recall and F1 of binary ``labels`` against ``reference`` (same shape), with
    the counts behind them."""
    labels, reference = np.asarray(labels, bool), np.asarray(reference, bool)
    return agreement_from_counts(int(np.sum(labels & reference)), int(np.sum(labels & ~reference)),
                                 int(np.sum(~labels & reference)))


def agreement_from_counts(true_positive: int, false_positive: int, false_negative: int) -> dict[str, float | int | None]:
    """Precision, recall and F1 (``None`` when undefined) from the counts, with the counts."""
    tp, fp, fn = true_positive, false_positive, false_negative
    return {"precision": tp / (tp + fp) if tp + fp else None, "recall": tp / (tp + fn) if tp + fn else None,
            "f1": 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else None,
            "true_positive": tp, "false_positive": fp, "false_negative": fn}


def contact_validation(counts: list[dict[str, int]]) -> dict[str, float | int | None]:
    """Precision, recall and F1 of the planted labels against the joint-based reference over
    every frame and region of several shards' agreement counts (each a dict with
    ``true_positive``, ``false_positive`` and ``false_negative``)."""
    return agreement_from_counts(*(sum(c.get(k, 0) for c in counts)
                                   for k in ("true_positive", "false_positive", "false_negative")))
