"""Foot contact scores and labels of the four regions (LH, LT, RH, RT), ground at z = 0.

* **Score** (graded, the paper's): the fraction of a region's points within ``band`` (2.5 cm) of
  the ground, in {0, 1/22, ..., 1}. Points below the band do not count, so a sunk foot scores 0.
* **Label** (binary, used downstream for grounding, anti-skating and the contact-frame metrics):
  score >= ``min_score`` and the region's lowest point within ``height_tolerance`` (1 cm, the
  paper's evaluation tolerance) of the ground. The second condition separates a planted region
  from one that has just lifted by a centimetre or two, which the 2.5 cm band cannot.
  Horizontal motion is deliberately ignored: a sliding planted foot stays labelled, so that
  retargeting's anti-skating term acts on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactConfig:
    band: float = 0.025
    min_score: float = 0.5
    height_tolerance: float = 0.01


def contact_scores(foot_points: np.ndarray, band: float) -> np.ndarray:
    """Scores (T, R) from foot points (T, R, K, 3) with the ground at z = 0."""
    return (np.abs(foot_points[..., 2]) <= band).mean(axis=-1).astype(np.float32)


def contact_labels(foot_points: np.ndarray, scores: np.ndarray, cfg: ContactConfig) -> np.ndarray:
    """Binary contacts (T, R): see the module docstring."""
    lowest = foot_points[..., 2].min(axis=-1)
    return (scores >= cfg.min_score) & (np.abs(lowest) <= cfg.height_tolerance)
