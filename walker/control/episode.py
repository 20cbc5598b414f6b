"""One episode of walking: commands and pushes in, control periods out, and its end.

Every driver (``walker run``, the gym env, the bench, sweeps) steps the simulation
through :class:`Episode`, so pushes, the end conditions and what is reported to a
recorder (the MCAP log, a video, a tally) are the same everywhere:

* a new command is reported when it changes; a push is applied through
  :meth:`WalkingSimulation.apply_force` while it is active, reported when it starts;
* a period whose state is not finite ends the episode as a divergence (it is not
  reported), as does any MuJoCo warning (MuJoCo then resets the state);
* a fall (pelvis down or tilted) ends it after the period is reported.

:func:`run_episode` is the loop over a whole command timeline.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np

from walker.control.records import ControlPeriod, EndReason, EpisodeEnd
from walker.control.simulation import WalkingSimulation
from walker.errors import FieldError
from walker.planning.footsteps import WalkParameters
from walker.validation import check_range, require

PUSH_FORCE_MAX_N = 2000.0
"""Largest push force a scenario may ask for (the norm), N."""


@dataclass(frozen=True)
class Push:
    """A constant external force on one body for a while (one ``[[push]]`` entry).

    Attributes:
        body: The MJCF body pushed (at its centre of mass).
        force_n: The force in the world frame, (x, y, z), N.
        t_s: When the push starts, s.
        duration_s: How long it lasts, s.
    """

    body: str
    force_n: tuple[float, float, float]
    t_s: float
    duration_s: float

    def __post_init__(self) -> None:
        require(bool(self.body), "body", "must be a non-empty body name")
        require(
            len(self.force_n) == 3 and all(math.isfinite(f) for f in self.force_n),
            "force_n",
            f"got {self.force_n}; must be 3 finite numbers [fx, fy, fz] in N",
        )
        check_range("force_n", self.force_norm_n, high=PUSH_FORCE_MAX_N, unit="N (norm)")
        check_range("t_s", self.t_s, 0.0, unit="s")
        check_range("duration_s", self.duration_s, 0.0, 2.0, low_open=True, unit="s")

    @property
    def force_norm_n(self) -> float:
        """Magnitude of the force, N."""
        return math.sqrt(sum(f * f for f in self.force_n))

    @property
    def impulse_ns(self) -> float:
        """Magnitude of the impulse, :math:`\\|F\\| \\Delta t`, in N s."""
        return self.force_norm_n * self.duration_s

    def active(self, t_s: float) -> bool:
        """Whether the push acts during the control period that starts at ``t_s``."""
        return self.t_s <= t_s + 1e-9 < self.t_s + self.duration_s


class EpisodeRecorder(Protocol):
    """What an episode reports, in time order (the MCAP log implements it)."""

    def command(self, t_s: float, command: WalkParameters | None) -> None:
        """The joystick changed (``None``: no command yet, stand)."""

    def push(self, t_s: float, push: Push) -> None:
        """A push started."""

    def period(self, record: ControlPeriod) -> None:
        """A control period was stepped."""

    def end(self, end: EpisodeEnd) -> None:
        """The episode ended."""


@contextmanager
def mujoco_warning_messages() -> Iterator[list[str]]:
    """Collect MuJoCo's warning texts while the block runs, instead of printing them.

    By default MuJoCo prints a warning to stderr and appends it to ``MUJOCO_LOG.TXT``
    in the current directory; an episode reports it in its ``divergence`` end instead.
    The handler is process-wide, so the previous one is restored afterwards.
    """
    messages: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda text: messages.append(" ".join(str(text).split())))
    try:
        yield messages
    finally:
        mujoco.set_mju_user_warning(previous)


_NO_COMMAND_YET = object()


class Episode:
    """Steps a simulation one control period at a time and decides when it ends.

    Args:
        sim: The simulation, at the start of the episode.
        pushes: The pushes to apply.
        recorders: Told of every command change, push, period and the end.

    Raises:
        FieldError: A push names a body the model lacks (key ``push[i].body``).
    """

    def __init__(
        self,
        sim: WalkingSimulation,
        pushes: Sequence[Push] = (),
        recorders: Sequence[EpisodeRecorder] = (),
    ) -> None:
        self.sim = sim
        self.pushes = tuple(pushes)
        self.recorders = list(recorders)
        self.push_bodies = [self._body_of(i, push) for i, push in enumerate(self.pushes)]
        self._pushing = [False] * len(self.pushes)
        self._last_command: object = _NO_COMMAND_YET
        self.end: EpisodeEnd | None = None
        self.warning_messages: list[str] = []

    def _body_of(self, index: int, push: Push) -> int:
        body_id = mujoco.mj_name2id(self.sim.model, mujoco.mjtObj.mjOBJ_BODY, push.body)
        if body_id < 0:
            raise FieldError(f"push[{index}].body", f"no body {push.body!r} in the model")
        return body_id

    def add_push(self, push: Push) -> None:
        """Add a push while the episode runs (a live drive's push key).

        It acts from the first period that starts at or after ``push.t_s``, exactly as
        if it had been given to the constructor.

        Raises:
            FieldError: The push names a body the model lacks.
        """
        body_id = self._body_of(len(self.pushes), push)
        self.pushes = (*self.pushes, push)
        self.push_bodies.append(body_id)
        self._pushing.append(False)

    def step(self, command: WalkParameters | None) -> ControlPeriod | None:
        """One control period under ``command``.

        Returns:
            The period's record, or ``None`` when its state was not finite (the
            episode has then ended).
        """
        sim = self.sim
        t = sim.time_s
        if command != self._last_command:
            for r in self.recorders:
                r.command(t, command)
            self._last_command = command
        self._apply_pushes(t)
        record = sim.step(command)
        if (
            not (np.isfinite(sim.data.qpos).all() and np.isfinite(sim.data.qvel).all())
            or not record.is_finite()
        ):
            self._finish(EndReason.DIVERGENCE, t, "the state became NaN")
            return None
        for r in self.recorders:
            r.period(record)
        warnings = sim.warnings()
        if warnings:
            detail = ", ".join(f"{name} x{count}" for name, count in warnings.items())
            if self.warning_messages:
                detail += f" ({self.warning_messages[0]})"
            # MuJoCo resets a simulation whose state blew up, its clock included: the
            # episode ended one control period after this period's start.
            self._finish(EndReason.DIVERGENCE, t + sim.control_dt_s, f"MuJoCo warnings: {detail}")
            return record
        ended = sim.check_fall()  # the state was found finite above
        if ended is not None:
            self._finish(ended[0], sim.time_s, ended[1])
        return record

    def _apply_pushes(self, t: float) -> None:
        """Hold the forces of the pushes active at ``t``; pushes on one body add."""
        forces = {body: np.zeros(3) for body in self.push_bodies}
        for i, (push, body) in enumerate(zip(self.pushes, self.push_bodies, strict=True)):
            active = push.active(t)
            if active and not self._pushing[i]:
                for r in self.recorders:
                    r.push(t, push)
            if active:
                forces[body] += push.force_n
            self._pushing[i] = active
        for body, force in forces.items():
            self.sim.apply_force(body, force)

    def _finish(self, reason: EndReason, t_s: float, detail: str = "") -> EpisodeEnd:
        if self.end is None:
            self.end = EpisodeEnd(reason, t_s, detail)
            for r in self.recorders:
                r.end(self.end)
        return self.end

    def finish(self, reason: EndReason, detail: str = "") -> EpisodeEnd:
        """End the episode now (completed, interrupted, closed or errored); idempotent."""
        return self._finish(reason, self.sim.time_s, detail)


def run_episode(
    episode: Episode,
    command_at: Callable[[float], WalkParameters | None],
    duration_s: float,
    interrupted: Callable[[], EndReason | None] = lambda: None,
) -> EpisodeEnd:
    """Step an episode through a command timeline until its duration or its end.

    Args:
        episode: The episode, at its start.
        command_at: The joystick at a time (``walker.scenario.command_at``).
        duration_s: Simulated time to run, s.
        interrupted: Polled before every period; a reason (SIGINT, SIGTERM) ends it.

    Returns:
        How it ended. An exception from the loop ends the episode as an error (the
        recorders hear of it) and is re-raised.
    """
    sim = episode.sim
    n_periods = int(math.ceil(duration_s / sim.control_dt_s - 1e-9))
    with mujoco_warning_messages() as messages:
        episode.warning_messages = messages
        try:
            for _ in range(n_periods):
                reason = interrupted()
                if reason is not None:
                    return episode.finish(reason)
                episode.step(command_at(sim.time_s))
                if episode.end is not None:
                    return episode.end
        except BaseException as exc:
            message = " ".join(str(exc).split()) or type(exc).__name__
            episode.finish(EndReason.ERROR, message)
            raise
    return episode.finish(EndReason.COMPLETED)
