"""Offscreen MP4 recording of an episode (MuJoCo's renderer).

MuJoCo picks its OpenGL back end when it is first imported, from ``MUJOCO_GL``: the ``waiter``
command sets ``egl`` on a machine without a display before anything imports MuJoCo; a program of
your own sets it before its first ``import mujoco``. :func:`check_rendering` says in one line what
to set when rendering does not work. The video encoder is the ``video`` extra (imageio with ffmpeg).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from robots.scenes import Scene


class VideoRecorder:
    """Renders a camera that follows the trunk at ``fps`` frames per simulated second, and keeps as
    a poster (``<video>.png``) the frame where the tray is lowest (passing under the lintel)."""

    def __init__(self, scene: "Scene", path: str | Path, fps: int = 30, width: int = 960, height: int = 544) -> None:
        model = scene.model
        imageio = _imageio()

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = scene.trunk_body
        self.camera.distance, self.camera.azimuth, self.camera.elevation = 2.2, 35.0, -20.0
        self.period = 1.0 / fps
        self.next_t = 0.0
        self.writer = imageio.get_writer(str(self.path), fps=fps, codec="libx264", quality=7, macro_block_size=8)
        self.last_frame: np.ndarray | None = None
        self.poster: np.ndarray | None = None
        self._poster_z = np.inf
        self._tray = scene.tray_site

    def maybe_capture(self, t: float, data: mujoco.MjData) -> None:
        if t + 1e-9 < self.next_t:
            return
        self.next_t += self.period
        self.renderer.update_scene(data, self.camera)
        self.last_frame = self.renderer.render()
        self.writer.append_data(self.last_frame)
        z = float(data.site_xpos[self._tray][2])
        if z < self._poster_z - 1e-4:
            self._poster_z = z
            self.poster = self.last_frame.copy()

    def close(self) -> None:
        self.writer.close()
        self.renderer.close()
        if self.poster is not None:
            _imageio().imwrite(str(self.path.with_suffix(".png")), self.poster)


def _imageio():
    from robots.errors import WaiterError

    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        raise WaiterError("--video needs the video extra: pip install 'legged-waiter[video]'") from None
    return imageio


def check_rendering() -> None:
    """Raise a one-line error when MuJoCo cannot render offscreen here (and what to set), or the
    video extra is missing."""
    from robots.errors import WaiterError

    _imageio()
    try:
        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>")
        with mujoco.Renderer(model, height=16, width=16) as r:
            r.render()
    except Exception as exc:  # noqa: BLE001 - any GL failure means no offscreen rendering
        gl = os.environ.get("MUJOCO_GL", "(unset)")
        raise WaiterError(f"MuJoCo cannot render offscreen (MUJOCO_GL = {gl}: {type(exc).__name__}: {exc}); "
                          "set MUJOCO_GL=egl (or osmesa) before Python starts") from None
