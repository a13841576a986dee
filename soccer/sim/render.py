"""Images of a world from above, by MuJoCo's offscreen renderer (headless: start Python with
MUJOCO_GL=egl, or MUJOCO_GL=osmesa where there is no EGL)."""

from __future__ import annotations

import mujoco
import numpy as np

from .world import World


class TopView:
    """RGB images (height, width, 3) of `world` seen from straight above its centre, the whole field in
    view. The world's model is only read: the image is made from a copy of its state."""

    def __init__(self, world: World, width: int = 480, height: int = 320) -> None:
        limit = world.model.vis.global_
        if not (16 <= width <= limit.offwidth and 16 <= height <= limit.offheight):
            raise ValueError(
                f"a top view must be 16-{limit.offwidth} x 16-{limit.offheight} pixels, got {width} x {height}"
            )
        try:
            self.renderer = mujoco.Renderer(world.model, height, width)
        except Exception as e:  # no OpenGL context: which one depends on MUJOCO_GL, read at import
            raise RuntimeError(
                f"MuJoCo's offscreen renderer cannot start ({e}); without a display start Python with "
                "MUJOCO_GL=egl (EGL of a GPU driver or of Mesa) or MUJOCO_GL=osmesa"
            ) from None
        self.world = world
        self.data = mujoco.MjData(world.model)
        f = world.config.field
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.lookat[:] = (0.0, 0.0, 0.0)
        self.camera.elevation, self.camera.azimuth = -90.0, 90.0
        aspect = width / height
        half = max(f.half_length + f.border, (f.half_width + f.border) * aspect)
        fovy = float(world.model.vis.global_.fovy)
        self.camera.distance = half / aspect / np.tan(np.radians(fovy) / 2) * 1.05

    def render(self) -> np.ndarray:
        """The world as it is now."""
        self.data.qpos[:] = self.world.data.qpos
        mujoco.mj_forward(self.world.model, self.data)
        self.renderer.update_scene(self.data, camera=self.camera)
        return self.renderer.render()

    def close(self) -> None:
        self.renderer.close()
