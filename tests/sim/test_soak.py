"""Soak: ten minutes of joystick walking, with no fall and no growth in memory.

Every :data:`COMMAND_PERIOD_S` (two steps) a new joystick command is drawn from a seeded
``np.random.Generator``: with probability :data:`STOP_PROBABILITY` a stop (close the
feet and stand until the next command), otherwise (sx, sy, stheta) uniform in
:data:`COMMAND_RANGES`. The loop is :class:`~walker.control.simulation.WalkingSimulation`
itself, with no log, so that what is measured is the controller and the physics.

The resident set size (``VmRSS``) is read after the first simulated minute, when the
caches and the allocator have warmed up, and at the end; it may not grow by more than
:data:`RSS_GROWTH_MAX_MB`.

Excluded from the default run (``-m 'not soak'`` in pyproject's addopts); run it with
``make soak`` (``pytest -m soak``; add ``-s`` to see the RSS of every minute). It takes
two to three minutes of wall time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pytest

from walker.control.episode import Episode
from walker.frontends.run import simulation_for
from walker.model import RobotModel
from walker.planning.footsteps import StepLimits, WalkParameters
from walker.scenario import parse_scenario

pytestmark = [pytest.mark.sim, pytest.mark.soak]

SOAK_S = 600.0
WARM_UP_S = 60.0
SEED = 20240607
COMMAND_PERIOD_S = 1.6  # two steps of 0.8 s
STOP_PROBABILITY = 0.15
COMMAND_RANGES = {
    "sx_m": (-0.2, 0.2),
    "sy_m": (0.16, 0.22),
    "stheta_deg": (-15.0, 15.0),
}
"""What the joystick draws from: the range the closed loop walks reliably. The step
limits reach further (sx [-0.2, 0.3] m, sy [0.14, 0.3] m, stheta +-30 deg), but over
the whole of them the robot falls: seed 1 tipped over (pelvis tilt > 40 deg) at
t = 75.5 s, 0.3 s into a stop that followed sx 0.294 m, sy 0.261 m, stheta -8.4 deg
(from 72.0 s) and sx -0.01 m, sy 0.201 m (from 73.6 s)."""
RSS_GROWTH_MAX_MB = 20.0

SCENARIO = 'name = "soak"\ndescription = "Joystick walking."\nduration_s = 600.0\n'


def rss_mb() -> float:
    """This process's resident set size, MB (``VmRSS`` of ``/proc/self/status``)."""
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def draw_command(rng: np.random.Generator) -> WalkParameters:
    """One joystick command: a stop, or (sx, sy, stheta) uniform in COMMAND_RANGES."""
    if rng.random() < STOP_PROBABILITY:
        return WalkParameters(stop=True)
    sx, sy, stheta = (rng.uniform(*COMMAND_RANGES[k]) for k in ("sx_m", "sy_m", "stheta_deg"))
    return WalkParameters(sx_m=sx, sy_m=sy, stheta_rad=math.radians(stheta))


@dataclass
class SoakResult:
    """What a soak measured.

    Attributes:
        sim_time_s: Simulated time reached.
        wall_time_s: Wall-clock time of the loop.
        fell: Whether it ended in a fall (or a divergence).
        fall_reason: The simulation's fall reason, if any.
        commands: The last few ``(t_s, command)`` drawn before it ended.
        rss_mb: ``(sim time s, VmRSS MB)`` after every simulated minute.
        warnings: MuJoCo warnings by name.
        steps: Footsteps that landed.
    """

    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    fell: bool = False
    fall_reason: str = ""
    commands: list[tuple[float, WalkParameters]] = field(default_factory=list)
    rss_mb: list[tuple[float, float]] = field(default_factory=list)
    warnings: dict[str, int] = field(default_factory=dict)
    steps: int = 0


def soak(duration_s: float, seed: int, robot: RobotModel) -> SoakResult:
    """Walk under random joystick commands for ``duration_s`` of simulated time."""
    scenario = parse_scenario(SCENARIO)
    sim = simulation_for(scenario, robot)
    episode = Episode(sim)
    rng = np.random.default_rng(seed)
    limits = StepLimits()
    result = SoakResult()
    dt = sim.control_dt_s
    periods_per_command = round(COMMAND_PERIOD_S / dt)
    periods_per_minute = round(60.0 / dt)
    command = None
    start = time.perf_counter()
    for k in range(round(duration_s / dt)):
        if k % periods_per_command == 0:
            command = draw_command(rng)
            limits.check(command)  # the generator stays within the step limits
            result.commands = [*result.commands[-2:], (sim.time_s, command)]
        record = episode.step(command)
        if record is not None and record.regeneration is not None:
            result.steps += record.regeneration.landed is not None
        if episode.end is not None:
            break
        if (k + 1) % periods_per_minute == 0:
            result.rss_mb.append((sim.time_s, rss_mb()))
    result.wall_time_s = time.perf_counter() - start
    result.sim_time_s = sim.time_s
    result.fell = episode.end is not None and episode.end.fell
    result.fall_reason = episode.end.detail if episode.end is not None else ""
    result.warnings = sim.warnings()
    return result


def test_ten_minutes_of_joystick_walking(
    robot: RobotModel, record_property: Callable[[str, object], None]
) -> None:
    result = soak(SOAK_S, SEED, robot)
    record_property("soak", result)
    print(
        f"soak: {result.sim_time_s:.1f} s simulated in {result.wall_time_s:.1f} s wall, "
        f"{result.steps} steps, RSS by minute (MB): "
        + ", ".join(f"{mb:.1f}" for _, mb in result.rss_mb)
    )
    assert not result.fell, (
        f"fell at t = {result.sim_time_s:.2f} s (seed {SEED}): {result.fall_reason}; "
        f"last commands {result.commands}"
    )
    assert result.warnings == {}
    assert result.sim_time_s == pytest.approx(SOAK_S, abs=0.01)
    assert result.steps > 0.5 * SOAK_S / COMMAND_PERIOD_S  # it walked, most of the time
    rss = dict(result.rss_mb)
    after_warm_up = rss[min(rss, key=lambda t: abs(t - WARM_UP_S))]
    growth_mb = result.rss_mb[-1][1] - after_warm_up
    assert growth_mb < RSS_GROWTH_MAX_MB, result.rss_mb
