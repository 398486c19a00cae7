"""Checks of a skeleton map's result against SMPL's proportions, and the calibrations the data
itself supports. Run by every positional reader on the mapped joints (canonical: 22 SMPL joints,
Z-up, metres) and by ``python -m stages.check_skeleton``.

Each check yields a :class:`Finding`: ``ok``; ``warning`` (recorded per clip by ingest in the
``skeleton_checks`` table, the clip goes on); ``calibrated`` (the reader corrected what the data
can tell, and says so); or ``refuse`` (the result cannot be retargeted faithfully: the clip is
rejected with the reason and the fix).

==================  ========================================================  ================
check               what is measured (upright: head > pelvis > ankles, standing) verdict
==================  ========================================================  ================
units               standing height: the 95th percentile of the head joint      refuse outside
                    over the lowest ankle, plus the sole (0.08 m) and the       1.0-2.5 m (the
                    crown above the head joint (0.12 m); adults 1.4-2.1 m       factor is named)
up_axis             share of frames with the head above the ankles by a         refuse < 0.6 when
                    quarter of their distance (crouching and crawling pass)     another axis has
                                                                                >= 0.9 (or < 0.2
                                                                                and >= 0.6; it is
                                                                                named), else
                                                                                warning
left_right          the left hip on the person's left (facing from the feet)    refuse when not
spine_order         pelvis < spine1 < spine2 < spine3 < neck < head in height   refuse when one
                    (coincident joints pass)                                    goes down 2 cm
pelvis              pelvis height above the hip joints (along the spine) / leg  calibrated < 0.04,
                    length (SMPL 0.115; CMU, HumanML3D 0.105-0.13)              warning > 0.25
limb_ratios         thigh / shin (SMPL 0.94), upper arm / forearm (1.04),       warning outside
                    left / right of each (1)                                    0.7-1.4 x, arms
                                                                                0.6-2 x (CMU's
                                                                                wrist sits 1.6-
                                                                                1.9); sides 15%
foot_stance         ankle over toe-base stance height (SMPL about 0.055 m)      warning outside
                                                                                0.015-0.10 m
frame_rate          99th percentile joint speed (m/s)                           refuse > 25
lead_in             a static T-pose at the start (arms out, nothing moving)     calibrated:
                                                                                trimmed
==================  ========================================================  ================

Units, left_right and spine_order look at the upright frames. A clip upright on fewer than
ten (or half of a shorter clip; spent lying or rolling) gets its standing height from its
ankle-to-head bone chain (0.95 x its length) and left_right and spine_order as warnings that
they were not checked.

Calibrations: the pelvis, when the source's root sits at the hip joints instead of SMPL's pelvis
(about 9 cm, 0.115 leg lengths, above them), is moved up the spine (from the hips' midpoint
towards spine1) to SMPL's height; a T-pose lead-in is cut off. The foot sole's flat pitch is
calibrated per clip by the sole model itself (:mod:`pipeline.foot_geometry`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.curation.planted import PlantedConfig, stance_heights
from pipeline.skeleton import JOINT_INDEX as J

#: SMPL (neutral) proportions the checks compare with.
PELVIS_ABOVE_HIPS_PER_LEG = 0.115
THIGH_PER_SHIN = 0.94
UPPER_ARM_PER_FOREARM = 1.04
ANKLE_OVER_TOE_STANCE_M = 0.055
SOLE_M = 0.08
CROWN_M = 0.12

SEVERITIES = ("ok", "warning", "calibrated", "refuse")


@dataclass(frozen=True)
class Finding:
    check: str
    severity: str  # ok | warning | calibrated | refuse
    value: float
    message: str


def _length(joints: np.ndarray, a: str, b: str) -> float:
    return float(np.median(np.linalg.norm(joints[:, J[b]] - joints[:, J[a]], axis=-1)))


def _body_axis(joints: np.ndarray) -> np.ndarray:
    """Unit directions (T, 3) from the ankles' midpoint to the head (canonical axes)."""
    axis = joints[:, J["head"]] - 0.5 * (joints[:, J["left_ankle"]] + joints[:, J["right_ankle"]])
    return axis / np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-9)


def upright_frames(joints: np.ndarray) -> np.ndarray:
    """(T,) bool: frames whose head is above the pelvis, the pelvis above the ankles, and the
    ankles-to-head direction up by more than a quarter (the up-axis check's standing frames)."""
    head, pelvis = joints[:, J["head"], 2], joints[:, J["pelvis"], 2]
    ankles = np.minimum(joints[:, J["left_ankle"], 2], joints[:, J["right_ankle"], 2])
    return (head > pelvis) & (pelvis > ankles) & (_body_axis(joints)[:, 2] > 0.25)


#: Share of frames standing along the up axis below which the axis is in doubt; share along
#: another direction of the source from which that direction is taken for the true up axis; and,
#: for a clip that barely stands along the up axis (under ``SCARCELY_UPRIGHT_SHARE``), the lower
#: share along another direction that is enough.
UPRIGHT_SHARE, OTHER_AXIS_SHARE = 0.6, 0.9
SCARCELY_UPRIGHT_SHARE, SCARCELY_OTHER_AXIS_SHARE = 0.2, 0.6


def check_up_axis(joints: np.ndarray, up_axis: str, setting: str = "in the skeleton map (or check its head and "
                                                                     "foot joints)") -> Finding:
    """The head should stand well above the ankles (by a quarter of the ankles-to-head distance:
    crouching and crawling pass, lying does not) on most frames (:data:`UPRIGHT_SHARE`). Where
    it does not and one other direction of the source explains nearly every frame
    (:data:`OTHER_AXIS_SHARE`), or the clip scarcely stands along the up axis and another
    direction explains most frames (:data:`SCARCELY_UPRIGHT_SHARE`,
    :data:`SCARCELY_OTHER_AXIS_SHARE`), the up axis is wrong: refused, naming that direction and
    the fix (``up_axis``: the one the source was read with; ``setting``: where a user sets it).
    Otherwise the person lies, rolls or stands on their hands for much of a clip that also
    stands: a warning naming the likeliest other direction, and the clip goes on. (A clip spent
    lying, or on the hands, on nearly every frame cannot be told from one read with the wrong
    axis, and is refused.)"""
    axis = _body_axis(joints)
    shares = {(d, g): float(np.mean(g * axis[:, d] > 0.25)) for d in range(3) for g in (1.0, -1.0)}
    upright = shares.pop((2, 1.0))
    if upright >= UPRIGHT_SHARE:
        return Finding("up_axis", "ok", upright, f"the body stands along the up axis on {100 * upright:.0f}% of frames")
    (dim, sign), other = max(shares.items(), key=lambda item: item[1])
    # canonical axis -> the source's, undoing pipeline.frames.to_z_up (a rotation: signs kept)
    source = {"z": "xyz", "y": "zxy"}[up_axis][dim]
    along = f"the source's {'-' if sign < 0 else '+'}{source} axis on {100 * other:.0f}%"
    wrong = other >= OTHER_AXIS_SHARE or (upright < SCARCELY_UPRIGHT_SHARE and other >= SCARCELY_OTHER_AXIS_SHARE)
    if not wrong:
        return Finding("up_axis", "warning", upright,
                       f"the body stands along the up axis on only {100 * upright:.0f}% of frames (along {along}): "
                       "lying, rolling or acrobatics for much of the clip? If not, the up axis is wrong")
    if source in ("y", "z") and sign > 0:
        fix = f"set up_axis: {source} {setting}"
    else:
        fix = "the readers take y or z up, so turn the motion upright before ingest" + (
            " (a camera frame's y points down)" if source == "y" else "")
    return Finding("up_axis", "refuse", upright,
                   f"the body stands along the up axis on only {100 * upright:.0f}% of frames and along {along}: "
                   f"the up axis is wrong ({fix})")


#: Upright frames (:func:`upright_frames`) the posture-dependent checks need, or half of a shorter
#: clip's; with fewer (a clip spent lying or rolling) they measure bone lengths or are not made.
MIN_UPRIGHT_FRAMES = 10
#: The head joint's height over the ankles standing, per length of the ankle-to-head bone chain
#: (0.92-0.96 on the CMU samples as read: tests/test_readers_bvh.py checks 0.9-0.98).
STANDING_PER_CHAIN = 0.95
_CHAIN = ("left_ankle", "left_knee", "left_hip", "pelvis", "spine1", "spine2", "spine3", "neck", "head")


def check_units(joints: np.ndarray, upright: np.ndarray) -> Finding:
    """Standing height: from the ``upright`` frames (:func:`upright_frames`) where there are
    enough, else from the length of the ankle-to-head bone chain, which does not depend on the
    posture."""
    if _enough_upright(upright):
        frames = joints[upright]
        ankles = np.minimum(frames[:, J["left_ankle"], 2], frames[:, J["right_ankle"], 2])
        span = float(np.percentile(frames[:, J["head"], 2] - ankles, 95))  # head joint over the ankles
    else:
        chain = sum(float(np.median(_length(joints, a, b))) for a, b in zip(_CHAIN[:-1], _CHAIN[1:]))
        span = STANDING_PER_CHAIN * chain
    height = span + SOLE_M + CROWN_M
    if 1.0 <= height <= 2.5:
        return Finding("units", "ok" if 1.4 <= height <= 2.1 else "warning", height,
                       f"standing height about {height:.2f} m")
    factor = (1.7 - SOLE_M - CROWN_M) / max(abs(span), 1e-9)
    power = 10 ** round(np.log10(factor)) if factor > 0 else 1.0
    return Finding("units", "refuse", height,
                   f"standing height about {height:.3g} m: the units look off by about {factor:.3g}x "
                   f"(multiply units_to_metres by {power:g} in the skeleton map)")


def _enough_upright(upright: np.ndarray) -> bool:
    """Whether :data:`MIN_UPRIGHT_FRAMES` frames of ``upright`` (:func:`upright_frames`), or half of a
    shorter clip's, are upright."""
    return int(upright.sum()) >= min(MIN_UPRIGHT_FRAMES, max(1, len(upright) // 2))


def _too_few_upright(check: str, upright: np.ndarray) -> Finding | None:
    """A warning that ``check`` is not made, where too few frames are upright
    (:func:`_enough_upright`; ``None`` otherwise)."""
    if _enough_upright(upright):
        return None
    return Finding(check, "warning", float(upright.sum()),
                   f"not checked: the body is upright on only {int(upright.sum())} of {len(upright)} frames")


def check_left_right(joints: np.ndarray, upright: np.ndarray) -> Finding:
    """The left hip must be on the person's left, facing the way the feet point (on the
    ``upright`` frames, :func:`upright_frames`)."""
    skipped = _too_few_upright("left_right", upright)
    if skipped:
        return skipped
    joints = joints[upright]
    feet = (joints[:, J["left_foot"]] - joints[:, J["left_ankle"]]) + (joints[:, J["right_foot"]] - joints[:, J["right_ankle"]])
    forward = feet[:, :2]
    across = (joints[:, J["left_hip"]] - joints[:, J["right_hip"]])[:, :2]
    # left = up x forward: (-f_y, f_x)
    side = -forward[:, 1] * across[:, 0] + forward[:, 0] * across[:, 1]
    share = float(np.mean(side > 0))
    ok = share >= 0.5
    return Finding("left_right", "ok" if ok else "refuse", share,
                   f"the left hip is on the person's left on {100 * share:.0f}% of frames" + (
                       "" if ok else ": left and right look swapped (or the toes point backwards): swap the "
                                     "left_* and right_* joints in the skeleton map"))


def check_spine(joints: np.ndarray, upright: np.ndarray) -> Finding:
    """The spine joints must rise from the pelvis to the head (on the ``upright`` frames,
    :func:`upright_frames`)."""
    skipped = _too_few_upright("spine_order", upright)
    if skipped:
        return skipped
    chain = ["pelvis", "spine1", "spine2", "spine3", "neck", "head"]
    frames = joints[upright]
    steps = np.median(np.diff(frames[:, [J[c] for c in chain], 2], axis=1), axis=0)
    bad = [f"{a}->{b}" for a, b, s in zip(chain[:-1], chain[1:], steps) if s < -0.02]  # 2 cm: coincident joints pass
    return Finding("spine_order", "refuse" if bad else "ok", float(steps.min()),
                   "spine joints rise from the pelvis to the head" if not bad else
                   f"spine joints out of order ({', '.join(bad)} goes down): check the spine joints of the map")


def _hips(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hip-joint midpoints (T, 3), unit spine directions from there to spine1 (T, 3) and the
    leg length (hip to knee to ankle, the median of both legs)."""
    mid = 0.5 * (joints[:, J["left_hip"]] + joints[:, J["right_hip"]])
    up = joints[:, J["spine1"]] - mid
    up /= np.maximum(np.linalg.norm(up, axis=-1, keepdims=True), 1e-9)
    leg = np.median([_length(joints, f"{s}_hip", f"{s}_knee") + _length(joints, f"{s}_knee", f"{s}_ankle")
                     for s in ("left", "right")])
    return mid, up, float(leg)


def pelvis_ratio(joints: np.ndarray) -> float:
    """Height of the pelvis above the hip joints along the spine, per leg length (median)."""
    mid, up, leg = _hips(joints)
    return float(np.median(np.sum((joints[:, J["pelvis"]] - mid) * up, axis=-1))) / max(leg, 1e-9)


def calibrate_pelvis(joints: np.ndarray) -> tuple[np.ndarray, Finding]:
    """The pelvis moved to SMPL's height above the hips when the source's root sits at the hips."""
    ratio = pelvis_ratio(joints)
    if ratio >= 0.04:
        severity = "ok" if ratio <= 0.25 else "warning"
        return joints, Finding("pelvis", severity, ratio,
                               f"pelvis {ratio:.3f} leg lengths above the hip joints (SMPL {PELVIS_ABOVE_HIPS_PER_LEG})"
                               + ("" if severity == "ok" else ": the pelvis sits high; check the map's pelvis"))
    mid, up, leg = _hips(joints)
    out = joints.copy()
    out[:, J["pelvis"]] = mid + PELVIS_ABOVE_HIPS_PER_LEG * leg * up
    moved = float(np.median(np.linalg.norm(out[:, J["pelvis"]] - joints[:, J["pelvis"]], axis=-1)))
    return out, Finding("pelvis", "calibrated", ratio,
                        f"the source's root sits {ratio:.3f} leg lengths above the hip joints (SMPL's pelvis "
                        f"{PELVIS_ABOVE_HIPS_PER_LEG}): the pelvis was moved {100 * moved:.1f} cm up the spine; "
                        f"to silence this, map pelvis to a point between the root and the first spine joint")


def check_limbs(joints: np.ndarray) -> Finding:
    problems = []
    lengths = {}
    for side in ("left", "right"):
        lengths[side] = (_length(joints, f"{side}_hip", f"{side}_knee"), _length(joints, f"{side}_knee", f"{side}_ankle"),
                         _length(joints, f"{side}_shoulder", f"{side}_elbow"), _length(joints, f"{side}_elbow", f"{side}_wrist"))
        thigh, shin, upper, fore = lengths[side]
        if not 0.7 * THIGH_PER_SHIN <= thigh / max(shin, 1e-9) <= 1.4 * THIGH_PER_SHIN:
            problems.append(f"{side} thigh/shin {thigh / max(shin, 1e-9):.2f} (SMPL {THIGH_PER_SHIN})")
        if not 0.6 * UPPER_ARM_PER_FOREARM <= upper / max(fore, 1e-9) <= 2.0 * UPPER_ARM_PER_FOREARM:
            problems.append(f"{side} upper arm/forearm {upper / max(fore, 1e-9):.2f} (SMPL {UPPER_ARM_PER_FOREARM})")
    for name, a, b in zip(("thigh", "shin", "upper arm", "forearm"), lengths["left"], lengths["right"]):
        if abs(a / max(b, 1e-9) - 1.0) > 0.15:
            problems.append(f"left/right {name} {a / max(b, 1e-9):.2f}")
    return Finding("limb_ratios", "warning" if problems else "ok", float(len(problems)),
                   "limb proportions within SMPL's range" if not problems else
                   "implausible limb proportions: " + "; ".join(problems) + " (check which joints the map uses)")


def check_foot_stance(joints: np.ndarray, fps: float) -> Finding:
    stance = stance_heights(joints, fps, PlantedConfig())
    gaps = [stance[0] - stance[1], stance[2] - stance[3]]  # ankle minus toe base, per foot
    gap = float(np.nanmedian(gaps)) if np.isfinite(gaps).any() else float("nan")
    if not np.isfinite(gap):
        return Finding("foot_stance", "warning", gap, "the feet never stand still: stance heights unknown")
    ok = 0.015 <= gap <= 0.10
    return Finding("foot_stance", "ok" if ok else "warning", gap,
                   f"ankle {100 * gap:.1f} cm above the toe joint in stance (SMPL about {100 * ANKLE_OVER_TOE_STANCE_M:.1f})"
                   + ("" if ok else ": left_foot/right_foot should be the ball of the foot (toe base)"))


def check_frame_rate(joints: np.ndarray, fps: float) -> Finding:
    speed = np.linalg.norm(np.diff(joints, axis=0), axis=-1) * fps if len(joints) > 1 else np.zeros((1, 1))
    p99 = float(np.percentile(speed, 99))
    ok = p99 <= 25.0
    return Finding("frame_rate", "ok" if ok else "refuse", p99,
                   f"99% of joint speeds under {p99:.1f} m/s at {fps:g} fps" + (
                       "" if ok else ": too fast for a person, the frame rate is probably wrong (set fps in the "
                                     "source's read options; for joint arrays also possible in their skeleton map)"))


def lead_in_frames(joints: np.ndarray, fps: float) -> int:
    """Frames of a static T-pose at the start: arms out to the side (the wrists at shoulder
    height, farther out than the elbows) and no joint moving faster than 5 cm/s, followed by
    motion; 0 when the clip does not start so."""
    arms_out = np.ones(len(joints), dtype=bool)
    for side in ("left", "right"):
        shoulder, elbow, wrist = (joints[:, J[f"{side}_{n}"]] for n in ("shoulder", "elbow", "wrist"))
        level = np.abs(wrist[:, 2] - shoulder[:, 2]) < 0.25 * np.linalg.norm(wrist - shoulder, axis=-1)
        reach = np.linalg.norm((wrist - shoulder)[:, :2], axis=-1) > np.linalg.norm((elbow - shoulder)[:, :2], axis=-1)
        arms_out &= level & reach
    still = np.concatenate([[True], np.max(np.linalg.norm(np.diff(joints, axis=0), axis=-1), axis=1) * fps < 0.05])
    lead = arms_out & still
    count = int(np.argmin(lead)) if not lead.all() else len(lead)
    return count if count < len(joints) - 1 else 0


def check_and_calibrate(joints: np.ndarray, fps: float, up_axis: str) -> tuple[np.ndarray, list[Finding]]:
    """Every check on mapped joints (T, 22, 3; Z-up, metres) at ``fps`` (``up_axis``: the
    map's), with the calibrations applied: the joints to use, and the findings. A wrong up axis
    stops the checks there (the others would only repeat it); a clip upright on too few frames
    (:data:`MIN_UPRIGHT_FRAMES`) is checked for what does not depend on the posture."""
    findings: list[Finding] = []
    lead = lead_in_frames(joints, fps)
    if lead:
        joints = joints[lead:]
        findings.append(Finding("lead_in", "calibrated", lead / fps,
                                f"the first {lead} frames ({lead / fps:.2f} s) are a static T-pose: trimmed"))
    else:
        findings.append(Finding("lead_in", "ok", 0.0, "no T-pose lead-in"))
    findings.append(check_up_axis(joints, up_axis))
    if findings[-1].severity == "refuse":
        return joints, findings
    upright = upright_frames(joints)
    findings.append(check_units(joints, upright))
    findings.append(check_left_right(joints, upright))
    findings.append(check_spine(joints, upright))
    joints, pelvis = calibrate_pelvis(joints)
    findings.append(pelvis)
    findings.append(check_limbs(joints))
    findings.append(check_foot_stance(joints, fps))
    findings.append(check_frame_rate(joints, fps))
    return joints, findings


def refusals(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.severity == "refuse"]
