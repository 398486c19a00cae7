"""Readers of SMPL-family parameter files, posed by a body model.

Layouts (rotation vectors in radians, translations in metres):

* PHUMA ``.npy`` (N, 69): transl(3), global_orient(3), body_pose(63); (N, 79) adds betas(10).
  Y-up, 30 fps unless the source config gives ``fps``.
* Motion-X ``.npy`` (N, 322): root_orient 0:3, pose_body 3:66, pose_hand 66:156, pose_jaw
  156:159, face_expr 159:209, face_shape 209:309, trans 309:312, betas 312:322. Y-up, 30 fps.
* AMASS ``.npz``: ``poses`` (N, >= 66, or N x >= 22 x 3; SMPL-H 156 or SMPL-X 165: root 0:3,
  body 3:66), ``trans`` (N, 3), ``betas`` (one row, or one per frame if they are all equal),
  ``gender`` (str or bytes), ``mocap_framerate`` (or ``mocap_frame_rate`` or ``fps``; the file's
  rate wins over the source config's ``fps``, which is for files that store none). Z-up.
  AMASS's SMPL-X files may hold the parts apart instead of ``poses`` (``root_orient`` (N, 3),
  ``pose_body`` (N, 63)); a file with both is read by ``poses``.
* Parameter ``.npz`` as the ``smplx`` package names them (as SMPL-X fitting and the world-frame
  output of some video pose estimators are saved): ``global_orient`` (N, 3), ``body_pose`` (N,
  63 or 69, or N x 21 or 23 x 3; SMPL's two hand joints after the 21 body joints are left out),
  ``transl`` (or ``trans``) (N, 3), and optionally ``betas``, ``gender`` and a rate as above.
  Y-up (a gravity-aligned world). A camera-frame file (y down, tilted with the camera) is no
  world motion: the up-axis check refuses it, and no ``up_axis`` setting fixes it.

A file is read by what it holds (an ``.npz`` archive or one ``.npy`` array), whatever its suffix.
The source's ``read: {up_axis: ...}`` replaces a layout's up axis. The posed joints go through
the up-axis check of :mod:`pipeline.readers.skeleton_checks` (the body model fixes the
proportions the other checks look at): a file that stands along another axis of the source on
nearly every frame is refused with what to fix; one that lies or rolls for much of the clip gets
a warning (recorded in the ``skeleton_checks`` table) and goes on. A wrong rate is not checked
here: posing happens after the anti-aliased resampling to the target rate, which smooths away
the joint speeds the positional readers' frame-rate check measures at the source rate.

Only the 21 body joints are used (hands, jaw and face do not touch the body joints or feet).
"""

from __future__ import annotations

import zipfile
import zlib
from pathlib import Path
from typing import NamedTuple

import numpy as np

from pipeline.body_models import get_body_model
from pipeline.errors import InputError
from pipeline.motion import HumanMotion, SmplParams, validate_motion
from pipeline.readers.numeric import float_array
from pipeline.readers.options import ReadOptions
from pipeline.readers.skeleton_checks import check_up_axis
from pipeline.rotations import quat_to_rotvec, rotvec_to_quat
from pipeline.signal import resample_positions, resample_quaternions


def _params_from_npy(path: str, array: np.ndarray, options: ReadOptions) -> tuple[SmplParams, float]:
    if array.ndim != 2 or array.shape[1] not in (69, 79, 322):
        raise InputError(path, f"array has shape {array.shape}, expected (N, 69) or (N, 79) "
                               f"(PHUMA layout) or (N, 322) (Motion-X layout)")
    up = options.up_axis or "y"
    if array.shape[1] == 322:
        params = SmplParams(
            transl=array[:, 309:312], global_orient=array[:, 0:3],
            body_pose=array[:, 3:66].reshape(-1, 21, 3),
            betas=array[0, 312:322] if array.shape[0] else None, gender="neutral", up_axis=up)
    else:
        params = SmplParams(
            transl=array[:, 0:3], global_orient=array[:, 3:6],
            body_pose=array[:, 6:69].reshape(-1, 21, 3),
            betas=array[0, 69:79] if array.shape[1] == 79 and array.shape[0] else None,
            gender="neutral", up_axis=up)
    return params, options.fps if options.fps is not None else 30.0


class _NpzLayout(NamedTuple):
    """The keys of an ``.npz`` layout and its up axis; ``poses`` holds root and body in one array."""

    root: str
    body: str
    translation: tuple[str, ...]  # the key, or its accepted spellings in order
    up_axis: str


_NPZ_LAYOUTS = (_NpzLayout("poses", "poses", ("trans",), "z"),
                _NpzLayout("root_orient", "pose_body", ("trans",), "z"),
                _NpzLayout("global_orient", "body_pose", ("transl", "trans"), "y"))


def _layout_keys(layout: _NpzLayout) -> str:
    """The layout's keys as a message names them (``transl (or trans)``)."""
    translation = " (or ".join(layout.translation) + ")" * (len(layout.translation) - 1)
    return str(sorted({layout.root, layout.body})) + f" with {translation}"


def _params_from_npz(path: str, data: np.lib.npyio.NpzFile, options: ReadOptions) -> tuple[SmplParams, float]:
    def found(lay: _NpzLayout) -> int:
        """How many of the layout's (at most three) arrays the file holds."""
        return len({lay.root, lay.body} & set(data.files)) + any(k in data.files for k in lay.translation)

    layout = next((lay for lay in _NPZ_LAYOUTS if found(lay) == len({lay.root, lay.body}) + 1), None)
    if layout is None:
        nearest = max(_NPZ_LAYOUTS, key=found)
        missing = sorted({nearest.root, nearest.body} - set(data.files)) + (
            [] if any(k in data.files for k in nearest.translation) else [nearest.translation[0]])
        wanted = " or ".join(_layout_keys(lay) for lay in _NPZ_LAYOUTS)
        raise InputError(path, f"parameter .npz lacks {missing} (a layout's keys are {wanted}; it has "
                               f"{sorted(data.files)})")
    trans_key = next(k for k in layout.translation if k in data.files)
    stored = {k: float_array(path, data[k]) for k in dict.fromkeys((layout.root, layout.body, trans_key))}
    shapes = " / ".join(f"{k} {v.shape}" for k, v in stored.items())
    trans = stored[trans_key]
    if trans.ndim != 2 or trans.shape[1] != 3:
        raise InputError(path, f"{trans_key} has shape {trans.shape}: expected (N, 3) translations (m)")
    if any(v.ndim == 0 or len(v) != len(trans) for v in stored.values()):
        raise InputError(path, f"the frame counts differ ({shapes})")
    if any(v.ndim > 3 or (v.ndim == 3 and v.shape[-1] != 3) for v in stored.values()):
        raise InputError(path, f"rotations must be axis-angle vectors, 3 numbers per joint ({shapes})")
    flat = {k: v.reshape(len(v), int(np.prod(v.shape[1:]))) for k, v in stored.items()}  # 0 frames too
    if layout.root == "poses":
        root, body = flat["poses"][:, 0:3], flat["poses"][:, 3:66]
        ok = flat["poses"].shape[1] >= 66
    else:
        root, body = flat[layout.root], flat[layout.body]
        ok = root.shape[1] == 3 and body.shape[1] in (63, 69)
    if not ok:
        expected = "(N, >= 66)" if layout.root == "poses" else "(N, 3) and (N, 63 or 69)"
        raise InputError(path, f"{shapes}: expected {expected} axis-angle values")
    rate_key = next((k for k in ("mocap_framerate", "mocap_frame_rate", "fps") if k in data.files), None)
    fps = _rate(path, _scalar(path, data, rate_key)) if rate_key else options.fps
    if fps is None:
        raise InputError(path, "no frame rate in the file (mocap_framerate, mocap_frame_rate or fps) and no "
                               "fps in the source config")
    gender = _scalar(path, data, "gender") if "gender" in data.files else "neutral"
    gender = gender.decode() if isinstance(gender, bytes) else str(gender)
    params = SmplParams(transl=trans, global_orient=root, body_pose=body[:, :63].reshape(-1, 21, 3),
                        betas=_betas(path, data), gender=gender.strip().lower(),
                        up_axis=options.up_axis or layout.up_axis)
    return params, fps


def _rate(path: str, value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(path, f"the frame rate {value!r} is not a number") from None


def _scalar(path: str, data: np.lib.npyio.NpzFile, key: str) -> object:
    """The one value of ``data[key]`` (stored as a scalar or a one-element array)."""
    value = np.asarray(data[key])
    if value.size != 1:
        raise InputError(path, f"{key} holds {value.size} values (shape {value.shape}), expected one")
    return value.reshape(-1)[0].item()


def _betas(path: str, data: np.lib.npyio.NpzFile) -> np.ndarray | None:
    """Shape coefficients (B,): one row, or per-frame rows that are all the same."""
    if "betas" not in data.files:
        return None
    betas = float_array(path, data["betas"])
    if betas.ndim == 2 and len(betas) and np.allclose(betas, betas[0]):
        betas = betas[0]
    if betas.ndim != 1:
        raise InputError(path, f"betas have shape {betas.shape}: expected one row of shape coefficients "
                               "(per-frame betas must all be the same)")
    return betas


def resample_params(params: SmplParams, fps_in: float, fps_out: float) -> SmplParams:
    """Parameters at ``fps_out``: translations linearly, rotations as quaternions (nlerp)."""
    rot = np.concatenate([params.global_orient[:, None], params.body_pose], axis=1)
    rot = quat_to_rotvec(resample_quaternions(rotvec_to_quat(rot), fps_in, fps_out))
    return SmplParams(
        transl=resample_positions(params.transl, fps_in, fps_out), global_orient=rot[:, 0],
        body_pose=rot[:, 1:], betas=params.betas, gender=params.gender, up_axis=params.up_axis)


def pose_params(clip_id: str, path: str, params: SmplParams, source_fps: float, fps: float,
                options: ReadOptions) -> HumanMotion:
    """Canonical motion of parameters already at ``fps``, posed by the configured body model."""
    gender = params.gender if params.gender in ("male", "female") else "neutral"
    body = get_body_model(options.body_model, options.body_model_dir, gender)
    posed = body.pose(params)
    upright = check_up_axis(posed.joints, params.up_axis, "in the source's read options (read: {up_axis: ...})")
    if upright.severity == "refuse":
        raise InputError(path, upright.message)
    return validate_motion(HumanMotion(
        clip_id=clip_id, source_file=path, fps=fps, source_fps=source_fps, joints=posed.joints,
        mesh_points=posed.foot_points, global_rot=posed.global_rot, params=params,
        body_model=body.name, checks=(upright,),
    ))


def read_smpl_params_motion(path: Path, clip_id: str, options: ReadOptions) -> HumanMotion:
    """A PHUMA / Motion-X ``.npy``, or an AMASS-style or ``smplx``-named ``.npz`` file (see the
    module docstring), posed by ``options.body_model`` and checked for its up axis."""
    name = str(path)
    try:
        loaded = np.load(path, allow_pickle=False)
        if isinstance(loaded, np.lib.npyio.NpzFile):
            with loaded as data:
                params, fps = _params_from_npz(name, data, options)
        else:
            params, fps = _params_from_npy(name, float_array(name, loaded), options)
    except InputError:
        raise
    except (ValueError, OSError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
        raise InputError(name, f"not a readable array file ({type(exc).__name__}: {exc})") from exc
    fps = options.check_fps(name, fps)
    frames = params.transl.shape[0]
    if frames < 2:
        raise InputError(name, f"clip has {frames} frame(s) at {fps:g} Hz; at least 2 are needed")
    values = np.concatenate([params.transl, params.global_orient,
                             params.body_pose.reshape(frames, -1)], axis=1)
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        raise InputError(name, f"{bad.sum()} frame(s) with NaN/inf parameters (first at frame "
                               f"{np.flatnonzero(bad)[0]})")
    params = resample_params(params, fps, options.target_fps)
    return pose_params(clip_id, name, params, fps, options.target_fps, options)
