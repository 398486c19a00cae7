"""Chunk boundaries (paper 4.1.2: 4 s chunks, 0.5 s overlap, tails under 1 s merged).

Chunk ``k`` starts at ``k * (size - overlap)``. A chunk is extended to the end of the clip when
the next one would be shorter than ``min_frames``; clips shorter than ``min_frames`` give no
chunk. At 30 fps (size 120, overlap 15, min 30): 134 frames -> [134]; 135 -> [120, 30];
224 -> [120, 119]; 240 -> [120, 120, 30].
"""

from __future__ import annotations


def chunk_bounds(frames: int, size: int, overlap: int, min_frames: int) -> list[tuple[int, int]]:
    """Half-open frame ranges ``[start, stop)`` of the chunks of a clip of ``frames`` frames."""
    if not 0 <= overlap < size or min_frames < 1:
        raise ValueError(f"invalid chunking: size {size}, overlap {overlap}, min {min_frames}")
    bounds: list[tuple[int, int]] = []
    start = 0
    while start < frames:
        stop = start + size
        if stop + (min_frames - overlap) > frames:
            stop = frames
        if stop - start < min_frames:
            break
        bounds.append((start, stop))
        if stop == frames:
            break
        start = stop - overlap
    return bounds
