"""``walker run --video``: offscreen frames of the run, tracking the pelvis."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from walker.control.episode import Push
from walker.control.records import ControlPeriod, EpisodeEnd
from walker.errors import WalkerError
from walker.model import RobotModel
from walker.planning.footsteps import WalkParameters

VIDEO_FPS = 30
VIDEO_SIZE = (480, 640)  # height, width in pixels
VIDEO_CAMERA = {"distance": 2.5, "azimuth": 140.0, "elevation": -15.0}
VIDEO_DEPENDENCY_MESSAGE = (
    "--video needs the video extra (imageio-ffmpeg's bundled ffmpeg): pip install 'walker[video]'"
)

_GL_ERRORS = (mujoco.FatalError, RuntimeError, ImportError, AttributeError, OSError)
"""What creating an offscreen context raises without a usable GL: MuJoCo's own error,
or PyOpenGL's when ``MUJOCO_GL`` names a backend whose library is missing."""


class VideoRecorder:
    """An :class:`~walker.control.episode.EpisodeRecorder` that renders an MP4.

    A frame is rendered at :data:`VIDEO_FPS` of simulated time, after the period that
    reaches the frame's time.

    Args:
        path: The ``.mp4`` to write.
        robot: The model.
        data: The simulation's data.

    Raises:
        WalkerError: imageio or its ffmpeg backend is missing, or there is no GL.
    """

    def __init__(self, path: Path, robot: RobotModel, data: mujoco.MjData) -> None:
        try:
            import imageio.v2 as imageio
            import imageio_ffmpeg  # noqa: F401  (the writer's backend)
        except ImportError as exc:
            raise WalkerError(VIDEO_DEPENDENCY_MESSAGE) from exc
        self.robot = robot
        self.data = data
        height, width = VIDEO_SIZE
        try:
            self.renderer = mujoco.Renderer(robot.model, height, width)
        except _GL_ERRORS as exc:
            raise WalkerError(_gl_message(exc)) from exc
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = VIDEO_CAMERA["distance"]
        self.camera.azimuth = VIDEO_CAMERA["azimuth"]
        self.camera.elevation = VIDEO_CAMERA["elevation"]
        self.writer = imageio.get_writer(str(path), fps=VIDEO_FPS, codec="libx264", quality=7)
        self.next_frame_s = 0.0
        self.frames = 0

    def command(self, t_s: float, command: WalkParameters | None) -> None:
        """Nothing to draw."""

    def push(self, t_s: float, push: Push) -> None:
        """Nothing to draw."""

    def period(self, record: ControlPeriod) -> None:
        """Render a frame if simulated time has reached the next frame time."""
        if record.t_s + 1e-9 < self.next_frame_s:
            return
        self.camera.lookat[:] = self.data.xpos[self.robot.pelvis_body]
        self.renderer.update_scene(self.data, camera=self.camera)
        _add_zmp_markers(self.renderer.scene, record)
        self.writer.append_data(_stamped(self.renderer.render(), record.t_s))
        self.frames += 1
        self.next_frame_s = self.frames / VIDEO_FPS

    def end(self, end: EpisodeEnd) -> None:
        """Nothing to draw."""

    def close(self) -> None:
        """Finish the file and free the GL context."""
        try:
            self.writer.close()
        finally:
            self.renderer.close()


def _add_zmp_markers(scene: mujoco.MjvScene, record: ControlPeriod) -> None:
    """The planned ZMP (green) and the measured one (red): a disc on the floor and a
    post above it, seen between and past the feet."""
    points = [(record.zmp_planned_xy, (0.1, 0.9, 0.2, 1.0))]
    if record.zmp_measured_xy is not None:
        points.append((record.zmp_measured_xy, (1.0, 0.1, 0.1, 1.0)))
    for xy, rgba in points:
        if scene.ngeom + 2 > scene.maxgeom:
            return
        color = np.array(rgba, dtype=np.float32)
        base = np.array([xy[0], xy[1], 0.004])
        disc, post = scene.geoms[scene.ngeom], scene.geoms[scene.ngeom + 1]
        mujoco.mjv_initGeom(disc, mujoco.mjtGeom.mjGEOM_CYLINDER, np.array([0.03, 0.002, 0.0]),
                            base, np.eye(3).ravel(), color)  # fmt: skip
        mujoco.mjv_initGeom(post, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3),
                            np.eye(3).ravel(), color)  # fmt: skip
        mujoco.mjv_connector(post, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.008, base, base + [0, 0, 0.6])
        scene.ngeom += 2


def _stamped(frame: np.ndarray, t_s: float) -> np.ndarray:
    """The frame with its simulated time written in its top left corner."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    text = f"t = {t_s:6.2f} s   ZMP planned (green), measured (red)"
    draw.rectangle((4, 4, 12 + 6 * len(text), 22), fill=(0, 0, 0))
    draw.text((8, 8), text, fill=(255, 255, 255))
    return np.asarray(image)


def _gl_message(exc: Exception) -> str:
    message = " ".join(str(exc).split())
    return f"--video cannot render offscreen ({message}); set MUJOCO_GL=egl or MUJOCO_GL=osmesa"
