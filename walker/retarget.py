"""One scenario, several robots: a scenario written for one robot, run on another.

The shipped scenarios are written for the HRP-2L (``robot = "hrp2l"``, the default).
Rather than a copy of every scenario per robot, a scenario is mapped onto the robot
that runs it through the two robots' own figures, so that "a long step" stays a long
step and "a hard push" a hard push:

- step length: :math:`s_x' = s_x \\cdot s_{x,max}' / s_{x,max}` forwards (``sx_min_m``
  backwards), from each robot's ``walk.reach``;
- step width: the distance beyond (or inside) the stance width, scaled by the room
  between the stance width and ``sy_max_m`` (or ``sy_min_m``);
- heading change: by the ratio of ``stheta_max_deg``;
- CoM height: its place between the home height and the band's edge;
- pushes: the force scaled by the mass ratio :math:`m' / m` (the same change of CoM
  velocity), the pelvis push given to the other robot's pelvis.

Timing, expectations and everything else stay as written. A scenario that names its
robot (``robot = "g1"``) and runs on it is not changed, but for the robot's own
stabilizer gains (its description's ``walk.stabilizer``), which every run takes where
the scenario's ``[stabilizer]`` table is silent.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib

from walker.control.simulation import robot_step_limits
from walker.errors import ScenarioError
from walker.model import RobotModel
from walker.planning.footsteps import StepLimits, WalkParameters
from walker.scenario import CommandEvent, Scenario, load_scenario


def _scaled(value: float, center: float, low: tuple[float, float], high: tuple[float, float],
            target_center: float) -> float:  # fmt: skip
    """``value``'s place about ``center`` (its room down to ``low[0]``, up to ``high[0]``)
    carried to ``target_center`` with the rooms ``low[1]``, ``high[1]``."""
    offset = value - center
    room, target_room = high if offset >= 0 else low
    if abs(room) < 1e-12:
        return target_center
    return target_center + offset * target_room / room


def retarget_command(
    params: WalkParameters, source: StepLimits, target: StepLimits
) -> WalkParameters:
    """A command of the source robot as the target robot's command."""
    if params.stop:
        return params
    sx = _scaled(
        params.sx_m, 0.0, (-source.sx_min_m, -target.sx_min_m),
        (source.sx_max_m, target.sx_max_m), 0.0,
    )  # fmt: skip
    sy = _scaled(
        params.sy_m,
        source.stance_width_m,
        (source.stance_width_m - source.sy_min_m, target.stance_width_m - target.sy_min_m),
        (source.sy_max_m - source.stance_width_m, target.sy_max_m - target.stance_width_m),
        target.stance_width_m,
    )
    stheta = params.stheta_rad * target.stheta_max_rad / source.stheta_max_rad
    clip = min(max(sx, target.sx_min_m), target.sx_max_m)
    return WalkParameters(
        sx_m=round(clip, 9),
        sy_m=round(min(max(sy, target.sy_min_m), target.sy_max_m), 9),
        stheta_rad=max(-target.stheta_max_rad, min(stheta, target.stheta_max_rad)),
    )


def scenario_for_robot(scenario: Scenario, robot: RobotModel) -> Scenario:
    """The scenario as ``robot`` runs it.

    Args:
        scenario: A parsed scenario (written for ``scenario.robot``).
        robot: The robot that runs it.

    Returns:
        ``scenario`` itself when it is written for this robot, else the mapped copy
        (``robot`` set to the target's name; ``text`` keeps the file as written).

    Raises:
        ScenarioError: A push names a body that the robot lacks.
    """
    scenario = _with_robot_gains(scenario, robot)
    if scenario.robot == robot.name:
        _check_bodies(scenario, robot)
        return scenario
    source = RobotModel(robot=scenario.robot)
    limits_source, limits_target = robot_step_limits(source), robot_step_limits(robot)
    commands = tuple(
        CommandEvent(c.t_s, retarget_command(c.params, limits_source, limits_target))
        for c in scenario.commands
    )
    mass_ratio = robot.total_mass_kg / source.total_mass_kg
    pushes = []
    for push in scenario.pushes:
        body = robot.pelvis_name if push.body == source.pelvis_name else push.body
        fx, fy, fz = (mass_ratio * f for f in push.force_n)
        force = (fx, fy, fz)
        pushes.append(dataclasses.replace(push, body=body, force_n=force))
    walk = scenario.walk
    if walk.com_height_m is not None:
        lo, hi = source.description.com_height_band_m
        lo_t, hi_t = robot.description.com_height_band_m
        home, home_t = source.home_com_height_m, robot.home_com_height_m
        height = _scaled(
            walk.com_height_m, home, (home - lo, home_t - lo_t), (hi - home, hi_t - home_t), home_t
        )
        walk = dataclasses.replace(walk, com_height_m=round(min(max(height, lo_t), hi_t), 6))
    out = dataclasses.replace(
        scenario, commands=commands, pushes=tuple(pushes), walk=walk, robot=robot.name
    )
    _check_bodies(out, robot)
    return out


def _with_robot_gains(scenario: Scenario, robot: RobotModel) -> Scenario:
    """The robot's own stabilizer gains (``walk.stabilizer`` of its description) where
    the scenario's ``[stabilizer]`` table leaves them to the default."""
    if not robot.description.stabilizer:
        return scenario
    try:
        table = tomllib.loads(scenario.text).get("stabilizer", {}) if scenario.text else {}
    except tomllib.TOMLDecodeError:
        table = {}
    fields = {f.name for f in dataclasses.fields(scenario.stabilizer)}
    written = {key: getattr(scenario.stabilizer, key) for key in table if key in fields}
    written["kind_params"] = scenario.stabilizer.kind_params
    return dataclasses.replace(scenario, stabilizer=robot.stabilizer_gains(**written))


def _check_bodies(scenario: Scenario, robot: RobotModel) -> None:
    names = [name for name in robot.body_names if name != "world"]
    for i, push in enumerate(scenario.pushes):
        if push.body not in names:
            raise ScenarioError(
                scenario.path,
                f"push[{i}].body",
                f"no body {push.body!r} in the model of {robot.name}; allowed: {', '.join(names)}",
            )


def load_scenario_on(
    path: str | os.PathLike[str],
    robot: str | None = None,
    model: str | os.PathLike[str] | None = None,
) -> tuple[RobotModel, Scenario]:
    """Read a scenario and the robot that runs it, the scenario mapped onto that robot.

    Args:
        path: The scenario file.
        robot: The robot's name (``--robot``); ``None`` for the scenario's own.
        model: An MJCF scene replacing the robot's own model (``--model``).

    Raises:
        ScenarioError: The scenario is invalid, or a push names a body the robot lacks.
        DescriptionError: No such robot.
        ModelError: The model does not build.
    """
    scenario = load_scenario(path)
    target = RobotModel(model, robot=robot or scenario.robot)
    return target, scenario_for_robot(scenario, target)
