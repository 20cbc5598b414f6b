"""``python -m walker.frontends.push_sweep``: the largest push each loop survives.

A 0.1 s force on the pelvis, its impulse stepped on a grid (2 N·s by default) from
10 N·s until two pushes in a row topple the robot; the figure reported is the largest
impulse up to which *every* push on the grid was survived (survival is not monotone in
the impulse near the limit, so a bisection would overstate it). Walking pushes come at
mid single support of the fourth step (0.15 m steps; that step stands on the left foot,
so ``+y`` pushes towards the support side and ``-y`` towards the swing foot); standing
pushes at 2 s. Each case runs with the stabilizer on and off. The README's push table
is this command's output.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass

import numpy as np

from walker.components.settings import StabilizerGains
from walker.control.episode import Episode, Push, run_episode
from walker.control.records import EndReason
from walker.control.simulation import WalkingSimulation
from walker.model import RobotModel
from walker.planning.config import WalkConfig
from walker.planning.footsteps import WalkParameters

PUSH_S = 0.1
WALK_PUSH_T_S = 3.75  # mid single support of the fourth step (steps start at 1.0 + 0.8 k s)
STAND_PUSH_T_S = 2.0
RECOVERY_S = 3.0
CASES: dict[str, tuple[int, float, bool]] = {
    # name: (world axis, sign, walking)
    "lateral_walking+y": (1, 1.0, True),
    "lateral_walking-y": (1, -1.0, True),
    "forward_walking": (0, 1.0, True),
    "backward_walking": (0, -1.0, True),
    "lateral_standing": (1, 1.0, False),
    "forward_standing": (0, 1.0, False),
}


@dataclass(frozen=True)
class SweepResult:
    """One case with one loop.

    Attributes:
        case: Key of :data:`CASES`.
        stabilizer: Closed loop (True) or open loop.
        survived_up_to_ns: Every push up to this impulse was survived, N s.
        survived_ns: All impulses survived on the grid, N s.
    """

    case: str
    stabilizer: bool
    survived_up_to_ns: float
    survived_ns: tuple[float, ...]


def survives(
    robot: RobotModel,
    case: str,
    stabilizer: bool,
    impulse_ns: float,
    gains: StabilizerGains | None = None,
) -> bool:
    """Whether the robot is still up ``RECOVERY_S`` after one push of ``impulse_ns``
    (closed loop with ``gains``, default walker's)."""
    axis, sign, walking = CASES[case]
    if gains is None or not stabilizer:
        gains = StabilizerGains(enabled=stabilizer)
    sim = WalkingSimulation(robot, WalkConfig(max_steps=12), gains)
    command = WalkParameters(0.15, sim.limits.stance_width_m, 0.0) if walking else None
    t_push = WALK_PUSH_T_S if walking else STAND_PUSH_T_S
    force = [0.0, 0.0, 0.0]
    force[axis] = sign * impulse_ns / PUSH_S
    push = Push(robot.pelvis_name, (force[0], force[1], force[2]), t_push, PUSH_S)
    end = run_episode(Episode(sim, [push]), lambda t: command, t_push + RECOVERY_S)
    return end.reason is EndReason.COMPLETED


def sweep(
    robot: RobotModel, case: str, stabilizer: bool, step_ns: float = 2.0, start_ns: float = 10.0
) -> SweepResult:
    """Push harder on the grid until two pushes in a row topple the robot."""
    grid = np.arange(start_ns, 80.0 + 1e-9, step_ns)
    outcomes: list[tuple[float, bool]] = []
    for impulse in grid:
        outcomes.append((float(impulse), survives(robot, case, stabilizer, float(impulse))))
        if len(outcomes) >= 2 and not outcomes[-1][1] and not outcomes[-2][1]:
            break
    first_fall = next((i for i, ok in outcomes if not ok), None)
    up_to = outcomes[-1][0] if first_fall is None else first_fall - step_ns
    return SweepResult(case, stabilizer, up_to, tuple(i for i, ok in outcomes if ok))


def main(argv: list[str] | None = None) -> int:
    """Run the sweep and print a table (or JSON lines with ``--json``)."""
    parser = argparse.ArgumentParser(
        prog="python -m walker.frontends.push_sweep", description=__doc__
    )
    parser.add_argument("--case", choices=sorted(CASES), action="append", help="default: all")
    parser.add_argument("--step", type=float, default=2.0, help="grid step, N s (default 2)")
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    args = parser.parse_args(argv)
    robot = RobotModel()
    for case in args.case or list(CASES):
        row = [sweep(robot, case, on, args.step) for on in (True, False)]
        if args.json:
            for r in row:
                print(json.dumps(asdict(r)), flush=True)
        else:
            print(
                f"{case:20s} stabilizer on: {row[0].survived_up_to_ns:5.1f} N s   "
                f"open loop: {row[1].survived_up_to_ns:5.1f} N s",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
