"""Rendered previews: GIFs of robot motions with MuJoCo's offscreen renderer.

Rendering needs an OpenGL backend for offscreen contexts: EGL (``MUJOCO_GL=egl``, the default
here; Mesa's software EGL works without a GPU) or OSMesa (``MUJOCO_GL=osmesa``). Set ``MUJOCO_GL``
before MuJoCo is first imported. :func:`gl_status` says whether rendering works and, if not, why.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from pipeline.io.parquet import atomic_write_bytes

os.environ.setdefault("MUJOCO_GL", "egl")


def gl_status() -> tuple[bool, str]:
    """(whether an offscreen OpenGL context can render, the backend or the reason it cannot)."""
    backend = os.environ.get("MUJOCO_GL", "")
    try:
        import mujoco

        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='.1'/></worldbody></mujoco>")
        renderer = mujoco.Renderer(model, 8, 8)
        renderer.update_scene(mujoco.MjData(model))
        renderer.render()
        renderer.close()
    except Exception as error:  # every failure of a missing or broken GL stack lands here
        return False, f"no offscreen OpenGL with MUJOCO_GL={backend or '(unset)'}: {type(error).__name__}: {error}"
    return True, backend


def _scene_model(mjcf: str | Path):
    import mujoco

    spec = mujoco.MjSpec.from_file(str(mjcf))
    if not any(g.type == mujoco.mjtGeom.mjGEOM_PLANE for g in spec.worldbody.geoms):
        spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05],
                                rgba=[0.75, 0.78, 0.8, 1.0])
    spec.worldbody.add_light(pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    return spec.compile()


def render_frames(mjcf: str | Path, qpos: np.ndarray, fps: float, out_fps: float = 10.0,
                  size: tuple[int, int] = (240, 180)) -> list[np.ndarray]:
    """RGB frames (H, W, 3) of the robot in ``mjcf`` following ``qpos`` (T, nq: root position,
    root quaternion wxyz, joint angles) at ``fps``, sampled at ``out_fps``, seen from the side by
    a camera that follows the pelvis."""
    import mujoco

    model = _scene_model(mjcf)
    data = mujoco.MjData(model)
    width, height = size
    renderer = mujoco.Renderer(model, height, width)
    for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION, mujoco.mjtRndFlag.mjRND_SKYBOX):
        renderer.scene.flags[flag] = False  # software GL: several times faster without them
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance, camera.azimuth, camera.elevation = 3.0, 90.0, -15.0
    frames = []
    for t in np.arange(0.0, (len(qpos) - 1) / fps + 1e-9, 1.0 / out_fps):
        data.qpos[:] = qpos[min(int(round(t * fps)), len(qpos) - 1)]
        mujoco.mj_forward(model, data)
        camera.lookat[:] = [data.qpos[0], data.qpos[1], 0.8]
        renderer.update_scene(data, camera=camera)
        frames.append(renderer.render().copy())
    renderer.close()
    return frames


def write_gif(frames: list[np.ndarray], fps: float, path: str | Path) -> Path:
    """An endlessly looping GIF of ``frames`` at ``fps``, written atomically."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:],
                   duration=int(round(1000 / fps)), loop=0, optimize=False)
    atomic_write_bytes(path, buffer.getvalue())
    return Path(path)
