"""Stance feet of the shape-adapted targets put back where the human's stand (Z-up metres, the
ground at z = 0).

Scaling every bone to the robot's proportions (:mod:`pipeline.retarget.shape`) moves each foot
by the sum of its chain's length changes: a rolled pelvis, widened to the robot's hips, lifts
one leg's foot off the floor while the human's is planted, and the targets then disagree with
the contact labels the grounding term holds the robot's soles to. On every frame where a foot
has a region in contact, :func:`stand_on_stance_feet` moves that foot vertically by the
difference of the human's and the target's lowest planted sole heights; the leg is re-bent to
reach it (hip fixed, thigh and shin lengths kept, the knee in its own bending direction) and the
foot and its sole points follow the ankle unrotated. The shift fades linearly to zero over
``blend_s`` before and after each stance (across a gap too short for both fades, it runs from
one stance's shift to the next's), so a foot lifting off carries it into the swing continuously, and frames
further from any stance are untouched. Within a stance the shift steps where the set of
planted regions changes (a heel strike under a planted toe), by the two regions' difference.
"""

from __future__ import annotations

import numpy as np

from pipeline.skeleton import FOOT_REGIONS
from pipeline.skeleton import JOINT_INDEX as J

#: Each leg's side (its SMPL joint names' prefix) and the indices of its foot regions.
_LEGS = tuple((side, [r for r, name in enumerate(FOOT_REGIONS) if name.startswith(f"{side}_")])
              for side in ("left", "right"))


def stance_shift(target_soles: np.ndarray, human_soles: np.ndarray, contacts: np.ndarray,
                 blend_frames: int) -> np.ndarray:
    """Vertical shift (T,) of one foot (m): on each frame with a region in contact, the human's
    lowest contact-region sole height minus the target's (``*_soles`` (T, R) per region,
    ``contacts`` (T, R) bool). Before and after a stance, its shift fades linearly to zero at
    ``blend_frames + 1`` frames from it; across a gap between two stances too short for both
    fades (stance frames at most ``2 (blend_frames + 1)`` apart), the shift runs linearly
    from the one stance's to the other's. So it is continuous from stance to stance."""
    if blend_frames < 0:
        raise ValueError(f"blend_frames must be >= 0, got {blend_frames}")
    stance = contacts.any(axis=1)
    frames = len(stance)
    if not stance.any():
        return np.zeros(frames)
    index = np.flatnonzero(stance)
    held = contacts[index]
    shift = np.zeros(frames)
    shift[index] = (np.where(held, human_soles[index], np.inf).min(axis=1)
                    - np.where(held, target_soles[index], np.inf).min(axis=1))
    t = np.arange(frames)
    after = np.searchsorted(index, t)  # position in ``index`` of the first stance frame >= t
    previous = index[np.maximum(after - 1, 0)]
    following = index[np.minimum(after, len(index) - 1)]

    def fade(stance_frame: np.ndarray) -> np.ndarray:
        return np.clip(1.0 - np.abs(stance_frame - t) / (blend_frames + 1), 0.0, 1.0)

    has_prev, has_next = after > 0, after < len(index)  # a stance before t, at or after t
    faded = (np.where(has_prev, fade(previous), 0.0) * shift[previous]
             + np.where(has_next, fade(following), 0.0) * shift[following])  # the fades never overlap here
    close = has_prev & has_next & (following - previous <= 2 * (blend_frames + 1))
    span = np.maximum(following - previous, 1)
    bridged = shift[previous] + (t - previous) / span * (shift[following] - shift[previous])
    return np.where(stance, shift, np.where(close, bridged, faded))


def rebend_leg(hip: np.ndarray, knee: np.ndarray, ankle: np.ndarray, new_ankle: np.ndarray,
               forward: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Knee and ankle (T, 3) of a leg re-bent towards ``new_ankle`` with the hip fixed and the
    thigh and shin lengths of ``hip, knee, ankle`` kept; the knee stays on the side of the
    hip-ankle line it was on (``forward`` (T, 3), the pelvis forward axis, where the leg was
    straight). An ankle beyond reach goes as far as the leg allows along its direction."""
    thigh = np.linalg.norm(knee - hip, axis=-1)
    shin = np.linalg.norm(ankle - knee, axis=-1)
    reach = new_ankle - hip
    dist = np.linalg.norm(reach, axis=-1)
    dist_ok = np.maximum(np.clip(dist, np.abs(thigh - shin), thigh + shin), 1e-9)
    u = reach / np.maximum(dist, 1e-9)[:, None]
    ankle_out = hip + u * dist_ok[:, None]
    def across(v: np.ndarray) -> np.ndarray:  # v's part perpendicular to the hip-ankle line
        return v - np.sum(v * u, -1, keepdims=True) * u

    # the knee's side of the line; for a straight leg the forward axis, and a world axis where
    # even that lies along the line
    world = np.where((np.abs(u[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    side = across(knee - hip)
    for fallback in (across(forward), across(world)):
        side = np.where((np.linalg.norm(side, axis=-1) > 1e-4)[:, None], side, fallback)
    side /= np.maximum(np.linalg.norm(side, axis=-1, keepdims=True), 1e-9)
    along = (thigh**2 - shin**2 + dist_ok**2) / (2.0 * dist_ok)
    up = np.sqrt(np.maximum(thigh**2 - along**2, 0.0))
    return hip + u * along[:, None] + side * up[:, None], ankle_out


def stand_on_stance_feet(joints: np.ndarray, foot_points: np.ndarray, human_foot_points: np.ndarray,
                         contacts: np.ndarray, forward: np.ndarray, fps: float,
                         blend_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Targets (joints (T, 22, 3), foot points (T, 4, K, 3)) whose feet stand at the human's
    sole heights (``human_foot_points``, same layout, ground at 0) on the frames ``contacts``
    (T, 4) marks, blended over ``blend_s`` seconds into the neighbouring frames (module
    docstring); ``forward`` (T, 3): the pelvis forward axis."""
    if blend_s < 0:
        raise ValueError(f"stance_blend_s must be >= 0 s, got {blend_s}")
    out_joints, out_feet = joints.copy(), foot_points.copy()
    blend = int(round(blend_s * fps))
    for side, regions in _LEGS:
        shift = stance_shift(foot_points[:, regions][..., 2].min(axis=-1),
                             human_foot_points[:, regions][..., 2].min(axis=-1), contacts[:, regions], blend)
        moved = np.abs(shift) > 0.0
        if not moved.any():
            continue
        hip, knee, ankle = (J[f"{side}_{name}"] for name in ("hip", "knee", "ankle"))
        new_ankle = joints[moved, ankle] + shift[moved, None] * np.array([0.0, 0.0, 1.0])
        knee_out, ankle_out = rebend_leg(joints[moved, hip], joints[moved, knee], joints[moved, ankle],
                                         new_ankle, forward[moved])
        delta = ankle_out - joints[moved, ankle]
        out_joints[moved, knee] = knee_out
        out_joints[moved, ankle] = ankle_out
        out_joints[moved, J[f"{side}_foot"]] += delta
        out_feet[np.ix_(moved, regions)] += delta[:, None, None, :]
    return out_joints, out_feet
