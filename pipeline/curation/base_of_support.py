"""Distance of a point to the base of support (paper Table 7), vectorised over frames.

The base of support of a frame is the convex hull of the ground projections of the left and
right ankle and foot joints. A point inside it is at distance 0; outside, its distance is the
Euclidean distance to the hull. For four points this needs no hull construction: a point lies in
their convex hull iff it lies in one of the four triangles they span, and outside the hull the
nearest hull point lies on one of the six segments between them. Degenerate hulls (collinear or
coincident points) are handled by the same formulas.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

_TRIANGLES = list(combinations(range(4), 3))
_SEGMENTS = list(combinations(range(4), 2))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z of the cross product of component-first 2-D vectors (2, ...)."""
    return a[0] * b[1] - a[1] * b[0]


def _in_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    d1, d2, d3 = _cross(b - a, p - a), _cross(c - b, p - b), _cross(a - c, p - c)
    area = np.abs(_cross(b - a, c - a))
    inside = ((d1 >= 0) & (d2 >= 0) & (d3 >= 0)) | ((d1 <= 0) & (d2 <= 0) & (d3 <= 0))
    return inside & (area > 1e-12)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab, ap = b - a, p - a
    t = np.clip((ap[0] * ab[0] + ap[1] * ab[1]) / np.maximum(ab[0] * ab[0] + ab[1] * ab[1], 1e-18), 0.0, 1.0)
    dx, dy = ap[0] - t * ab[0], ap[1] - t * ab[1]
    return np.sqrt(dx * dx + dy * dy)


def support_distance(point_xy: np.ndarray, support_xy: np.ndarray) -> np.ndarray:
    """Distance (..., T) of points (..., T, 2) to the convex hulls of ``support_xy`` (T, 4, 2),
    frame by frame (several points per frame, e.g. (2, T, 2), share one hull). Computed on
    component-first arrays, every operation one pass over the frames."""
    p = np.ascontiguousarray(np.moveaxis(point_xy, -1, 0), dtype=np.float64)  # (2, ..., T)
    s = np.ascontiguousarray(support_xy.transpose(1, 2, 0), dtype=np.float64)  # (4, 2, T)
    s = s.reshape(s.shape[:2] + (1,) * (p.ndim - 2) + s.shape[2:])  # (4, 2, 1..., T): one hull per frame
    inside = np.zeros(p.shape[1:], dtype=bool)
    for i, j, k in _TRIANGLES:
        inside |= _in_triangle(p, s[i], s[j], s[k])
    dist = np.min([_segment_distance(p, s[i], s[j]) for i, j in _SEGMENTS], axis=0)
    return np.where(inside, 0.0, dist)
