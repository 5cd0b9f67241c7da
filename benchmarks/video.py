"""Offscreen MP4 recording of an episode (MuJoCo's renderer; set MUJOCO_GL=egl on headless machines)."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np


class VideoRecorder:
    """Renders a camera that follows the trunk at ``fps`` frames per simulated second, and keeps as
    a poster (``<video>.png``) the frame where the tray is lowest (passing under the lintel)."""

    def __init__(self, model: mujoco.MjModel, path: str | Path, fps: int = 30, width: int = 960, height: int = 544) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        import imageio.v2 as imageio

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
        self.camera.distance, self.camera.azimuth, self.camera.elevation = 2.2, 35.0, -20.0
        self.period = 1.0 / fps
        self.next_t = 0.0
        self.writer = imageio.get_writer(str(self.path), fps=fps, codec="libx264", quality=7, macro_block_size=8)
        self.last_frame: np.ndarray | None = None
        self.poster: np.ndarray | None = None
        self._poster_z = np.inf
        self._tray = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tray_top")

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
            import imageio.v2 as imageio

            imageio.imwrite(str(self.path.with_suffix(".png")), self.poster)
