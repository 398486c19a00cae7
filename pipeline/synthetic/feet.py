"""Foot trajectories with exact ground contact, for the synthetic generator.

A foot alternates *stances* (planted) and *swings*. A stance has three parts: a heel rocker
(touch-down pitched toe-up, rolling about the back edge of the heel), a flat part, and a toe
rocker (heel rising, rolling about the toe tip). Pivots are on the ground, so a planted foot never
slides. True contact: the heel region touches during the heel rocker and flat part, the toe
region during the flat part and toe rocker. Swings interpolate the ankle between the lift-off
and touch-down poses (smoothstep) and add a lift (and optionally a forward bump, for kicks).

All in the Z-up frame with the ground at z = 0; the foot shape matches the sole model
(:class:`pipeline.foot_geometry.SoleModel`) so that derived foot points lie on the ground.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.foot_geometry import SoleModel
from pipeline.synthetic.body import heading_axes, rotate_about

#: Height (m) of the toe (ball-of-foot) joint above the ground in flat stance.
BALL_HEIGHT = 0.025


@dataclass(frozen=True)
class FootShape:
    """Where the ankle and toe joints sit relative to the sole (m)."""

    ankle_height: float
    ball_forward: float
    heel_rear: float
    toe_tip: float

    @staticmethod
    def from_sole(sole: SoleModel, ball_forward: float) -> FootShape:
        return FootShape(
            ankle_height=sole.ankle_height, ball_forward=ball_forward,
            heel_rear=sole.heel_back + 0.5 * sole.heel_length,
            toe_tip=ball_forward + sole.toe_forward,
        )

    @property
    def flat_pitch(self) -> float:
        """Angle (rad) of the ankle->toe axis below horizontal in flat stance."""
        return float(np.arctan2(self.ankle_height - BALL_HEIGHT, self.ball_forward))


@dataclass(frozen=True)
class Stance:
    """A planted phase ``[t_on, t_off)`` (s) at ``foothold`` (ground point under the ankle)."""

    t_on: float
    t_off: float
    foothold: tuple[float, float]
    yaw: float
    heel_strike: float = 0.12
    toe_off: float = 0.3
    strike_pitch: float = np.deg2rad(12.0)
    push_pitch: float = np.deg2rad(35.0)


@dataclass(frozen=True)
class Swing:
    """Extras of the swing that follows a stance: lift (m), forward bump (m), extra pitch (rad)."""

    lift: float = 0.08
    bump: float = 0.0
    pitch: float = 0.0


def _pose(shape: FootShape, foothold: np.ndarray, yaw: np.ndarray, pitch: np.ndarray,
          pivot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ankle and toe (T, 3) of feet rolled by ``pitch`` (toe-up positive) about the heel edge
    (pivot 0) or the toe tip (pivot 1)."""
    forward, left = heading_axes(yaw)
    ground = np.concatenate([foothold, np.zeros((foothold.shape[0], 1))], axis=-1)
    up = np.array([0.0, 0.0, 1.0])
    ankle0 = ground + shape.ankle_height * up
    toe0 = ankle0 + shape.ball_forward * forward + (BALL_HEIGHT - shape.ankle_height) * up
    pivot_point = np.where(pivot[:, None] == 0, ground - shape.heel_rear * forward,
                           ground + shape.toe_tip * forward)
    ankle = pivot_point + rotate_about(ankle0 - pivot_point, left, -pitch)
    toe = pivot_point + rotate_about(toe0 - pivot_point, left, -pitch)
    return ankle, toe


def _stance_pitch(stance: list[Stance], idx: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    hs = np.array([s.heel_strike for s in stance])[idx]
    to = np.array([s.toe_off for s in stance])[idx]
    p_hs = np.array([s.strike_pitch for s in stance])[idx]
    p_to = np.array([s.push_pitch for s in stance])[idx]
    heel = u < hs
    toe = u > 1.0 - to
    pitch = np.where(heel, p_hs * (1.0 - u / np.maximum(hs, 1e-9)), 0.0)
    pitch = np.where(toe, -p_to * (u - (1.0 - to)) / np.maximum(to, 1e-9), pitch)
    return pitch, np.where(toe, 1, 0)


def foot_track(stances: list[Stance], swings: list[Swing], times: np.ndarray, shape: FootShape):
    """Ankle (T, 3), toe (T, 3), heel contact (T,) and toe contact (T,) of one foot.

    ``stances`` are sorted and disjoint and must cover the first and last time; ``swings[i]``
    follows ``stances[i]``.
    """
    on = np.array([s.t_on for s in stances])
    off = np.array([s.t_off for s in stances])
    holds = np.array([s.foothold for s in stances], dtype=np.float64)
    yaws = np.unwrap(np.array([s.yaw for s in stances]))
    idx = np.clip(np.searchsorted(on, times, side="right") - 1, 0, len(stances) - 1)
    in_stance = times < off[idx]
    u = np.clip((times - on[idx]) / (off[idx] - on[idx]), 0.0, 1.0)
    pitch, pivot = _stance_pitch(stances, idx, u)
    ankle, toe = _pose(shape, holds[idx], yaws[idx], pitch, pivot)
    heel_contact = in_stance & ~(pivot == 1)
    toe_contact = in_stance & (u >= np.array([s.heel_strike for s in stances])[idx])

    swing = ~in_stance
    if swing.any():
        i = idx[swing]
        j = np.minimum(i + 1, len(stances) - 1)
        s = np.clip((times[swing] - off[i]) / (on[j] - off[i]), 0.0, 1.0)
        w = s * s * (3.0 - 2.0 * s)
        one, zero = np.ones_like(s), np.zeros_like(s)
        start_pitch, _ = _stance_pitch(stances, i, one)
        end_pitch, _ = _stance_pitch(stances, j, zero)
        a0, _ = _pose(shape, holds[i], yaws[i], start_pitch, np.ones_like(i))
        a1, _ = _pose(shape, holds[j], yaws[j], end_pitch, np.zeros_like(i))
        yaw = (1.0 - w) * yaws[i] + w * yaws[j]
        forward, left = heading_axes(yaw)
        lift = np.array([swings[k].lift for k in i])
        bump = np.array([swings[k].bump for k in i])
        extra = np.array([swings[k].pitch for k in i])
        arc = np.sin(np.pi * s)
        a = (1.0 - w[:, None]) * a0 + w[:, None] * a1
        a = a + (lift * arc)[:, None] * np.array([0.0, 0.0, 1.0]) + (bump * arc)[:, None] * forward
        pitch_s = (1.0 - w) * start_pitch + w * end_pitch + extra * arc
        rel = shape.ball_forward * forward + (BALL_HEIGHT - shape.ankle_height) * np.array([0, 0, 1.0])
        ankle[swing] = a
        toe[swing] = a + rotate_about(rel, left, -pitch_s)
    return ankle, toe, heel_contact, toe_contact
