"""Ground estimation by majority vote over per-frame lowest foot points (paper 4.1.2), unbiased.

Per frame ``t`` the candidate ``m_t`` is the lowest of all foot-region points. Each candidate
gets one vote from every candidate within ``band`` (2.5 cm) of it; the winner is the candidate
with most votes (ties: the median of the tied candidates). The estimate is then refined to the
median of the candidates within ``band`` of the winner, re-centred until it stops moving.

**Clips on raised platforms** (``level="lowest"``, set per source in the catalog): where a
person climbs boxes and stands on them for most of a clip (holosoma's climbing), the majority
is a box top (0.43 to 0.96 m up in three of its five clips), and the clip's floor phases
would sink below the estimate. There the winner is the lowest candidate with at least
``min_share`` (10%) of the most votes: the floor under the boxes. From the feet alone this
cannot be told from a long sunk stretch (a penetration artifact, which the default keeps
below the ground), so it is the source's declaration, not a guess.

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


#: Which vote cluster is the ground: the paper's majority, or the lowest substantial one.
LEVELS = ("majority", "lowest")


def estimate_ground(foot_points: np.ndarray, band: float = 0.025, max_iterations: int = 10,
                    level: str = "majority", min_share: float = 0.1) -> float:
    """Ground height (m) of a clip from its foot points (T, R, K, 3), Z-up. ``level``: the
    majority's cluster, or the lowest cluster holding at least ``min_share`` of the most votes
    (see the module docstring), at that cluster's peak."""
    if level not in LEVELS:
        raise ValueError(f"ground level {level!r}: expected one of {LEVELS}")
    heights = np.sort(lowest_points(foot_points).astype(np.float64))
    if heights.size == 0:
        raise ValueError("no frames to estimate the ground from")
    votes = np.searchsorted(heights, heights + band, side="right") - np.searchsorted(
        heights, heights - band, side="left")
    if level == "lowest":
        seed = heights[int(np.argmax(votes >= min_share * votes.max()))]  # heights are sorted
        cluster = np.abs(heights - seed) <= 2.0 * band
        winners = heights[cluster & (votes == votes[cluster].max())]  # that cluster's peak
    else:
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
