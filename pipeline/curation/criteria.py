"""The six chunk filters of PHUMA Table 7, as per-frame measures and per-chunk statistics.

All positions are Z-up metres with the ground at z = 0; ``fps`` is the clip rate.

==================  ======================================================  ============
criterion           statistic over the chunk                                 passes if
==================  ======================================================  ============
root_jerk           mean_t |d^3 pelvis / dt^3| (finite differences)          < 50 m/s^3
foot_contact        mean_t max_region contact score                          > 0.6
pelvis_min_height   min_t pelvis z                                           > 0.6 m
pelvis_max_height   max_t pelvis z                                           < 1.5 m
pelvis_bos          mean_t distance of the pelvis to the base of support     < 0.06 m
spine1_bos          mean_t distance of spine1 to the base of support         < 0.11 m
==================  ======================================================  ============

The root is the pelvis joint (for SMPL clips it differs from ``transl`` by a constant, which
leaves the jerk unchanged). Also measured, not filtered on: ``foot_skating``, the mean
horizontal speed (m/s) of the regions touching the ground over consecutive touching frames
(moving or not: a sliding foot counts), and ``contact_fraction``, the fraction of frames with
any planted region.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.curation.base_of_support import support_distance
from pipeline.curation.contacts import region_centroids
from pipeline.skeleton import BASE_OF_SUPPORT_JOINTS, PELVIS, SPINE1

CRITERIA = ("root_jerk", "foot_contact", "pelvis_min_height", "pelvis_max_height", "pelvis_bos",
            "spine1_bos")


@dataclass(frozen=True)
class Thresholds:
    root_jerk_max: float = 50.0
    foot_contact_min: float = 0.6
    pelvis_height_min: float = 0.6
    pelvis_height_max: float = 1.5
    pelvis_bos_max: float = 0.06
    spine1_bos_max: float = 0.11

    def passes(self, measures: dict[str, float]) -> dict[str, bool]:
        """Pass/fail of each criterion (NaN measures fail)."""
        m = measures
        return {
            "root_jerk": bool(m["root_jerk"] < self.root_jerk_max),
            "foot_contact": bool(m["foot_contact"] > self.foot_contact_min),
            "pelvis_min_height": bool(m["pelvis_min_height"] > self.pelvis_height_min),
            "pelvis_max_height": bool(m["pelvis_max_height"] < self.pelvis_height_max),
            "pelvis_bos": bool(m["pelvis_bos"] < self.pelvis_bos_max),
            "spine1_bos": bool(m["spine1_bos"] < self.spine1_bos_max),
        }


@dataclass(frozen=True)
class FrameMeasures:
    """Per-frame quantities of a whole clip, from which any chunk's statistics are cut."""

    jerk: np.ndarray  # (T - 3,): |d^3 p| of frames k..k+3
    max_score: np.ndarray  # (T,)
    pelvis_z: np.ndarray  # (T,)
    pelvis_bos: np.ndarray  # (T,)
    spine1_bos: np.ndarray  # (T,)
    region_speed: np.ndarray  # (T - 1, R): horizontal speed of region centroids, frame k -> k+1
    labels: np.ndarray  # (T, R) planted
    touch: np.ndarray  # (T, R) on the ground, moving or not


def frame_measures(joints: np.ndarray, foot_points: np.ndarray, scores: np.ndarray,
                   labels: np.ndarray, touch: np.ndarray, fps: float) -> FrameMeasures:
    """Per-frame measures of a ground-aligned clip: joints (T, 22, 3), foot points
    (T, R, K, 3), contact scores, planted labels and touching regions (T, R)."""
    pelvis = joints[:, PELVIS].astype(np.float64)
    jerk = np.linalg.norm(np.diff(pelvis, n=3, axis=0), axis=-1) * fps**3
    support = joints[:, list(BASE_OF_SUPPORT_JOINTS), :2].astype(np.float64)
    centroids = region_centroids(foot_points)[..., :2]
    bos = support_distance(joints[:, [PELVIS, SPINE1], :2].transpose(1, 0, 2), support)  # (2, T)
    return FrameMeasures(
        jerk=jerk,
        max_score=scores.max(axis=-1),
        pelvis_z=pelvis[:, 2],
        pelvis_bos=bos[0],
        spine1_bos=bos[1],
        region_speed=np.linalg.norm(np.diff(centroids, axis=0), axis=-1) * fps,
        labels=labels,
        touch=touch,
    )


def chunk_measures(frames: FrameMeasures, start: int, stop: int) -> dict[str, float]:
    """Statistics of the chunk ``[start, stop)`` (see the module table)."""
    jerk = frames.jerk[start:max(start, stop - 3)]
    labels = frames.labels[start:stop]
    touch = frames.touch[start:stop]
    moving = frames.region_speed[start:stop - 1]
    planted = touch[:-1] & touch[1:]
    return {
        "root_jerk": float(jerk.mean()) if jerk.size else float("nan"),
        "foot_contact": float(frames.max_score[start:stop].mean()),
        "pelvis_min_height": float(frames.pelvis_z[start:stop].min()),
        "pelvis_max_height": float(frames.pelvis_z[start:stop].max()),
        "pelvis_bos": float(frames.pelvis_bos[start:stop].mean()),
        "spine1_bos": float(frames.spine1_bos[start:stop].mean()),
        "foot_skating": float(moving[planted].mean()) if planted.any() else 0.0,
        "contact_fraction": float(labels.any(axis=-1).mean()),
    }
