"""Foot contact scores and labels of the four regions (LH, LT, RH, RT), ground at z = 0.

* **Score** (graded, the paper's): the fraction of a region's points within ``band`` (2.5 cm) of
  the ground, in {0, 1/22, ..., 1}. Points below the band do not count, so a sunk foot scores 0.
* **Touch** (binary): at least ``min_score`` of the region's points at most ``band`` above the
  ground (points below it count: a sunk region is on the ground, unlike for the score) and its
  lowest point at most ``height_tolerance`` (1.75 cm) above it: the region is on the ground (or
  in it), moving or not.
* **Label** (binary, *planted*; used downstream for grounding, anti-skating and the
  contact-frame metrics): touching and moving horizontally slower than ``speed_max`` (10 cm/s,
  the region's point centroid, central differences, measured before curation's low-pass filter,
  which would smear a landing foot's speed into its first stance frames). A foot that lands or
  lifts off while still moving is not planted; a slow slide stays planted, so that
  retargeting's anti-skating term stops it.

Labels are validated against planted labels computed from the joints alone
(:mod:`pipeline.curation.planted`, per source in ``metrics/curation.json``). The tolerance is
where both checks hold: against those labels on the real samples (mocap joints wobble by about
a centimetre in stance, so 1 cm misses planted frames) and against the synthetic source's true
planted phases (2 cm also takes the last centimetre of a lifting foot).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.curation.planted import horizontal_speed


@dataclass(frozen=True)
class ContactConfig:
    band: float = 0.025
    min_score: float = 0.5
    height_tolerance: float = 0.0175
    speed_max: float = 0.10


def contact_scores(foot_points: np.ndarray, band: float) -> np.ndarray:
    """Scores (T, R) from foot points (T, R, K, 3) with the ground at z = 0."""
    return (np.abs(foot_points[..., 2]) <= band).mean(axis=-1).astype(np.float32)


def touching(foot_points: np.ndarray, cfg: ContactConfig) -> np.ndarray:
    """Regions on (or in) the ground (T, R), moving or not: see the module docstring."""
    z = foot_points[..., 2]
    return (np.mean(z <= cfg.band, axis=-1) >= cfg.min_score) & (z.min(axis=-1) <= cfg.height_tolerance)


def region_centroids(foot_points: np.ndarray) -> np.ndarray:
    """Centroids (..., R, 3) float64 of the regions' point sets (..., R, K, 3): one matrix
    product of each region's K x 3 numbers with an averaging matrix (``mean(axis=-2)`` reduces
    over an axis between the points and their three coordinates, several times slower)."""
    points = foot_points.shape[-2]
    average = np.tile(np.eye(3, dtype=foot_points.dtype), (points, 1)) / points  # (K * 3, 3)
    flat = np.ascontiguousarray(foot_points).reshape(-1, points * 3)
    return (flat @ average).astype(np.float64).reshape(foot_points.shape[:-2] + (3,))


def slow_regions(foot_points: np.ndarray, fps: float, cfg: ContactConfig) -> np.ndarray:
    """Regions (T, R) whose point centroid (foot points (T, R, K, 3)) moves horizontally slower
    than ``cfg.speed_max`` (central differences)."""
    return horizontal_speed(region_centroids(foot_points), fps) < cfg.speed_max


def contact_labels(touch: np.ndarray, slow: np.ndarray) -> np.ndarray:
    """Planted labels (T, R) of the four regions: touching (:func:`touching`) and slow
    (:func:`slow_regions`, of the points before filtering); see the module docstring."""
    return touch & slow
