"""Block-banded symmetric systems: the Gauss-Newton matrix of a trajectory problem.

Variables are frame-major: frame ``t`` owns ``x[t*m:(t+1)*m]``. A residual that touches frames
``t .. t+k`` couples blocks at most ``k`` apart, so ``H = J^T W J`` is block-banded.
:class:`BlockBanded` accumulates its upper blocks ``H[t, t+d]`` for ``d = 0..bandwidth`` and
writes them into LAPACK's band storage for the banded Cholesky
(:class:`~pipeline.retarget.banded_cholesky.BandedCholesky`), never forming the dense
``(T m) x (T m)`` matrix. The band is as wide as the couplings need
(:meth:`BlockBanded.half_bandwidth`): whoever adds to a block diagonal ``d >= 1`` declares how far
from the blocks' diagonal its entries reach (:meth:`BlockBanded.couple`; the adders here do it
themselves), so the band's shape is known without scanning the values, and it is the same at
every iterate. PhySINK's only couplings two frames apart are per-variable stencils and the root
rotation, so its band is ``2 m + 2`` wide instead of ``3 m - 1``, and the Cholesky (cost ~
``n u^2``) runs twice as fast. The blocks are copied into LAPACK's band storage through strided
views (one per block row and block diagonal), not element by element. A band a little narrower
than the one LAPACK factorises in blocks is stored that wide (:func:`storage_bandwidth`).
"""

from __future__ import annotations

import numpy as np

from pipeline.retarget.banded_cholesky import BandedCholesky

#: The narrowest half-bandwidth LAPACK's banded Cholesky (``dpbtrf``) factorises in blocks: the
#: reference ``ilaenv`` gives it block size 1 for ``kd <= 64`` (one column at a time, level-2 BLAS)
#: and 32 above (level-3 BLAS on 32 x 32 blocks), which runs faster per entry.
BLOCKED_HALF_BANDWIDTH = 65

#: Bands from this half-bandwidth up to :data:`BLOCKED_HALF_BANDWIDTH` are stored (zero rows
#: below the band) and factorised as :data:`BLOCKED_HALF_BANDWIDTH` wide, which is faster than their own
#: width column by column: ``python -m pipeline.bench banded`` times both (the G1's PhySINK band
#: is 60 wide, the H1-2's 56). Measured with OpenBLAS, whose ``dpbtrf`` and ``ilaenv`` are
#: reference LAPACK's; a LAPACK that blocks differently (MKL) may gain nothing: the benchmark says.
WIDEN_FROM = 52


def storage_bandwidth(half_bandwidth: int) -> int:
    """The half-bandwidth a band of ``half_bandwidth`` is stored and factorised with."""
    return BLOCKED_HALF_BANDWIDTH if WIDEN_FROM <= half_bandwidth < BLOCKED_HALF_BANDWIDTH else half_bandwidth


class BlockBanded:
    """Upper blocks ``blocks[d, t] = H[t, t+d]`` (m x m) of a symmetric block-banded matrix."""

    def __init__(self, frames: int, m: int, bandwidth: int) -> None:
        self.frames, self.m, self.bandwidth = frames, m, bandwidth
        self.blocks = np.zeros((bandwidth + 1, frames, m, m))
        self.reach = np.full(bandwidth + 1, -1)  # per block diagonal: the largest |b - a| of an entry
        self.reach[0] = m - 1

    def couple(self, d: int, reach: int) -> None:
        """Declare that block diagonal ``d`` has entries ``(a, b)`` with ``|b - a| <= reach``
        (entries further out must stay zero: the band leaves them out)."""
        self.reach[d] = max(self.reach[d], min(reach, self.m - 1))

    def add_diagonal(self, d: int, variables: slice, values: np.ndarray, start: int = 0) -> None:
        """``H[t, t+d][v, v] += values[t - start, i]`` for each variable ``v = range(m)[variables][i]``
        (through a strided view of the blocks' diagonals, not a gather and scatter)."""
        self.couple(d, 0)
        view = self.blocks[d, start:start + len(values), variables, variables]
        np.einsum("tii->ti", view)[...] += values

    def add_block(self, d: int, columns: slice, values: np.ndarray, start: int = 0) -> None:
        """``H[t, t+d][columns, columns] += values[t - start]`` (values (count, c, c))."""
        self.couple(d, columns.stop - columns.start - 1)
        self.blocks[d, start:start + len(values), columns, columns] += values

    def diagonal(self) -> np.ndarray:
        return np.diagonal(self.blocks[0], axis1=1, axis2=2).reshape(-1)

    def half_bandwidth(self) -> int:
        """The band LAPACK needs: the largest ``j - i`` of an entry ``H[i, j]`` the couplings
        allow. A block diagonal ``d`` whose entries sit near its diagonal (smoothness stencils,
        the root's rotation block) needs ``d m + reach``, far less than the dense ``(d + 1) m -
        1``."""
        if not self.frames:
            return 0
        coupled = [d * self.m + int(self.reach[d]) for d in range(min(self.bandwidth, self.frames - 1) + 1)
                   if self.reach[d] >= 0]
        return max(coupled)

    def band(self) -> np.ndarray:
        """LAPACK lower band storage ``ab[i - j, j] = H[i, j]`` (``j <= i <= j + U``) with ``U`` =
        :func:`storage_bandwidth` of :meth:`half_bandwidth`, in Fortran order as LAPACK reads it.
        Entry ``(a, b)`` of block ``H[t, t+d]`` is ``H[(t+d) m + b, t m + a]``: row ``d m + b - a``
        of column ``t m + a``. A block diagonal that fits the band whole is one strided copy; one
        that does not is copied by the diagonals its reach covers (the rest of it is zero: that is
        what :meth:`couple` declares)."""
        m, frames = self.m, self.frames
        n = frames * m
        u = storage_bandwidth(self.half_bandwidth())
        ab = np.zeros((u + 1, n), order="F")  # element (r, j) at element j (u + 1) + r of its buffer
        item = ab.itemsize
        column = m * (u + 1) * item  # one frame further along the band

        def view(start: int, shape: tuple[int, ...], strides: tuple[int, ...]) -> np.ndarray:
            """A writeable view of ``ab``'s buffer from element ``start`` (``np.ndarray`` on the
            buffer: a fraction of ``as_strided``'s cost, which a band of many views pays)."""
            return np.ndarray(shape, dtype=ab.dtype, buffer=ab, offset=start * item, strides=strides)

        for d in range(self.bandwidth + 1):
            count = frames - d
            if count <= 0 or self.reach[d] < 0:
                continue
            # entry (t, a, b) of block diagonal d: element t m (u + 1) + a u + d m + b
            if d == 0:  # the upper triangle of the block only (b >= a): the rest is its transpose
                for a in range(m):
                    view(a * (u + 1), (count, m - a), (column, item))[...] = self.blocks[0, :, a, a:]
            elif u >= (d + 1) * m - 1:
                view(d * m, (count, m, m), (column, u * item, item))[...] = self.blocks[d, :count]
            else:
                reach = int(self.reach[d])
                for k in range(-reach, reach + 1):  # entries (t, a, a + k)
                    first = max(0, -k)
                    view(first * (u + 1) + d * m + k, (count, m - abs(k)), (column, (u + 1) * item))[...] = \
                        np.diagonal(self.blocks[d, :count], offset=k, axis1=1, axis2=2)
        return ab

    def factor(self, damping: np.ndarray, band: np.ndarray | None = None) -> BandedCholesky:
        """The Cholesky factorisation of ``H + diag(damping)`` (``damping`` of length T m);
        ``band`` is :meth:`band` when the caller already has it (it is not modified)."""
        return BandedCholesky(self.band() if band is None else band, damping)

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
