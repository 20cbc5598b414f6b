"""The drive in the MuJoCo viewer: paced to the wall clock, with the plan drawn in.

:func:`drive_in_viewer` opens ``mujoco.viewer.launch_passive`` on a copy of the
simulation's data and runs :meth:`DriveSession.advance
<walker.frontends.drive.session.DriveSession.advance>` once per control period of
wall-clock time. The viewer shows a copy (``mj_copyData`` before each frame), so
nothing done in the window (a mouse perturbation, the viewer's own reset) reaches
the simulation: the drive is exactly its recorded commands and pushes.

Drawn into ``handle.user_scn`` beyond the robot: the next three planned footsteps
(blue left, orange right), the planned ZMP (green) and the measured ZMP (red), the
CoM (yellow, with a line down to a disc on the ground) and the measured support polygon
(white), and a magenta arrow into the body a push acts on, 1 mm a newton. The measured
ZMP is a disc with a post, seen past the feet. The text overlay (:mod:`.overlay`) gives
the command, the ZMP error, the support phase and the real-time factor, and says when
the loop falls behind.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from walker.control.episode import Push
from walker.control.records import EndReason
from walker.frontends.drive.events import EventSource
from walker.frontends.drive.overlay import Pacing, help_text, status_text
from walker.frontends.drive.session import DriveSession, TakeSummary
from walker.logs.episode_log import measured_support_polygon

FRAME_S = 1.0 / 60.0
"""Wall-clock time between two viewer frames, s."""
BEHIND_S = 0.1
"""Lagging the wall clock by more than this gives up catching up and says so, s."""
WINDOW_S = 1.0
"""The real-time factor is measured over this much wall-clock time, s."""
STEPS_SHOWN = 3
"""Planned footsteps drawn ahead."""

_RGBA = {
    "left": (0.25, 0.55, 1.0, 0.55),
    "right": (1.0, 0.55, 0.2, 0.55),
    "zmp_planned": (0.1, 0.9, 0.2, 1.0),
    "zmp_measured": (1.0, 0.1, 0.1, 1.0),
    "com": (1.0, 0.9, 0.1, 1.0),
    "polygon": (1.0, 1.0, 1.0, 1.0),
    "push": (1.0, 0.0, 1.0, 1.0),
}


class _Scene:
    """Adds marker geoms to a viewer's ``user_scn``."""

    def __init__(self, scene: mujoco.MjvScene) -> None:
        self.scene = scene
        scene.ngeom = 0

    def _next(self) -> mujoco.MjvGeom | None:
        if self.scene.ngeom >= self.scene.maxgeom:
            return None
        geom = self.scene.geoms[self.scene.ngeom]
        self.scene.ngeom += 1
        return geom

    def add(
        self,
        kind: int,
        size: tuple[float, float, float],
        pos: np.ndarray,
        rgba: tuple[float, ...],
        yaw_rad: float = 0.0,
    ) -> None:
        geom = self._next()
        if geom is None:
            return
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
        mat = np.array([c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0])
        mujoco.mjv_initGeom(
            geom,
            kind,
            np.array(size),
            np.asarray(pos, float),
            mat,
            np.array(rgba, dtype=np.float32),
        )

    def arrow(self, a: np.ndarray, b: np.ndarray, rgba: tuple[float, ...]) -> None:
        geom = self._next()
        if geom is None:
            return
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3),
                            np.eye(3).ravel(), np.array(rgba, dtype=np.float32))  # fmt: skip
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.02, a, b)

    def line(self, a: np.ndarray, b: np.ndarray, rgba: tuple[float, ...], width: float) -> None:
        geom = self._next()
        if geom is None:
            return
        mujoco.mjv_initGeom(
            geom,
            mujoco.mjtGeom.mjGEOM_LINE,
            np.zeros(3),
            np.zeros(3),
            np.eye(3).ravel(),
            np.array(rgba, dtype=np.float32),
        )
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, width, a, b)


def active_pushes(session: DriveSession) -> list[Push]:
    """The pushes acting now (a drive's pushes last a fraction of a second)."""
    t_s = session.sim.time_s
    return [p for p in session.episode.pushes if p.t_s <= t_s < p.t_s + p.duration_s]


def draw_markers(scene: mujoco.MjvScene, session: DriveSession) -> None:
    """The next footsteps, the planned and measured ZMP, the CoM and the support polygon."""
    markers = _Scene(scene)
    record = session.last_record
    sim = session.sim
    length_m, width_m = session.robot.sole_size_m
    t_s = sim.time_s
    upcoming = [p for p in sim.planner.pattern.schedule.steps if p.t_touchdown_s > t_s]
    for planned in upcoming[:STEPS_SHOWN]:
        step = planned.step
        markers.add(
            mujoco.mjtGeom.mjGEOM_BOX,
            (0.5 * length_m, 0.5 * width_m, 0.002),
            np.array([step.x_m, step.y_m, 0.003]),
            _RGBA[step.side],
            step.yaw_rad,
        )
    if record is None:
        return
    sphere = mujoco.mjtGeom.mjGEOM_SPHERE
    zmp = record.zmp_planned_xy
    markers.add(sphere, (0.022, 0, 0), np.array([zmp[0], zmp[1], 0.01]), _RGBA["zmp_planned"])
    measured = record.zmp_measured_xy
    if measured is not None:  # a disc on the floor and a short post: seen past the feet
        point = np.array([measured[0], measured[1], 0.0])
        markers.add(mujoco.mjtGeom.mjGEOM_CYLINDER, (0.03, 0.002, 0), point + [0, 0, 0.008],
                    _RGBA["zmp_measured"])  # fmt: skip
        markers.line(point, point + [0, 0, 0.12], _RGBA["zmp_measured"], 4.0)
    for push in active_pushes(session):
        # An arrow into the pushed body, its length 1 mm a newton (10 cm for 100 N).
        body = sim.data.xpos[session.robot.model.body(push.body).id]
        force = np.asarray(push.force_n, float)
        markers.arrow(body - 1e-3 * force, body, _RGBA["push"])
    com = record.p_world_com
    markers.add(sphere, (0.035, 0, 0), com, _RGBA["com"])
    # The CoM is inside the body: its ground projection, a disc, is what one sees.
    ground = np.array([com[0], com[1], 0.006])
    markers.add(mujoco.mjtGeom.mjGEOM_CYLINDER, (0.03, 0.001, 0), ground, _RGBA["com"])
    markers.line(com, ground, _RGBA["com"], 2.0)
    polygon = np.asarray(measured_support_polygon(record, session.robot.sole_size_m), float)
    for i in range(len(polygon)):
        a, b = polygon[i], polygon[(i + 1) % len(polygon)]
        markers.line(
            np.array([a[0], a[1], 0.004]), np.array([b[0], b[1], 0.004]), _RGBA["polygon"], 3.0
        )


class _Pacer:
    """The wall-clock pacing: when the next period is due, and the real-time factor."""

    def __init__(self, dt_s: float) -> None:
        self.dt_s = dt_s
        self.start = time.perf_counter()
        self.ticks = 0
        self.compute_s: deque[float] = deque(maxlen=200)
        self.history: deque[tuple[float, float]] = deque()  # (wall, simulated) samples
        self.last_behind = -math.inf

    def due(self, now: float) -> bool:
        return now >= self.start + self.ticks * self.dt_s

    def stepped(self, now: float, compute_s: float, sim_time_s: float) -> None:
        self.ticks += 1
        self.compute_s.append(compute_s)
        lag = now - (self.start + self.ticks * self.dt_s)
        if lag > BEHIND_S:
            # Too slow to catch up: re-anchor the clock, and say so for a while.
            self.start = now - self.ticks * self.dt_s
            self.last_behind = now
        self.history.append((now, sim_time_s))
        while self.history and now - self.history[0][0] > WINDOW_S:
            self.history.popleft()

    def pacing(self, now: float) -> Pacing:
        loop = self.dt_s / float(np.mean(self.compute_s)) if self.compute_s else math.nan
        rtf = math.nan
        if len(self.history) >= 2:
            (w0, s0), (w1, s1) = self.history[0], self.history[-1]
            rtf = (s1 - s0) / (w1 - w0) if w1 > w0 else math.nan
        return Pacing(rtf, loop, now - self.last_behind < WINDOW_S)


class _TextPusher:
    """Hands the overlay text to the viewer from a thread of its own.

    ``Handle.set_texts`` waits for the viewer's thread to draw a frame (about 0.1 s
    with Mesa's software GL); the loop only leaves the newest text in a one-slot
    mailbox and never waits.
    """

    def __init__(self, handle: mujoco.viewer.Handle) -> None:
        self.handle = handle
        self._texts: list[tuple[int, int, str, str]] | None = None
        self._ready = threading.Condition()
        self._stop = False
        self.thread = threading.Thread(target=self._run, name="walker-drive-texts", daemon=True)
        self.thread.start()

    def put(self, texts: list[tuple[int, int, str, str]]) -> None:
        with self._ready:
            self._texts = texts
            self._ready.notify()

    def _run(self) -> None:
        while True:
            with self._ready:
                while self._texts is None and not self._stop:
                    self._ready.wait()
                if self._stop:
                    return
                texts, self._texts = self._texts, None
            self.handle.set_texts(texts)

    def close(self) -> None:
        with self._ready:
            self._stop = True
            self._ready.notify()
        self.thread.join(timeout=5.0)


def drive_in_viewer(
    session: DriveSession,
    source: EventSource,
    key_callback: Callable[[int], None],
    *,
    duration_s: float | None = None,
    screenshot: Path | None = None,
    gamepad: bool = False,
    interrupted: Callable[[], EndReason | None] = lambda: None,
) -> list[TakeSummary]:
    """Drive in the MuJoCo viewer until its window closes, a signal, or ``duration_s``.

    Between two frames (60 per second) the loop steps every control period that the
    wall clock has reached; a loop more than :data:`BEHIND_S` late stops catching up,
    and the overlay says it is behind real time.

    Args:
        session: The drive.
        source: The events (the keyboard, and the gamepad or a script).
        key_callback: The viewer's key callback (the keyboard source's).
        duration_s: Wall-clock time to drive, s (``None``: until the window closes).
        screenshot: Write the screen as a PNG before closing (needs ``xwd``).
        gamepad: Also list the gamepad's controls in the on-screen help.
        interrupted: Polled every period; a reason (SIGINT, SIGTERM) ends the drive.

    Returns:
        Every take's summary, after :meth:`DriveSession.close`.
    """
    import mujoco.viewer

    model = session.robot.model
    shown = mujoco.MjData(model)
    mujoco.mj_copyData(shown, model, session.sim.data)
    handle = mujoco.viewer.launch_passive(
        model, shown, key_callback=key_callback, show_left_ui=False, show_right_ui=False
    )
    with handle.lock():
        handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        handle.cam.trackbodyid = session.robot.pelvis_body
        handle.cam.distance, handle.cam.elevation, handle.cam.azimuth = 3.0, -18.0, 135.0
    texts = _TextPusher(handle)
    pacer = _Pacer(session.sim.control_dt_s)
    reason = EndReason.CLOSED
    begin = next_frame = time.perf_counter()
    try:
        while handle.is_running() and not session.quit_requested:
            signal_reason = interrupted()
            if signal_reason is not None:
                reason = signal_reason
                break
            now = time.perf_counter()
            if duration_s is not None and now - begin >= duration_s:
                break
            # Every period due, up to the next frame: frames never starve the loop's
            # pace, nor the loop the frames.
            while pacer.due(now) and now <= next_frame:
                take = session.take
                session.advance(source.poll(pacer.ticks))
                after = time.perf_counter()
                if session.take != take:  # a reset: a new simulation, a fresh clock
                    pacer = _Pacer(session.sim.control_dt_s)
                else:
                    pacer.stepped(after, after - now, session.sim.time_s)
                now = after
            if now >= next_frame:
                _frame(handle, texts, shown, session, pacer.pacing(now), gamepad)
                next_frame = now + FRAME_S
            wait = min(next_frame, pacer.start + pacer.ticks * pacer.dt_s) - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
        if screenshot is not None and handle.is_running():
            from walker.frontends.drive.screenshot import grab_screen

            _frame(handle, texts, shown, session, pacer.pacing(time.perf_counter()), gamepad)
            time.sleep(1.0)  # the viewer's thread draws the last frame and its text
            grab_screen(screenshot)
    except BaseException as exc:
        session.close(EndReason.ERROR, " ".join(str(exc).split()) or type(exc).__name__)
        _close(handle, texts)
        raise
    takes = session.close(reason)
    _close(handle, texts)
    return takes


def _close(handle: mujoco.viewer.Handle, texts: _TextPusher) -> None:
    """Close the window, and wait for the viewer's thread to end: a process that exits
    while it still renders crashes in GLFW."""
    texts.close()
    handle.close()
    for thread in threading.enumerate():
        if thread.name.endswith("(_launch_internal)"):
            thread.join(timeout=5.0)


def _frame(
    handle: mujoco.viewer.Handle,
    texts: _TextPusher,
    shown: mujoco.MjData,
    session: DriveSession,
    pacing: Pacing,
    gamepad: bool,
) -> None:
    """Copy the state into the viewer's data, draw the markers and the text, sync."""
    model = session.robot.model
    with handle.lock():
        mujoco.mj_copyData(shown, model, session.sim.data)
        scene = handle.user_scn
        if scene is not None:
            draw_markers(scene, session)
    font = int(mujoco.mjtFontScale.mjFONTSCALE_150)
    grid = mujoco.mjtGridPos
    left, right = status_text(session, pacing)
    overlay = [(font, int(grid.mjGRID_TOPLEFT), left, right)]
    if session.show_help:
        keys, meaning = help_text(gamepad)
        small = int(mujoco.mjtFontScale.mjFONTSCALE_100)
        overlay.append((small, int(grid.mjGRID_BOTTOMLEFT), keys, meaning))
    texts.put(overlay)
    handle.sync()
