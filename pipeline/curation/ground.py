"""Ground estimation by majority vote over per-frame lowest foot points (paper 4.1.2), unbiased.

Per frame ``t`` the candidate ``m_t`` is the lowest of all foot-region points. Each candidate
gets one vote from every candidate within ``band`` (2.5 cm) of it; the winner is the candidate
with most votes (ties: the median of the tied candidates). The estimate is then refined to the
median of the candidates within ``band`` of the winner, re-centred until it stops moving.

Why not the reference's estimator: it votes with a one-sided window ``[m_i, m_i + 2 band]`` and
returns the window centre, which on clean data (where planted feet put many candidates exactly
on the ground and none below) lands ``band`` above the ground. A symmetric band and a median
refinement are unbiased: on clean data the median of the winning cluster is the ground itself.
"""

from __future__ import annotations

import numpy as np


def lowest_points(foot_points: np.ndarray) -> np.ndarray:
    """Height (T,) of the lowest foot point of each frame (foot_points (T, R, K, 3), Z-up)."""
    return foot_points[..., 2].reshape(foot_points.shape[0], -1).min(axis=1)


def estimate_ground(foot_points: np.ndarray, band: float = 0.025, max_iterations: int = 10) -> float:
    """Ground height (m) of a clip from its foot points (T, R, K, 3), Z-up."""
    heights = np.sort(lowest_points(foot_points).astype(np.float64))
    if heights.size == 0:
        raise ValueError("no frames to estimate the ground from")
    votes = np.searchsorted(heights, heights + band, side="right") - np.searchsorted(
        heights, heights - band, side="left")
    winners = heights[votes == votes.max()]
    estimate = float(np.median(winners))
    for _ in range(max_iterations):
        lo = np.searchsorted(heights, estimate - band, side="left")
        hi = np.searchsorted(heights, estimate + band, side="right")
        refined = float(np.median(heights[lo:hi]))
        if abs(refined - estimate) < 1e-6:
            break
        estimate = refined
    return estimate
