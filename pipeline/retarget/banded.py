"""Block-banded symmetric systems: the Gauss-Newton matrix of a trajectory problem.

Variables are frame-major: frame ``t`` owns ``x[t*m:(t+1)*m]``. A residual that touches frames
``t .. t+k`` couples blocks at most ``k`` apart, so ``H = J^T W J`` is block-banded.
:class:`BlockBanded` accumulates its upper blocks ``H[t, t+d]`` for ``d = 0..bandwidth`` and
solves with LAPACK's banded Cholesky (``scipy.linalg.solveh_banded``), never forming the dense
``(T m) x (T m)`` matrix.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.linalg import solveh_banded


@functools.lru_cache(maxsize=256)
def _band_index(frames: int, m: int, bandwidth: int):
    """Scatter indices from blocks (d, t, a, b) to LAPACK upper band storage (u + i - j, j):
    the band size ``u`` and, for every stored entry, its flat band index and flat block index."""
    u = (bandwidth + 1) * m - 1
    rows, cols, src = [], [], []
    a, b = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    for d in range(bandwidth + 1):
        for t in range(frames - d):
            i = t * m + a
            j = (t + d) * m + b
            keep = i <= j
            rows.append((u + i - j)[keep])
            cols.append(j[keep])
            src.append(np.ravel_multi_index((np.full(keep.sum(), d), np.full(keep.sum(), t),
                                             a[keep], b[keep]), (bandwidth + 1, frames, m, m)))
    dest = np.concatenate(rows) * (frames * m) + np.concatenate(cols)
    return u, dest, np.concatenate(src)


class BlockBanded:
    """Upper blocks ``blocks[d, t] = H[t, t+d]`` (m x m) of a symmetric block-banded matrix."""

    def __init__(self, frames: int, m: int, bandwidth: int) -> None:
        self.frames, self.m, self.bandwidth = frames, m, bandwidth
        self.blocks = np.zeros((bandwidth + 1, frames, m, m))

    def add_diagonal_blocks(self, blocks: np.ndarray) -> None:
        """``H[t, t] += blocks[t]`` (T, m, m)."""
        self.blocks[0] += blocks

    def add_coupling(self, d: int, blocks: np.ndarray) -> None:
        """``H[t, t+d] += blocks[t]`` for t = 0 .. T-d-1 (the lower half is implied)."""
        self.blocks[d, : self.frames - d] += blocks

    def diagonal(self) -> np.ndarray:
        return np.diagonal(self.blocks[0], axis1=1, axis2=2).reshape(-1)

    def solve(self, rhs: np.ndarray, damping: np.ndarray) -> np.ndarray:
        """Solve ``(H + diag(damping)) x = rhs`` (vectors of length T m)."""
        u, dest, src = _band_index(self.frames, self.m, self.bandwidth)
        ab = np.zeros((u + 1, self.frames * self.m))
        ab.reshape(-1)[dest] = self.blocks.reshape(-1)[src]
        ab[u] += damping
        return solveh_banded(ab, rhs, check_finite=False)

    def dense(self) -> np.ndarray:
        """The full matrix (for tests only)."""
        n = self.frames * self.m
        out = np.zeros((n, n))
        for d in range(self.bandwidth + 1):
            for t in range(self.frames - d):
                block = self.blocks[d, t]
                out[t * self.m:(t + 1) * self.m, (t + d) * self.m:(t + d + 1) * self.m] = block
                if d:
                    out[(t + d) * self.m:(t + d + 1) * self.m, t * self.m:(t + 1) * self.m] = block.T
        return out
