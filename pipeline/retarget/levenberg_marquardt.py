"""Levenberg-Marquardt on a block-banded least-squares problem, with a trust region on every
variable and an active set for box bounds.

The loop knows nothing of robots: a :class:`LeastSquares` problem linearises at an iterate
(cost, banded Gauss-Newton matrix, gradient, and the reweighting it holds fixed while steps are
tried), evaluates the cost of a candidate, applies a step (projected onto its bounds) and says
how far each variable may move before it meets its bound; the loop derives from that the
variables a bound holds (:func:`held_at_bounds`, the active set).
With ``pin_bounds``, a step that would carry variables past their bounds is moved to the
damped model's minimiser with them fixed at the bounds (:func:`bounded_solve`, on the same
factorisation), so the other variables make up for them and the model's predicted decrease
is that of the step taken (unless that carries another variable past its bound: that one is
clipped); without, the problem's projection clips the step behind the model's back. Two kinds of
iterations: :func:`frame_wise` ones on the terms of single frames (cheap, block-diagonal, every
frame on its own) bring each frame near its own optimum; :func:`banded` ones on the whole
problem settle the trajectory. The caller composes them (and times them:
:class:`SolveInfo`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol

import numpy as np

from pipeline.retarget.banded import BlockBanded


@dataclass(frozen=True)
class Linearization:
    """A problem linearised at an iterate: its cost, banded Gauss-Newton matrix and gradient,
    the reweighting held fixed while steps are tried, and the cost of the frame terms frame by
    frame (T,), as :meth:`LeastSquares.frame_costs` gives it at that iterate."""

    cost: float
    system: BlockBanded
    grad: np.ndarray
    reweighting: Any
    frame_costs: np.ndarray


class LeastSquares(Protocol):
    """A least-squares problem over frames whose coupled part is block-banded and whose frame
    part separates frame by frame."""

    frames: int
    vars_per_frame: int

    def linearize(self, x: Any, temporal: bool) -> Linearization: ...

    def cost(self, x: Any, reweighting: Any, temporal: bool) -> float: ...

    def frame_costs(self, x: Any, reweighting: Any) -> np.ndarray: ...

    def apply(self, x: Any, step: np.ndarray) -> Any: ...

    def select(self, x: Any, candidate: Any, frames: np.ndarray) -> Any: ...

    def step_bounds(self, x: Any) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class LmSettings:
    """Damping ``lambda * diag(H)`` starts at ``damping`` and grows tenfold when a step is
    rejected, at most ``max_retries`` times. In banded iterations a rejected step is first
    halved up to ``backtracks`` times (no new solve), and an accepted step changes the damping
    by :func:`damping_factor` of its gain ratio (doubled first if the step was halved);
    frame-wise iterations neither halve nor use the ratio (accepted: a third, rejected: tenfold).
    No variable moves more than ``max_step`` per step; a phase stops when the relative cost
    decrease of an accepted step falls under ``tolerance``, and banded iterations also when the
    next one's is predicted to (:func:`next_decrease_is_small`, with ``predict_ratio``; ``None``:
    never predicted). ``pin_bounds``: a step that crosses bounds is moved to the model's
    minimiser with those variables fixed there (:func:`bounded_solve`)."""

    damping: float = 1e-3
    max_retries: int = 8
    backtracks: int = 1
    max_step: float = 1.0
    tolerance: float = 3e-3
    predict_ratio: float | None = 0.97
    pin_bounds: bool = False


@dataclass
class SolveInfo:
    iterations: int = 0
    rejected: int = 0  # candidates whose cost did not decrease (halved steps included)
    seconds: float = 0.0
    history: list[float] = field(default_factory=list)


#: The damping that pins a variable: its step is then the right-hand side over this, to about
#: ``H / PIN`` (1e-6 of a step or less at the Gauss-Newton matrices' scale, about 1e6).
PIN = 1e12

#: How near a bound a variable counts as on it, for the active set (the variables' units: m, rad).
AT_BOUND = 1e-12

#: How far a solved step may pass a bound before the variable is fixed there (the variables' units:
#: m, rad; the problem's ``apply`` clips what is left).
BOUND_SLACK = 1e-9


def on_bounds(bounds: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Masks of the variables on their lower and on their upper bound: room ``bounds`` = ``(low,
    high)`` within :data:`AT_BOUND`."""
    low, high = bounds
    return low >= -AT_BOUND, high <= AT_BOUND


def held_at_bounds(bounds: tuple[np.ndarray, np.ndarray], grad: np.ndarray) -> np.ndarray:
    """The active set, a mask like ``grad``: the variables on a bound (:func:`on_bounds`) whose
    gradient points out of the box, so that a descent step would leave it; they are pinned for
    the step (damping :data:`PIN`)."""
    on_low, on_high = on_bounds(bounds)
    return (on_low & (grad > 0)) | (on_high & (grad < 0))


class Factorization(Protocol):
    """A damped Gauss-Newton matrix ``A`` factorised once: solves with it, and the solve with
    some variables fixed at given values
    (:meth:`~pipeline.retarget.banded_cholesky.BandedCholesky.fix`)."""

    def solve(self, rhs: np.ndarray) -> np.ndarray: ...

    def fix(self, rhs: np.ndarray, step: np.ndarray, fixed: np.ndarray,
            values: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


class FrameSystems:
    """Damped diagonal blocks ``A_t`` (T, m, m), each frame's system on its own (the
    frame-wise iterations' :class:`Factorization`; vectors are (T, m))."""

    def __init__(self, matrices: np.ndarray) -> None:
        self.matrices = matrices

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return np.linalg.solve(self.matrices, rhs[..., None])[..., 0]

    def multiply(self, vectors: np.ndarray) -> np.ndarray:
        return (self.matrices @ vectors[..., None])[..., 0]

    def fix(self, rhs: np.ndarray, step: np.ndarray, fixed: np.ndarray,
            values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`~pipeline.retarget.banded_cholesky.BandedCholesky.fix`, frame by frame, by
        elimination: the fixed variables' rows and columns the identity's, their values moved
        to the right-hand side. Only the frames with a fixed variable are solved again; the
        others keep ``step``, their solve."""
        frames = np.flatnonzero(fixed.any(axis=1))
        out, multipliers = step.copy(), np.zeros_like(step)
        if not len(frames):
            return out, multipliers
        system = FrameSystems(self.matrices[frames])
        frame_rhs, frame_fixed, frame_values = rhs[frames], fixed[frames], values[frames]
        at_values = np.where(frame_fixed, frame_values, 0.0)
        reduced = np.where(frame_fixed[:, :, None] | frame_fixed[:, None, :], np.eye(rhs.shape[-1]), system.matrices)
        moved = np.where(frame_fixed, frame_values, frame_rhs - system.multiply(at_values))
        solved = np.where(frame_fixed, frame_values, np.linalg.solve(reduced, moved[..., None])[..., 0])
        out[frames] = solved
        multipliers[frames] = np.where(frame_fixed, system.multiply(solved) - frame_rhs, 0.0)
        return out, multipliers


def bounded_solve(system: Factorization, rhs: np.ndarray, pinned: np.ndarray,
                  bounds: tuple[np.ndarray, np.ndarray] | None) -> tuple[np.ndarray, np.ndarray]:
    """The step ``s = A^{-1} rhs`` of ``system`` kept within ``bounds`` = ``(low, high)``,
    ``low <= s <= high`` (``None``: unbounded): where it leaves them (by more than
    :data:`BOUND_SLACK`; the ``pinned`` variables, held by the damping, are left as they are),
    those variables are fixed at the bound they crossed and the rest moved to the minimiser of
    the damped model given them (:meth:`Factorization.fix`, with the same factorisation; no
    second round: a free variable that this carries past its bound is left to the caller's
    projection). Returns the step and the multipliers ``mu`` of the fixed variables (zero
    elsewhere): ``A s = rhs + mu``, so the step's ``s.H s`` is ``s.(rhs + mu) - s.D s``."""
    step = system.solve(rhs)
    if bounds is None:
        return step, np.zeros_like(step)
    low, high = bounds
    outside = ((step < low - BOUND_SLACK) | (step > high + BOUND_SLACK)) & ~pinned
    if not outside.any():
        return step, np.zeros_like(step)
    return system.fix(rhs, step, outside, np.clip(step, low, high))


class Step(NamedTuple):
    """An accepted step's outcome (``candidate`` ``None`` when no damping gave a decrease): the
    cost before and after it, the damping to go on from, its gain ratio (the actual decrease
    over the one the Gauss-Newton model predicts) and the variables it leaves held (``held``,
    see :func:`_step`; ``None`` without ``pin_bounds``)."""

    candidate: Any
    cost: float
    new_cost: float
    damping: float
    ratio: float
    held: np.ndarray | None = None


def _step(problem: LeastSquares, x: Any, lam: float, settings: LmSettings, temporal: bool, info: SolveInfo,
          held: np.ndarray | None = None) -> Step:
    """One accepted step from ``x``. A rejected step is first halved (the same direction, no
    new solve: a step is mostly rejected for the curvature the linear model misses, which
    halving quarters) ``settings.backtracks`` times, then the damping grows tenfold and the
    step is solved anew. The step holds the variables on a bound whose gradient points out
    (:func:`held_at_bounds`) and, with ``pin_bounds``, those of ``held`` that are still on a
    bound. ``held`` is what the previous step returned: the variables it left on a bound
    where the gradient of its own model at the step (``g + H s``, the undamped model's: its
    sign is that of the bound's Lagrange multiplier there) points out of the box. The gradient
    at the new iterate often points back in for those (the curvature the model missed turned
    it), which frees them, and the solve then carries them out again, to be fixed after it:
    held from the start, they cost no fixing."""
    lin = problem.linearize(x, temporal)
    cost, system, grad, reweighting = lin.cost, lin.system, lin.grad, lin.reweighting
    room = problem.step_bounds(x)
    pinned = held_at_bounds(room, grad)  # by the damping PIN
    if held is not None:
        on_low, on_high = on_bounds(room)
        pinned |= held & (on_low | on_high)
    bounds = room if settings.pin_bounds else None
    diag = system.diagonal()
    band = system.band()
    descent = np.where(pinned, 0.0, -grad)
    for _ in range(settings.max_retries):
        damping = np.where(pinned, PIN, lam * (diag + 1e-6))
        factor = system.factor(damping, band)
        step, multipliers = bounded_solve(factor, descent, pinned, bounds)
        product = descent + multipliers  # A s = (H + diag(damping)) s, as the solve gives it
        largest = np.abs(step).max()
        if largest > settings.max_step:  # trust region on every variable (m, rad)
            shrink = settings.max_step / largest
            step *= shrink
            product *= shrink
        # cost(x + a s) ~ cost + 2 a g.s + a^2 s.H s (cost = |r|^2, g = J^T r, H = J^T J), and
        # s.H s = s.A s - s.D s without a product with H
        curvature = step @ product - step @ (damping * step)
        slope = 2.0 * grad @ step
        for scale in [0.5**k for k in range(settings.backtracks + 1)]:
            candidate = problem.apply(x, scale * step)
            new_cost = problem.cost(candidate, reweighting, temporal)
            if new_cost < cost:
                predicted = -(scale * slope + scale**2 * curvature)
                # a step the model overshot doubles the damping (Nielsen's factor for a
                # rejection) even when a shorter one along it is accepted; the accepted step's
                # own gain-ratio factor applies on top (banded)
                damping_next = lam if scale == 1.0 else 2.0 * lam
                ratio = (cost - new_cost) / predicted if predicted > 0.0 else 1.0
                held_next = None
                if bounds is not None:  # g + H s, with H s = A s - D s
                    taken = scale * step
                    held_next = held_at_bounds((room[0] - taken, room[1] - taken),
                                               grad + scale * product - damping * taken)
                return Step(candidate, cost, new_cost, damping_next, ratio, held_next)
            info.rejected += 1
        lam *= 10.0
    return Step(None, cost, cost, lam, 0.0)


def damping_factor(ratio: float) -> float:
    """Nielsen's update of the damping after an accepted step of gain ratio ``ratio``: a third
    when the model predicted the decrease well (ratio near 1), more when it did not (up to
    double at ratio 0), so that a poorly predicted step is not followed by a bolder one."""
    return max(1.0 / 3.0, 1.0 - (2.0 * min(ratio, 1.0) - 1.0) ** 3)


def next_decrease_is_small(previous: float | None, decrease: float, ratio: float, settings: LmSettings) -> bool:
    """Whether the next accepted step's relative cost decrease is predicted to fall under
    ``settings.tolerance``, from the relative decreases of the last two accepted steps
    (``previous``, then ``decrease``) and the last one's gain ratio: Gauss-Newton on a problem
    whose residuals do not vanish converges linearly, at the rate ``decrease / previous``, so
    the next decrease is about ``decrease**2 / previous``. The prediction is trusted only where
    the last step's gain ratio is within ``1 - settings.predict_ratio`` of 1, i.e. where the
    model described the cost it stepped on (where it did not, a term it linearises poorly, such
    as the anti-skating norm, is still settling and the iterations go on). ``previous`` is
    ``None`` when there is nothing to predict from (:func:`banded` passes ``None`` for a first
    step and after a halved or re-damped one, and predicts nothing from such a step either)."""
    if settings.predict_ratio is None or previous is None or abs(ratio - 1.0) > 1.0 - settings.predict_ratio:
        return False
    return decrease * decrease < settings.tolerance * previous


def frame_wise(problem: LeastSquares, x: Any, iterations: int, settings: LmSettings, info: SolveInfo) -> Any:
    """Levenberg-Marquardt on the frame terms alone, which separate frame by frame: every frame
    has its own damping and its own accept/reject decision, all frames are solved at once
    (batched Cholesky of the diagonal blocks), and a frame stops when its accepted step gains
    less than the tolerance or its damping has grown past any use."""
    frames, m = problem.frames, problem.vars_per_frame
    lam = np.full(frames, settings.damping)
    active = np.ones(frames, dtype=bool)
    for _ in range(iterations):
        lin = problem.linearize(x, False)
        cost, grad, reweighting, costs = lin.cost, lin.grad, lin.reweighting, lin.frame_costs
        low, high = problem.step_bounds(x)
        pinned = held_at_bounds((low, high), grad).reshape(frames, m)  # by the damping PIN
        bounds = None
        if settings.pin_bounds:  # a stopped frame's step is dropped: nothing to pin there
            bounds = (np.where(active[:, None], low.reshape(frames, m), -np.inf),
                      np.where(active[:, None], high.reshape(frames, m), np.inf))
        blocks = lin.system.blocks[0]
        diag = np.diagonal(blocks, axis1=1, axis2=2)
        damping = np.where(pinned, PIN, lam[:, None] * (diag + 1e-6))
        system = FrameSystems(blocks + damping[:, :, None] * np.eye(m))
        step, _ = bounded_solve(system, np.where(pinned, 0.0, -grad.reshape(frames, m)), pinned, bounds)
        largest = np.abs(step).max(axis=1, keepdims=True)
        step *= np.minimum(1.0, settings.max_step / np.maximum(largest, 1e-300))
        step[~active] = 0.0
        candidate = problem.apply(x, step.reshape(-1))
        new_costs = problem.frame_costs(candidate, reweighting)
        better = active & (new_costs < costs)
        x = problem.select(x, candidate, better)
        info.iterations += 1
        info.rejected += int((active & ~better).sum())
        info.history.append(cost)
        lam = np.where(better, np.maximum(lam / 3.0, 1e-7), lam * 10.0)
        gained = np.where(better, costs - new_costs, 0.0)
        active &= ~(better & (gained < settings.tolerance * costs)) & (lam < settings.damping * 10.0**settings.max_retries)
        if not active.any():
            break
    return x


def banded(problem: LeastSquares, x: Any, iterations: int, settings: LmSettings, info: SolveInfo) -> Any:
    """Up to ``iterations`` Levenberg-Marquardt iterations on the whole banded problem (one
    damping, one accept/reject decision for the trajectory), stopping when an accepted step
    gains less than the tolerance, the next one is predicted to (:func:`next_decrease_is_small`)
    or no damping gives a decrease. The prediction is made only from two consecutive steps
    accepted whole at their first try: a halved or re-damped step's decrease says how short it
    was, not how fast the iterations converge."""
    lam = settings.damping
    previous = None  # the relative cost decrease of the last step accepted whole at the first try
    held = None  # the variables the last step left held (with pin_bounds)
    for _ in range(iterations):
        rejected = info.rejected
        candidate, cost, new_cost, lam, ratio, held = _step(problem, x, lam, settings, True, info, held)
        info.iterations += 1
        info.history.append(cost)
        if candidate is None:
            break
        x = candidate
        lam = max(lam * damping_factor(ratio), 1e-7)
        decrease = (cost - new_cost) / cost
        whole = info.rejected == rejected  # accepted whole at the first try
        if decrease < settings.tolerance or (whole and next_decrease_is_small(previous, decrease, ratio, settings)):
            break
        previous = decrease if whole else None
    return x
