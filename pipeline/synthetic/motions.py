"""Motion kinds of the synthetic source: each builds a :class:`MotionPlan` from random parameters.

A plan is the pelvis path, heading, upper-body controls and the footstep schedule of both feet;
:func:`pipeline.synthetic.generate` turns it into joints. Kinds: ``walk``, ``run``, ``turn``,
``jump``, ``squat``, ``kick``, ``reach``, ``stand``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pipeline.synthetic.body import Proportions, UpperBody, heading_axes
from pipeline.synthetic.feet import Stance, Swing

_FAR = 1.0e4  # seconds: stances that extend past the clip edges


@dataclass
class MotionPlan:
    """Everything the generator needs for one clip (times in s, lengths in m, angles in rad)."""

    times: np.ndarray
    pelvis_xy: np.ndarray
    pelvis_z: np.ndarray  # desired; lowered where the legs cannot reach
    heading: np.ndarray
    upper: UpperBody
    stances: list[list[Stance]]  # left, right
    swings: list[list[Swing]] = field(default_factory=lambda: [[], []])


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _standing_height(body: Proportions, ankle_height: float) -> float:
    """Pelvis height of a relaxed stance (knees at 97% of full extension)."""
    return ankle_height + 0.97 * (body.thigh + body.shin) + body.hip_drop


def _planted(times: np.ndarray, xy: np.ndarray, heading: float, width: float) -> list[list[Stance]]:
    """Both feet planted for the whole clip, ``width`` apart, under a pelvis at ``xy``."""
    forward, left = heading_axes(np.array([heading]))
    out = []
    for side in (1.0, -1.0):
        hold = xy + side * 0.5 * width * left[0, :2]
        out.append([Stance(-_FAR, _FAR, (hold[0], hold[1]), heading + side * 0.08, 0.0, 0.0)])
    return out


def gait(rng: np.random.Generator, times: np.ndarray, body: Proportions, ankle_height: float,
         speed: float, turn_rate: float, period: float, duty: float, bob: float, lift: float,
         lean: float, arm_swing: float, elbow: float, ramp: float = 1.0) -> MotionPlan:
    """Walking, running and turning: alternating footsteps under a pelvis moving at ``speed``
    (ramped up from and down to rest over ``ramp`` s) along a path turning at ``turn_rate``."""
    dt = times[1] - times[0]
    end = times[-1]
    envelope = _smoothstep(times / ramp) * _smoothstep((end - times) / ramp)
    heading0 = rng.uniform(-np.pi, np.pi)
    heading = heading0 + turn_rate * np.cumsum(envelope) * dt
    forward, left = heading_axes(heading)
    velocity = speed * envelope[:, None] * forward[:, :2]
    pelvis_xy = rng.uniform(-2.0, 2.0, 2) + np.cumsum(velocity, axis=0) * dt
    width = rng.uniform(0.16, 0.22) * body.scale
    t0 = rng.uniform(0.0, period)
    stances: list[list[Stance]] = [[], []]
    swings: list[list[Swing]] = [[], []]
    for foot, side in enumerate((1.0, -1.0)):
        first = t0 + foot * 0.5 * period - period * np.ceil((t0 + period) / period)
        k_on = np.arange(first, end + period, period)
        for n, t_on in enumerate(k_on):
            t_off = t_on + duty * period
            t_mid = np.clip(0.5 * (t_on + t_off), 0.0, end)
            i = int(round(t_mid / dt))
            hold = pelvis_xy[i] + side * 0.5 * width * left[i, :2]
            edge_start, edge_end = n == 0, n == len(k_on) - 1
            stances[foot].append(Stance(
                t_on=-_FAR if edge_start else t_on, t_off=_FAR if edge_end else t_off,
                foothold=(hold[0], hold[1]), yaw=heading[i] + side * 0.08,
                heel_strike=0.0 if edge_start else 0.12, toe_off=0.0 if edge_end else 0.3,
            ))
            swings[foot].append(Swing(lift=lift))
    mid = t0 + 0.5 * duty * period
    pelvis_z = _standing_height(body, ankle_height) - bob * envelope * 0.5 * (
        1.0 - np.cos(2 * np.pi * (times - mid) / (0.5 * period)))
    phase = 2 * np.pi * (times - t0) / period
    upper = UpperBody.neutral(len(times))
    upper.lean = lean * envelope
    upper.twist = -0.08 * envelope * np.sin(phase)
    upper.shoulder_flex = arm_swing * envelope[:, None] * np.stack([-np.cos(phase), np.cos(phase)], -1)
    upper.elbow_flex[:] = elbow
    return MotionPlan(times, pelvis_xy, pelvis_z, heading, upper, stances, swings)


def walk(rng, times, body, ankle_height) -> MotionPlan:
    speed = rng.uniform(0.8, 1.5)
    return gait(rng, times, body, ankle_height, speed=speed, turn_rate=rng.uniform(-0.3, 0.3),
                period=1.0 * (1.2 / speed) ** 0.5, duty=0.62, bob=0.03, lift=0.06,
                lean=0.05, arm_swing=0.35, elbow=0.3)


def run(rng, times, body, ankle_height) -> MotionPlan:
    speed = rng.uniform(2.2, 3.0)
    return gait(rng, times, body, ankle_height, speed=speed, turn_rate=rng.uniform(-0.2, 0.2),
                period=0.72, duty=0.4, bob=0.02, lift=0.14, lean=0.15, arm_swing=0.6,
                elbow=1.4, ramp=1.5)


def turn(rng, times, body, ankle_height) -> MotionPlan:
    rate = rng.choice([-1.0, 1.0]) * rng.uniform(0.6, 1.1)
    return gait(rng, times, body, ankle_height, speed=0.05, turn_rate=rate, period=1.2,
                duty=0.65, bob=0.01, lift=0.05, lean=0.02, arm_swing=0.1, elbow=0.3)


def _still(rng, times, body, ankle_height) -> MotionPlan:
    heading = rng.uniform(-np.pi, np.pi)
    xy = rng.uniform(-2.0, 2.0, 2)
    width = rng.uniform(0.18, 0.26) * body.scale
    n = len(times)
    return MotionPlan(times, np.broadcast_to(xy, (n, 2)).copy(),
                      np.full(n, _standing_height(body, ankle_height)), np.full(n, heading),
                      UpperBody.neutral(n), _planted(times, xy, heading, width))


def stand(rng, times, body, ankle_height) -> MotionPlan:
    plan = _still(rng, times, body, ankle_height)
    forward, left = heading_axes(plan.heading)
    sway = 0.03 * np.sin(2 * np.pi * times / rng.uniform(3.0, 5.0))
    plan.pelvis_xy = plan.pelvis_xy + sway[:, None] * left[:, :2]
    plan.upper.roll = 0.03 * np.sin(2 * np.pi * times / 4.0)
    return plan


def squat(rng, times, body, ankle_height) -> MotionPlan:
    plan = _still(rng, times, body, ankle_height)
    period = rng.uniform(2.5, 3.5)
    depth = rng.uniform(0.15, 0.25) * body.scale
    cycle = 0.5 * (1.0 - np.cos(2 * np.pi * times / period)) * _smoothstep(times / 1.0)
    plan.pelvis_z = plan.pelvis_z - depth * cycle
    forward, _ = heading_axes(plan.heading)
    plan.pelvis_xy = plan.pelvis_xy - 0.12 * depth * cycle[:, None] * forward[:, :2]
    plan.upper.lean = 1.2 * depth * cycle
    plan.upper.shoulder_flex[:] = (1.2 * cycle)[:, None]
    return plan


def reach(rng, times, body, ankle_height) -> MotionPlan:
    plan = _still(rng, times, body, ankle_height)
    period = rng.uniform(2.0, 3.0)
    wave = 0.5 * (1.0 - np.cos(2 * np.pi * times / period)) * _smoothstep(times / 1.0)
    arm = (np.floor(times / period).astype(int) % 2)
    flex = rng.uniform(1.2, 2.4) * wave
    plan.upper.shoulder_flex[np.arange(len(times)), arm] = flex
    plan.upper.elbow_flex[np.arange(len(times)), arm] = 0.25 * (1.0 - wave)
    plan.upper.lean = 0.25 * wave
    plan.upper.twist = 0.15 * wave * np.where(arm == 0, -1.0, 1.0)
    forward, _ = heading_axes(plan.heading)
    plan.pelvis_xy = plan.pelvis_xy - 0.03 * wave[:, None] * forward[:, :2]
    return plan


def kick(rng, times, body, ankle_height) -> MotionPlan:
    plan = _still(rng, times, body, ankle_height)
    foot = int(rng.integers(2))
    side = 1.0 if foot == 0 else -1.0
    stance = plan.stances[foot][0]
    forward, left = heading_axes(plan.heading)
    kicks = np.arange(1.5, times[-1] - 1.5, rng.uniform(3.0, 4.0))
    stances, swings = [], []
    start = -_FAR
    shift = np.zeros(len(times))
    for t_k in kicks:
        stances.append(Stance(start, t_k, stance.foothold, stance.yaw,
                              0.0 if start < 0 else 0.1, 0.15))
        swings.append(Swing(lift=rng.uniform(0.3, 0.45), bump=rng.uniform(0.3, 0.45),
                            pitch=-0.4))
        start = t_k + 0.9
        shift += np.exp(-0.5 * ((times - (t_k + 0.4)) / 0.5) ** 2)
    stances.append(Stance(start, _FAR, stance.foothold, stance.yaw, 0.1, 0.0))
    swings.append(Swing())
    plan.stances[foot] = stances
    plan.swings[foot] = swings
    plan.swings[1 - foot] = [Swing()]
    plan.pelvis_xy = plan.pelvis_xy - side * 0.05 * shift[:, None] * left[:, :2]
    plan.upper.lean = -0.1 * shift
    plan.upper.shoulder_abduct = plan.upper.shoulder_abduct + 0.5 * shift[:, None]
    return plan


def jump(rng, times, body, ankle_height) -> MotionPlan:
    plan = _still(rng, times, body, ankle_height)
    standing = plan.pelvis_z[0]
    gravity = 9.81
    apex = rng.uniform(0.08, 0.16)
    distance = rng.uniform(0.0, 0.5)
    v0 = np.sqrt(2 * gravity * apex)
    flight = 2 * v0 / gravity
    forward, left = heading_axes(plan.heading)
    takeoffs = np.arange(1.5, times[-1] - 1.5, rng.uniform(3.5, 4.5))
    z = np.full(len(times), standing)
    xy = plan.pelvis_xy.copy()
    holds = [np.array(plan.stances[f][0].foothold) for f in (0, 1)]
    stances: list[list[Stance]] = [[], []]
    start = -_FAR
    crouch = 0.1 * body.scale
    for t_lo in takeoffs:
        t_td = t_lo + flight
        # crouch and push: cubic Hermite from (standing, 0) down to (standing - crouch, 0), then
        # up to (standing, v0) at take-off; flight is ballistic; landing mirrors the push.
        down = (times >= t_lo - 0.8) & (times < t_lo - 0.3)
        s = (times[down] - (t_lo - 0.8)) / 0.5
        z[down] = standing - crouch * _smoothstep(s)
        push = (times >= t_lo - 0.3) & (times < t_lo)
        s = (times[push] - (t_lo - 0.3)) / 0.3
        h, d = 0.3, crouch
        z[push] = (standing - d) * (2 * s**3 - 3 * s**2 + 1) + standing * (-2 * s**3 + 3 * s**2) \
            + v0 * h * (s**3 - s**2)
        air = (times >= t_lo) & (times < t_td)
        ta = times[air] - t_lo
        z[air] = standing + v0 * ta - 0.5 * gravity * ta**2
        land = (times >= t_td) & (times < t_td + 0.3)
        s = (times[land] - t_td) / 0.3
        z[land] = standing * (2 * s**3 - 3 * s**2 + 1) + (standing - d) * (-2 * s**3 + 3 * s**2) \
            - v0 * h * (s**3 - 2 * s**2 + s)
        rise = (times >= t_td + 0.3) & (times < t_td + 0.9)
        z[rise] = standing - crouch * (1.0 - _smoothstep((times[rise] - t_td - 0.3) / 0.6))
        step = distance * forward[0, :2]
        moving = (times >= t_lo) & (times < t_td)
        xy[moving] += step * _smoothstep((times[moving] - t_lo) / flight)[:, None]
        xy[times >= t_td] += step
        for f in (0, 1):
            stances[f].append(Stance(start, t_lo, tuple(holds[f]), plan.stances[f][0].yaw,
                                     heel_strike=0.0, toe_off=0.0))
            holds[f] = holds[f] + step
        start = t_td
    for f in (0, 1):
        stances[f].append(Stance(start, _FAR, tuple(holds[f]), plan.stances[f][0].yaw, 0.0, 0.0))
    plan.stances = stances
    plan.swings = [[Swing(lift=apex, pitch=-0.3) for _ in stances[f]] for f in (0, 1)]
    plan.pelvis_xy = xy
    plan.pelvis_z = z
    plan.upper.shoulder_flex[:] = (0.8 * (standing - z) / crouch).clip(-1.0, 1.5)[:, None]
    return plan


KINDS = {f.__name__: f for f in (walk, run, turn, jump, squat, kick, reach, stand)}
