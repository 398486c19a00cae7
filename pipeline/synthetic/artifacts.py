"""Artifacts injected into synthetic clips, to prove that curation catches them.

=================  ==============================================  ==========================
kind               what is done over the span                      expected curation outcome
=================  ==============================================  ==========================
``jitter``         Gaussian noise on the root and every joint      rejected: root jerk
``float``          whole body raised                               rejected: foot contact
``penetrate``      whole body sunk into the ground                 rejected: foot contact
``imbalance``      pelvis and torso shifted off the feet           rejected: pelvis/spine1 BoS
``skate``          whole body, planted feet included, slides       kept (PhySINK's job)
``height_offset``  whole clip shifted vertically (all frames)      kept (ground estimation)
=================  ==============================================  ==========================

Spans ramp in and out over ``ramp_s`` seconds, so only the noise itself is discontinuous.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.motion import ArtifactSpan

KINDS = ("jitter", "float", "penetrate", "imbalance", "skate", "height_offset")

#: Curation criterion each artifact must trip (None: the chunk must be kept).
EXPECTED_REJECTION: dict[str, str | None] = {
    "jitter": "root_jerk", "float": "foot_contact", "penetrate": "foot_contact",
    "imbalance": "pelvis_bos", "skate": None, "height_offset": None,
}


@dataclass(frozen=True)
class ArtifactMagnitudes:
    """Sizes of injected artifacts (metres; ranges are sampled uniformly)."""

    jitter_root: float = 0.05
    jitter_joint: float = 0.015
    float_height: tuple[float, float] = (0.10, 0.20)
    penetrate_depth: tuple[float, float] = (0.18, 0.30)
    imbalance_shift: tuple[float, float] = (0.18, 0.28)
    skate_amplitude: float = 0.10
    skate_frequency: float = 0.8
    height_offset: tuple[float, float] = (0.2, 0.5)
    ramp_s: float = 0.25


def window(frames: int, span: ArtifactSpan, fps: float, ramp_s: float) -> np.ndarray:
    """Weights (T,) that are 1 inside ``span``, ramping smoothly to 0 at its edges."""
    t = np.arange(frames)
    ramp = max(ramp_s * fps, 1.0)
    rise = np.clip((t - span.start) / ramp, 0.0, 1.0)
    fall = np.clip((span.stop - 1 - t) / ramp, 0.0, 1.0)
    w = np.minimum(rise, fall)
    w = w * w * (3.0 - 2.0 * w)
    w[(t < span.start) | (t >= span.stop)] = 0.0
    return w


def imbalance_offset(frames: int, spans: tuple[ArtifactSpan, ...], fps: float, left: np.ndarray,
                     rng: np.random.Generator, mags: ArtifactMagnitudes) -> np.ndarray:
    """Horizontal pelvis offsets (T, 2) of ``imbalance`` spans (applied before leg IK)."""
    out = np.zeros((frames, 2))
    for span in spans:
        if span.kind == "imbalance":
            shift = rng.uniform(*mags.imbalance_shift) * rng.choice([-1.0, 1.0])
            out += shift * window(frames, span, fps, mags.ramp_s)[:, None] * left[:, :2]
    return out


def apply_joint_artifacts(joints: np.ndarray, spans: tuple[ArtifactSpan, ...], fps: float,
                          rng: np.random.Generator, mags: ArtifactMagnitudes) -> np.ndarray:
    """Joints (T, 22, 3) with the span artifacts applied (a new array); ``imbalance`` acts
    before leg IK (:func:`imbalance_offset`) and ``height_offset`` on the ground height."""
    out = joints.copy()
    frames = joints.shape[0]
    for span in spans:
        w = window(frames, span, fps, mags.ramp_s)
        if span.kind == "jitter":
            inside = (w > 0)[:, None, None]
            noise = rng.normal(0.0, mags.jitter_root, (frames, 1, 3)) \
                + rng.normal(0.0, mags.jitter_joint, joints.shape)
            out += np.where(inside, noise, 0.0)
        elif span.kind == "float":
            out[..., 2] += rng.uniform(*mags.float_height) * w[:, None]
        elif span.kind == "penetrate":
            out[..., 2] -= rng.uniform(*mags.penetrate_depth) * w[:, None]
        elif span.kind == "skate":
            direction = rng.normal(size=2)
            direction /= np.linalg.norm(direction)
            t = np.arange(frames) / fps
            slide = mags.skate_amplitude * np.sin(2 * np.pi * mags.skate_frequency * t) * w
            out[..., :2] += slide[:, None, None] * direction
    return out


def height_offset(spans: tuple[ArtifactSpan, ...], rng: np.random.Generator,
                  mags: ArtifactMagnitudes) -> float:
    """Extra ground height (m) of a clip with a ``height_offset`` artifact, else 0."""
    if not any(s.kind == "height_offset" for s in spans):
        return 0.0
    return float(rng.uniform(*mags.height_offset) * rng.choice([-1.0, 1.0]))
