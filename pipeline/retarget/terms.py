"""The terms of PhySINK's objective (PHUMA 4.1.3), one small function each.

A term reads the current iterate (robot point positions and Jacobians, joint angles) and the
human targets, and returns its residuals already multiplied by the square root of its weight,
with their Jacobian blocks, in one of four shapes that the assembly
(:mod:`pipeline.retarget.normal_equations`) knows how to add to the banded Gauss-Newton system:

* :class:`FrameBlocks`: residuals of one frame each (T, R) with Jacobians (T, R, m);
* :class:`VariableBlocks`: residuals that are the variables ``columns`` of each frame themselves
  (less a target), times a constant: a diagonal Jacobian, stored as that constant;
* :class:`PairBlocks`: residuals of frames t and t+1 (T-1, R), a Jacobian block for each frame
  on the variables ``columns`` (a slice: the rest are zero);
* :class:`JointRateBlocks`: joint-wise residuals of ``q[t+1] - q[t]`` (T-1, n), whose Jacobian is
  ``-slope`` on ``q[t]`` and ``+slope`` on ``q[t+1]`` (diagonal, stored as the slopes);
* :class:`StencilBlocks`: second differences of variables with constant weights;
* :class:`TripleBlocks`: residuals of frames t, t+1 and t+2 (T-2, R), a Jacobian block for each
  on the variables ``columns``.

Variables of a frame (m = 6 + the number of free joints, see
:mod:`pipeline.retarget.physink`): root translation (world, m), root rotation increment (root
frame, rad), the free joints' angles (rad).

Non-smooth terms keep the least-squares form: L1 and plain norms by iteratively reweighted
least squares (the weights :func:`irls_weights` come from the iterate and are held fixed while
a step is tried), hinges by active sets that switch on a margin before their threshold, so that
a Gauss-Newton step sees the hinge coming instead of jumping into it.

=======================  ==================================================  =================
term                     residual                                            frames
=======================  ==================================================  =================
keypoint                 robot point - human keypoint, L1 (IRLS)             t
posture                  free joint angle - default pose (rad): steadies the  t
                         joints the keypoints hardly see (a shoulder yaw)
bone_vector              robot bone - human bone (m)                         t
bone_direction           unit(robot bone) - unit(human bone)                 t
ground                   sole point height on the human's contact frames    t
penetration              sole point height below 0, every frame (hinge)      t
skate                    sole point horizontal displacement while in
                         contact at t and t+1, a plain norm (IRLS)           t, t+1
joint_speed              joint speed beyond the limit (hinge, rad/s)         t, t+1
smoothness               second differences of p and q                        t-1, t, t+1
smooth_rotation          second differences of log(R_t^T R_t+1) (exact        t-1, t, t+1
                         Jacobians through the SO(3) right Jacobian)
=======================  ==================================================  =================
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np

from pipeline.rotations import matrix_to_rotvec, vector_norm

if TYPE_CHECKING:
    from pipeline.retarget.physink import Iterate, Problem


@dataclass(frozen=True)
class FrameBlocks:
    residual: np.ndarray  # (T, R)
    jacobian: np.ndarray | None  # (T, R, m)


@dataclass(frozen=True)
class VariableBlocks:
    residual: np.ndarray  # (T, c): sqrt_weight * (x[t, columns] - target)
    columns: slice
    sqrt_weight: float


@dataclass(frozen=True)
class PairBlocks:
    residual: np.ndarray  # (T-1, R)
    first: np.ndarray | None  # (T-1, R, c): derivative with respect to frame t's variables ``columns``
    second: np.ndarray | None  # (T-1, R, c): ... frame t+1's
    columns: slice


@dataclass(frozen=True)
class JointRateBlocks:
    residual: np.ndarray  # (T-1, n)
    slope: np.ndarray  # (T-1, n): d residual / d q[t+1] (and minus that for q[t])


@dataclass(frozen=True)
class TripleBlocks:
    residual: np.ndarray  # (T-2, R)
    jacobians: tuple[np.ndarray, np.ndarray, np.ndarray] | None  # (T-2, R, c) for frames t, t+1, t+2
    columns: slice  # the variables of a frame the Jacobians are on


@dataclass(frozen=True)
class StencilBlocks:
    residual: np.ndarray  # (T-2, m): weighted x[t-1] - 2 x[t] + x[t+1]
    sqrt_weight: np.ndarray  # (m,)


Blocks = FrameBlocks | VariableBlocks | PairBlocks | JointRateBlocks | StencilBlocks | TripleBlocks


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    norm = np.maximum(vector_norm(v, keepdims=True), 1e-9)
    return v / norm, norm


def _rows(values: np.ndarray) -> np.ndarray:
    """(T, K, 3) -> (T, 3K), point by point."""
    return values.reshape(values.shape[0], -1)


def _scaled(jac: np.ndarray, scale: np.ndarray | float) -> np.ndarray:
    """``jac * scale[..., None]`` in the Jacobians' precision (float32, see ``Iterate``)."""
    return jac * np.asarray(scale, dtype=jac.dtype)[..., None]


def _jac_rows(jac: np.ndarray | None) -> np.ndarray | None:
    """(T, K, 3, m) -> (T, 3K, m)."""
    return None if jac is None else jac.reshape(jac.shape[0], -1, jac.shape[-1])


def irls_weights(problem: Problem, it: Iterate) -> dict[str, np.ndarray]:
    """IRLS weights at the iterate: ``eps / sqrt(r^2 + eps^2)`` per keypoint coordinate (L1) and
    ``eps / (|slide| + eps)`` per sole point and frame pair (plain norm)."""
    settings = problem.settings
    kp = it.points[:, problem.robot.keypoint_points] - problem.targets.keypoints
    feet = it.points[:, problem.robot.foot_points, :2]
    slide = vector_norm(feet[1:] - feet[:-1])
    return {"keypoint": settings.irls_epsilon_m / np.sqrt(kp**2 + settings.irls_epsilon_m**2),
            "skate": settings.skate_epsilon_m / (slide + settings.skate_epsilon_m)}


def keypoint(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Global match: every matched robot point onto its human keypoint, L1 by IRLS."""
    weight = problem.weights.keypoint
    if not weight:
        return None
    kp = problem.robot.keypoint_points
    sw = np.sqrt(weight * irls["keypoint"])  # (T, K, 3)
    jac = None if it.jacobians is None else _scaled(it.jacobians[:, kp], sw)
    return FrameBlocks(_rows((it.points[:, kp] - problem.targets.keypoints) * sw), _jac_rows(jac))


def posture(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Beyond the paper: a weak pull of every free joint to the default pose. Joints the
    keypoints and bones hardly see (a shoulder yaw with the elbow nearly straight) are
    otherwise nearly free in each frame, jump between frames, and cost the speed limits and
    smoothness many iterations; the joints that move no point at all (a forearm's twist on
    these robots) are held at the default pose (:func:`pipeline.retarget.physink.solve`)."""
    weight = problem.weights.posture
    if not weight:
        return None
    sw = float(np.sqrt(weight))
    return VariableBlocks(problem.free(it.x.joints - problem.default_pose) * sw, slice(6, problem.vars_per_frame), sw)


def bone_vector(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Local match: every robot bone vector onto its (shape-adapted) human bone (m)."""
    weight = problem.weights.bone_vector
    if not weight:
        return None
    bone, dbone = it.bones
    sw = np.sqrt(weight)
    return FrameBlocks(_rows((bone - problem.targets.bones) * sw),
                       _jac_rows(None if dbone is None else dbone * np.float32(sw)))


def bone_direction(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Local match: every robot bone direction onto the human's (unit vectors)."""
    weight = problem.weights.bone_direction
    if not weight:
        return None
    bone, dbone = it.bones
    u, norm = _unit(bone)
    sw = np.sqrt(weight)
    du = None
    if dbone is not None:  # d unit(b) = (I - u u^T) db / |b| = (db - u (u . db)) / |b|
        unit = u.astype(dbone.dtype)
        along = np.einsum("tbk,tbkc->tbc", unit, dbone)  # u . db per column (T, B, c)
        du = dbone - unit[..., :, None] * along[..., None, :]
        du *= (sw / norm).astype(dbone.dtype)[..., None]
    return FrameBlocks(_rows((u - problem.targets.bone_units) * sw), _jac_rows(du))


def _sole_heights(problem: Problem, it: Iterate) -> tuple[np.ndarray, np.ndarray | None]:
    feet = problem.robot.foot_points
    z = it.points[:, feet, 2]
    return z, None if it.jacobians is None else it.jacobians[:, feet, 2]


def ground(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Grounding: the height of each sole point on the frames where the human's region is on
    the floor: planted (the contact labels) or touching (its target sole within
    ``settings.ground_touch_m``; :class:`~pipeline.retarget.physink.Problem`)."""
    weight = problem.weights.ground
    if not weight:
        return None
    z, dz = _sole_heights(problem, it)
    sw = np.sqrt(weight * problem.ground_weights)  # (T, 4)
    return FrameBlocks(z * sw, None if dz is None else _scaled(dz, sw))


def penetration(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Non-penetration (beyond the paper): every sole point's depth below the ground, on every
    frame; curvature from ``hinge_margin_m`` above the ground on."""
    weight = problem.weights.penetration
    if not weight:
        return None
    z, dz = _sole_heights(problem, it)
    active = z < problem.settings.hinge_margin_m
    sw = np.sqrt(weight) * active
    return FrameBlocks(np.minimum(z, 0.0) * sw, None if dz is None else _scaled(dz, sw))


def skate(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Anti-skating: the horizontal displacement of each sole point between consecutive frames
    that are both contact frames, a plain norm by IRLS."""
    weight = problem.weights.skate
    if not weight:
        return None
    feet = problem.robot.foot_points
    xy = it.points[:, feet, :2]
    sw = np.sqrt(weight * problem.skate_pairs * irls["skate"])[..., None]  # (T-1, 4, 1)
    first = second = None
    columns = problem.foot_columns
    if it.jacobians is not None:
        dxy = it.jacobians[:, feet, :2, columns]  # (T, 4, 2, c)
        first = _jac_rows(_scaled(-dxy[:-1], sw))
        second = _jac_rows(_scaled(dxy[1:], sw))
    return PairBlocks(_rows((xy[1:] - xy[:-1]) * sw), first, second, columns)


def joint_speed(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Joint velocity feasibility: the joint speed beyond the limit (rad/s), a hinge with
    curvature from ``1 - hinge_margin`` of the limit on."""
    weight = problem.weights.feasibility_velocity
    if not weight:
        return None
    joints = problem.free(it.x.joints)
    dq = joints[1:] - joints[:-1]
    limit = problem.free(problem.velocity_limit_per_frame)
    excess = dq - np.clip(dq, -limit, limit)
    active = np.abs(dq) > (1.0 - problem.settings.hinge_margin) * limit
    sw = np.sqrt(weight) / problem.dt  # residual in rad/s
    return JointRateBlocks(excess * sw, active * sw)


def smoothness(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Second differences (accelerations) of the root position and the joint angles, in least
    squares (the paper's L1 of third differences would widen the band)."""
    weights = problem.weights
    if problem.frames < 3 or not (weights.smooth_root or weights.smooth_joint):
        return None
    root, joints = it.x.root_pos, problem.free(it.x.joints)
    acc = np.concatenate([root[2:] - 2 * root[1:-1] + root[:-2], np.zeros((problem.frames - 2, 3)),
                          joints[2:] - 2 * joints[1:-1] + joints[:-2]], axis=1)
    sqrt_weight = np.sqrt(np.concatenate([np.full(3, weights.smooth_root), np.zeros(3),
                                          np.full(problem.num_free_joints, weights.smooth_joint)]))
    return StencilBlocks(acc * sqrt_weight, sqrt_weight)


def right_jacobian_inverse(omega: np.ndarray) -> np.ndarray:
    """The inverse right Jacobian of SO(3) at rotation vectors (..., 3): ``log(exp(w) exp(d))
    = w + Jr^-1(w) d`` to first order in ``d``."""
    theta = vector_norm(omega)[..., None, None]
    k = np.zeros(omega.shape + (3,))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -omega[..., 2], omega[..., 1], -omega[..., 0]
    k[..., 1, 0], k[..., 2, 0], k[..., 2, 1] = omega[..., 2], -omega[..., 1], omega[..., 0]
    small = theta < 1e-4
    safe = np.where(small, 1.0, theta)
    coeff = np.where(small, 1.0 / 12.0, 1.0 / safe**2 - (1.0 + np.cos(safe)) / (2.0 * safe * np.sin(safe)))
    return np.eye(3) + 0.5 * k + coeff * (k @ k)


def smooth_rotation(problem: Problem, it: Iterate, irls: dict[str, np.ndarray]) -> Blocks | None:
    """Second differences of the root's turn between frames, ``w_t = log(R_t^T R_t+1)``:
    ``w_t+1 - w_t`` on frames t, t+1, t+2, with the exact first-order Jacobians
    (``d w_t / d delta_t+1 = Jr^-1(w_t)``, ``d w_t / d delta_t = -Jr^-1(w_t) exp(w_t)^T``)."""
    weight = problem.weights.smooth_rotation
    if problem.frames < 3 or not weight:
        return None
    rel = np.swapaxes(it.x.root_rot[:-1], -1, -2) @ it.x.root_rot[1:]  # (T-1, 3, 3)
    omega = matrix_to_rotvec(rel)
    sw = np.sqrt(weight)
    residual = (omega[1:] - omega[:-1]) * sw
    if it.jacobians is None:
        return TripleBlocks(residual, None, slice(3, 6))
    inv = right_jacobian_inverse(omega)  # (T-1, 3, 3)
    before = -inv @ np.swapaxes(rel, -1, -2)  # d w_k / d delta_k
    after = inv  # d w_k / d delta_k+1
    blocks = (-before[:-1] * sw, (before[1:] - after[:-1]) * sw, after[1:] * sw)  # acc_k = w_k+1 - w_k
    return TripleBlocks(residual, blocks, slice(3, 6))


Term = Callable[["Problem", "Iterate", dict], Blocks | None]

#: The objective, term by term: a new term is one function here and one weight in
#: :class:`~pipeline.retarget.physink.Weights`.
TERMS: dict[str, Term] = {
    "keypoint": keypoint, "posture": posture, "bone_vector": bone_vector, "bone_direction": bone_direction, "ground": ground,
    "penetration": penetration, "skate": skate, "joint_speed": joint_speed, "smoothness": smoothness,
    "smooth_rotation": smooth_rotation,
}
