"""The Gauss-Newton system ``H = J^T J``, ``g = J^T r`` of PhySINK's terms, assembled into a
block-banded matrix (:class:`~pipeline.retarget.banded.BlockBanded`) with array code over all
frames at once.

The rows of every frame term are stacked and multiplied in one batched product per frame (a
measured alternative, products per kinematic chain on the nonzero columns only, was twice as
slow in numpy: the gathers cost more than the saved flops). Joint-rate hinges and the smoothness
stencil have constant, diagonal Jacobian patterns and are added to the band diagonals directly.
"""

from __future__ import annotations

import numpy as np

from pipeline.retarget.banded import BlockBanded
from pipeline.retarget.terms import (
    Blocks, FrameBlocks, JointRateBlocks, PairBlocks, StencilBlocks, TripleBlocks, VariableBlocks,
)


def _add_frames(blocks: list[FrameBlocks], system: BlockBanded, grad: np.ndarray) -> None:
    """Every frame term at once: the rows of all terms stacked, one batched product."""
    residual = np.concatenate([b.residual for b in blocks], axis=1)
    jacobian = np.concatenate([b.jacobian for b in blocks], axis=1)  # (T, R, m)
    jt = np.swapaxes(jacobian, 1, 2)
    system.blocks[0] += jt @ jacobian
    grad += (jt @ residual.astype(jacobian.dtype)[..., None])[..., 0]


def _pair_frame_rows(blocks: PairBlocks, frames: int, m: int) -> FrameBlocks:
    """A pair term's rows as each frame sees them: frame ``t`` has the rows of the pair (t,
    t+1) with their ``first`` Jacobian and those of the pair (t-1, t) with their ``second``,
    on all m variables (zero off ``columns``) and zero where the pair does not exist. Their
    products give the pair's diagonal blocks ``first^T first + second^T second`` and its
    gradient, so they join the frame terms' batched product; only the coupling block ``first^T
    second`` is left to :func:`_add_pair`. Not a term: its squares are not the pair's cost."""
    rows = blocks.residual.shape[1]
    residual = np.zeros((frames, 2 * rows))
    residual[:-1, :rows] = blocks.residual
    residual[1:, rows:] = blocks.residual
    jacobian = np.zeros((frames, 2 * rows, m), dtype=blocks.first.dtype)
    jacobian[:-1, :rows, blocks.columns] = blocks.first
    jacobian[1:, rows:, blocks.columns] = blocks.second
    return FrameBlocks(residual, jacobian)


def _add_variables(blocks: VariableBlocks, system: BlockBanded, grad: np.ndarray) -> None:
    count = len(range(system.m)[blocks.columns])
    system.add_diagonal(0, blocks.columns, np.full((system.frames, count), blocks.sqrt_weight**2))
    grad[:, blocks.columns] += blocks.sqrt_weight * blocks.residual


def _add_pair(blocks: PairBlocks, system: BlockBanded) -> None:
    """The coupling block ``H[t, t+1] += first^T second`` of a pair term (its diagonal blocks
    and gradient come from :func:`_pair_frame_rows`)."""
    system.add_block(1, blocks.columns, np.swapaxes(blocks.first, 1, 2) @ blocks.second)


def _add_joint_rate(blocks: JointRateBlocks, system: BlockBanded, grad: np.ndarray, first_joint: int) -> None:
    joints = slice(first_joint, first_joint + blocks.slope.shape[1])
    square = blocks.slope**2
    system.add_diagonal(0, joints, square)
    system.add_diagonal(0, joints, square, start=1)
    system.add_diagonal(1, joints, -square)
    grad[:-1, joints] -= blocks.slope * blocks.residual
    grad[1:, joints] += blocks.slope * blocks.residual


_STENCIL = (1.0, -2.0, 1.0)


def _add_stencil(blocks: StencilBlocks, system: BlockBanded, grad: np.ndarray) -> None:
    """The stencil's products, summed per block diagonal first: residual ``k`` of frame
    ``t - 1 + k`` meets residual ``l`` on block diagonal ``l - k`` at frame ``t - 1 + k``."""
    frames = system.frames
    weight = blocks.sqrt_weight**2
    variables = slice(0, len(weight))
    for d in range(3):
        coeff = np.zeros((frames - d, len(weight)))
        for k in range(3 - d):
            coeff[k:k + frames - 2] += _STENCIL[k] * _STENCIL[k + d] * weight
        system.add_diagonal(d, variables, coeff)
    for k in range(3):
        grad[k:frames - 2 + k] += _STENCIL[k] * blocks.residual * blocks.sqrt_weight


def _add_triple(blocks: TripleBlocks, system: BlockBanded, grad: np.ndarray) -> None:
    frames, c = system.frames, blocks.columns
    jac = blocks.jacobians
    r = blocks.residual[..., None]
    for a in range(3):
        ja_t = np.swapaxes(jac[a], 1, 2)
        grad[a:frames - 2 + a, c] += (ja_t @ r)[..., 0]
        for b in range(a, 3):
            system.add_block(b - a, c, ja_t @ jac[b], start=a)


def cost(blocks: list[Blocks]) -> float:
    """Sum of squared (weighted) residuals."""
    return float(sum(np.sum(b.residual**2) for b in blocks))


def assemble(blocks: list[Blocks], frames: int, m: int, first_joint: int,
             temporal: bool) -> tuple[float, BlockBanded, np.ndarray]:
    """Cost, banded ``H`` and gradient ``g`` (T m,) of the terms. Without ``temporal`` only the
    frame terms enter (block-diagonal ``H``: each frame on its own)."""
    system = BlockBanded(frames, m, 2 if temporal else 0)
    grad = np.zeros((frames, m))
    frame_blocks = [b for b in blocks if isinstance(b, FrameBlocks)]
    used = list(frame_blocks)
    if temporal:
        frame_blocks += [_pair_frame_rows(b, frames, m) for b in blocks if isinstance(b, PairBlocks)]
    if frame_blocks:
        _add_frames(frame_blocks, system, grad)
    for b in blocks:
        if isinstance(b, FrameBlocks) or not (temporal or isinstance(b, VariableBlocks)):
            continue
        if isinstance(b, VariableBlocks):
            _add_variables(b, system, grad)
        elif isinstance(b, PairBlocks):
            _add_pair(b, system)
        elif isinstance(b, JointRateBlocks):
            _add_joint_rate(b, system, grad, first_joint)
        elif isinstance(b, StencilBlocks):
            _add_stencil(b, system, grad)
        elif isinstance(b, TripleBlocks):
            _add_triple(b, system, grad)
        else:
            raise TypeError(f"unknown term blocks {type(b).__name__}")
        used.append(b)
    return cost(used), system, grad.reshape(-1)
