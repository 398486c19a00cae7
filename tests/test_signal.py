import numpy as np

from pipeline.rotations import quat_to_matrix, rotvec_to_quat
from pipeline.signal import (
    lowpass, lowpass_quaternions, output_times, resample_positions, resample_quaternions,
)


def test_zero_phase_butterworth_halves_power_at_cutoff_without_lag():
    fps, t = 30.0, np.arange(3000) / 30.0
    at_cut = lowpass(np.sin(2 * np.pi * 3.0 * t), 3.0, fps)
    middle = slice(500, 2500)
    # filtfilt squares the magnitude response: |H(fc)|^2 = 1/2 in amplitude
    amplitude = np.sqrt(2.0 * np.mean(at_cut[middle] ** 2))
    assert np.isclose(amplitude, 0.5, atol=0.005)
    slow = np.sin(2 * np.pi * 0.5 * t)
    out = lowpass(slow, 3.0, fps)
    assert np.abs(out[middle] - slow[middle]).max() < 1e-3  # no phase lag, unit gain
    assert np.abs(lowpass(np.sin(2 * np.pi * 10.0 * t), 3.0, fps)[middle]).max() < 1e-3


def test_quaternion_filter_is_continuity_safe_across_the_axis_angle_wrap():
    # a steady spin through pi: axis-angle components jump there, quaternions do not
    angle = np.linspace(0.0, 2.5 * np.pi, 300)
    rotvec = np.stack([np.zeros_like(angle), np.zeros_like(angle), angle], -1)
    q = rotvec_to_quat(rotvec)
    q[150:] *= -1.0  # arbitrary sign flips must not matter
    out = lowpass_quaternions(q, 6.0, 30.0)
    err = np.linalg.norm(quat_to_matrix(out) - quat_to_matrix(rotvec_to_quat(rotvec)), axis=(1, 2))
    assert err[15:-15].max() < 1e-3
    assert np.allclose(np.linalg.norm(out, axis=-1), 1.0)


def test_resampling_keeps_span_and_linear_motion_exact():
    assert len(output_times(121, 120.0, 30.0)) == 31
    assert len(output_times(170, 20.0, 30.0)) == 254
    x = np.linspace(0.0, 1.0, 121)[:, None] * np.array([1.0, 2.0, 3.0])
    down = resample_positions(x, 120.0, 30.0)
    assert down.shape == (31, 3)
    assert np.allclose(down[5:-5], x[::4][5:-5], atol=1e-4)
    up = resample_positions(x[::6], 20.0, 30.0)
    assert np.allclose(up, np.linspace(0, 1.0, 31)[:, None] * [1, 2, 3], atol=1e-9)


def test_a_rounded_frame_time_keeps_every_frame():
    """A 30 fps file whose frame time was written with 8 decimals (30.000003 Hz) is 30 fps: read
    back it keeps its frames unchanged, and a span a hair short of its last frame still ends on it."""
    rate = 1.0 / float(f"{1.0 / 30.0:.8f}")
    assert rate != 30.0
    x = np.random.default_rng(0).normal(size=(703, 3))
    assert resample_positions(x, rate, 30.0) is x
    assert len(output_times(703, rate, 30.0)) == 703  # (702 / rate) * 30 = 701.99993
    assert len(output_times(703, 30.0 + 3e-2, 30.0)) == 702  # a real rate difference still counts
    long = np.zeros((20_000, 3))  # same-rate passes through, and output_times agrees at any length
    assert len(resample_positions(long, rate, 30.0)) == len(output_times(20_000, rate, 30.0)) == 20_000


def test_downsampling_is_anti_aliased():
    t = np.arange(1200) / 120.0
    alias = np.sin(2 * np.pi * 29.0 * t)  # would alias to 1 Hz at 30 fps
    assert np.abs(resample_positions(alias, 120.0, 30.0)[20:-20]).max() < 0.01


def test_quaternion_resampling_stays_on_the_rotation_path():
    angle = np.linspace(0.0, 3.0, 61)
    rotvec = np.stack([angle, np.zeros_like(angle), np.zeros_like(angle)], -1)
    out = resample_quaternions(rotvec_to_quat(rotvec), 20.0, 30.0)
    expected = rotvec_to_quat(np.stack([np.linspace(0, 3.0, 91), np.zeros(91), np.zeros(91)], -1))
    assert np.allclose(np.abs(np.sum(out * expected, -1)), 1.0, atol=1e-6)
