"""Zero-phase filtering and resampling of motion signals (time is always axis 0).

``scipy.signal`` is imported by the filters themselves, not here: it takes over a second to
import, and most of the processes that import this module (every pipeline stage does, through
the curation and simulation modules) never filter."""

from __future__ import annotations

import functools

import numpy as np

from pipeline.rotations import quat_make_continuous, quat_normalize


@functools.lru_cache(maxsize=64)
def _butter(order: int, normalized_cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    from scipy.signal import butter

    return butter(order, normalized_cutoff)


def lowpass(signal: np.ndarray, cutoff_hz: float, fps: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass of ``signal`` along axis 0.

    A forward-backward (``filtfilt``) pass of an ``order``-th order Butterworth filter: no phase
    lag, magnitude response squared (|H(fc)|^2 = 1/2). Edges are padded by odd reflection over
    ``min(3 * (order + 1), T - 1)`` samples. Signals of fewer than 2 frames, and cutoffs at or
    above Nyquist, are returned unchanged.
    """
    x = np.asarray(signal, dtype=np.float64)
    nyquist = 0.5 * fps
    if x.shape[0] < 2 or cutoff_hz >= nyquist:
        return x
    from scipy.signal import filtfilt

    b, a = _butter(order, cutoff_hz / nyquist)
    padlen = min(3 * max(len(a), len(b)), x.shape[0] - 1)
    return filtfilt(b, a, x, axis=0, padlen=padlen)


def lowpass_quaternions(quat: np.ndarray, cutoff_hz: float, fps: float, order: int = 4) -> np.ndarray:
    """Low-pass rotation signals given as wxyz quaternions (T, ..., 4), continuity-safely.

    Signs are first made continuous in time (``q`` and ``-q`` are one rotation), then the four
    components are filtered with :func:`lowpass` and renormalised. Unlike filtering axis-angle
    components, this never averages across the 2*pi wrap of a rotation vector.
    """
    q = quat_make_continuous(quat, axis=0)
    return quat_normalize(lowpass(q, cutoff_hz, fps, order))


#: Rates closer than this (relative) are one rate: a file's frame time is written with a few
#: digits (BVH's ``Frame Time: 0.03333333`` is 30.000003 Hz), which drifts by 0.1 frame over an
#: hour at 1e-6.
SAME_RATE = 1e-6

#: An output frame count within this many frames of an integer is that integer (the span of a
#: file whose frame time was rounded ends a hair short of its last frame).
COUNT_TOLERANCE = 1e-3


def same_rate(fps_in: float, fps_out: float) -> bool:
    """Whether two frame rates (Hz) are one rate (:data:`SAME_RATE`): a signal at ``fps_in`` is
    then passed through unchanged."""
    return abs(fps_in - fps_out) <= SAME_RATE * fps_out


def output_times(num_frames: int, fps_in: float, fps_out: float) -> np.ndarray:
    """Times (s) of output frames covering the input span ``[0, (num_frames - 1) / fps_in]``
    (the last may lie up to :data:`COUNT_TOLERANCE` frames past it); at the same rate
    (:func:`same_rate`) the input's own ``num_frames`` frames, as the resamplers return them
    (the last then up to ``SAME_RATE * num_frames`` frames past the span)."""
    if same_rate(fps_in, fps_out):
        return np.arange(num_frames) / fps_out
    span = (num_frames - 1) / fps_in
    count = int(np.floor(span * fps_out + COUNT_TOLERANCE)) + 1
    return np.arange(count) / fps_out


def _interpolation_weights(num_frames: int, fps_in: float, fps_out: float):
    u = output_times(num_frames, fps_in, fps_out) * fps_in
    lo = np.minimum(np.floor(u).astype(np.int64), num_frames - 1)
    hi = np.minimum(lo + 1, num_frames - 1)
    return lo, hi, u - lo


def _anti_alias(x: np.ndarray, fps_in: float, fps_out: float) -> np.ndarray:
    """Band-limit before decimation: Butterworth at 0.4 * fps_out (80% of the output Nyquist)."""
    if fps_out < fps_in:
        return lowpass(x, 0.4 * fps_out, fps_in)
    return x


def resample_positions(signal: np.ndarray, fps_in: float, fps_out: float) -> np.ndarray:
    """Resample a position signal (T, ...) from ``fps_in`` to ``fps_out``.

    Downsampling is anti-aliased (:func:`_anti_alias`); values at the output times are linearly
    interpolated. Equal rates (:func:`same_rate`) return the input unchanged.
    """
    x = np.asarray(signal)
    if same_rate(fps_in, fps_out):
        return x
    x = _anti_alias(x.astype(np.float64), fps_in, fps_out)
    lo, hi, w = _interpolation_weights(x.shape[0], fps_in, fps_out)
    w = w.reshape((-1,) + (1,) * (x.ndim - 1))
    return (1.0 - w) * x[lo] + w * x[hi]


def resample_quaternions(quat: np.ndarray, fps_in: float, fps_out: float) -> np.ndarray:
    """Resample wxyz rotation signals (T, ..., 4): sign continuity, anti-aliasing, then
    normalised linear interpolation (nlerp, equal to slerp to second order for the small angles
    between neighbouring frames at >= 10 Hz)."""
    q = quat_make_continuous(quat, axis=0)
    if same_rate(fps_in, fps_out):
        return q
    q = _anti_alias(q, fps_in, fps_out)
    lo, hi, w = _interpolation_weights(q.shape[0], fps_in, fps_out)
    w = w.reshape((-1,) + (1,) * (q.ndim - 1))
    return quat_normalize((1.0 - w) * q[lo] + w * q[hi])
