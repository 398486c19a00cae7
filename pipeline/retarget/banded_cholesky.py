"""The Cholesky factorisation of a damped band matrix, and its solves with some variables
fixed at given values (the active set of a bounded Levenberg-Marquardt step) on the same
factor: :class:`BandedCholesky`. Band storage is LAPACK's lower one
(:meth:`pipeline.retarget.banded.BlockBanded.band`)."""

from __future__ import annotations

import numpy as np
from scipy.linalg.blas import dsbmv, dtbsv
from scipy.linalg.lapack import dpbtrf, dpbtrs

#: The most fixed variables :meth:`BandedCholesky.fix` solves for on the factor it has, one
#: triangular solve of the trailing band each; more are eliminated and the matrix factorised
#: anew (which costs more than a factorisation alone: two products with the band besides), as
#: much as about 35 such solves on PhySINK's bands: ``python -m pipeline.bench banded`` times
#: both.
FIX_ON_FACTOR = 32


class BandedCholesky:
    """``A = H + diag(damping)`` for ``H`` in LAPACK's lower band storage (``band``, not
    modified), factorised as ``A = L L^T`` (``dpbtrf``): solves with ``A``, and with some
    variables fixed at given values (:meth:`fix`), mostly without factorising again. Raises
    ``numpy.linalg.LinAlgError`` when ``A`` is not positive definite."""

    def __init__(self, band: np.ndarray, damping: np.ndarray) -> None:
        self.band, self.damping = band, damping
        self.half_bandwidth = band.shape[0] - 1
        ab = band.copy(order="F")
        ab[0] += damping
        self.factor, info = dpbtrf(ab, lower=1, overwrite_ab=1)
        if info < 0:
            raise ValueError(f"dpbtrf: argument {-info} is illegal (a band of shape {ab.shape}?)")
        if info > 0:
            raise np.linalg.LinAlgError(f"the banded system is not positive definite (leading minor {info})")

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``A^{-1} rhs``."""
        x, info = dpbtrs(self.factor, rhs, lower=1)
        if info:
            raise ValueError(f"dpbtrs: argument {-info} is illegal (a right-hand side of {rhs.shape}?)")
        return x

    def multiply(self, vector: np.ndarray) -> np.ndarray:
        """``A vector``."""
        return dsbmv(self.half_bandwidth, 1.0, self.band, vector, lower=1) + self.damping * vector

    def fix(self, rhs: np.ndarray, step: np.ndarray, fixed: np.ndarray,
            values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The minimiser ``s`` of ``s.A s / 2 - rhs.s`` with ``s[fixed] = values[fixed]``
        (``fixed`` a mask like ``rhs``), given ``step = A^{-1} rhs``, and the multipliers ``mu``
        (zero off ``fixed``) with ``A s = rhs + mu``. With ``E`` the fixed variables' unit
        columns, ``s = step + A^{-1} E mu`` and ``E^T A^{-1} E mu = values - step`` on them;
        ``E^T A^{-1} E = Y^T Y`` with ``Y = L^{-1} E``, whose column for variable ``i`` is zero
        above row ``i``: one triangular solve of the trailing band per fixed variable and one
        back substitution. Beyond :data:`FIX_ON_FACTOR` fixed variables they are eliminated
        instead (their rows and columns the identity's, their values moved to the right-hand
        side) and the matrix is factorised anew."""
        if np.count_nonzero(fixed) > FIX_ON_FACTOR:
            return self.eliminate(rhs, fixed, values)
        return self.fix_on_factor(step, fixed, values)

    def fix_on_factor(self, step: np.ndarray, fixed: np.ndarray,
                      values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`fix` on this factor, whatever the number of fixed variables."""
        index = np.flatnonzero(fixed)
        n, u = len(step), self.half_bandwidth
        columns = np.zeros((n, len(index)), order="F")  # Y, each column solved in place
        for k, i in enumerate(index):
            columns[i, k] = 1.0
            columns[i:, k] = dtbsv(u, self.factor[:, i:], columns[i:, k], lower=1, overwrite_x=1)
        mu = np.linalg.solve(columns.T @ columns, values[index] - step[index])
        out = step + dtbsv(u, self.factor, columns @ mu, lower=1, trans=1)
        out[index] = values[index]
        multipliers = np.zeros(n)
        multipliers[index] = mu
        return out, multipliers

    def eliminate(self, rhs: np.ndarray, fixed: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`fix` by elimination and a new factorisation, whatever the number of fixed
        variables."""
        index = np.flatnonzero(fixed)
        u = self.half_bandwidth
        at_values = np.where(fixed, values, 0.0)
        moved = np.where(fixed, values, rhs - self.multiply(at_values))
        band = self.band.copy(order="F")
        band[:, index] = 0.0  # column i: entries A[i + r, i]
        rows = np.arange(1, u + 1)
        j = index[:, None] - rows  # row i: entries A[i, j] at band[i - j, j]
        inside = j >= 0
        band[np.broadcast_to(rows, j.shape)[inside], j[inside]] = 0.0
        out = BandedCholesky(band, np.where(fixed, 1.0, self.damping)).solve(moved)
        out[index] = values[index]
        return out, np.where(fixed, self.multiply(out) - rhs, 0.0)
