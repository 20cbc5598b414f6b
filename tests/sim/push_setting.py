"""The push table's setting (``scenarios/sweeps/push_table.toml``) as a scenario with
one push: a 0.1 s pelvis push at mid single support of the fourth step of a 0.15 m
walk (the fourth step stands on the left foot), 12 steps, 6.75 s, no fall expected."""

from __future__ import annotations

from walker.scenario import Scenario, parse_scenario


def push_table_scenario(
    name: str,
    description: str,
    force_n: tuple[float, float, float],
    stabilizer: dict[str, bool | float],
) -> Scenario:
    """The push table's walk pushed by ``force_n`` (N, world) for 0.1 s at 3.75 s, with
    the ``[stabilizer]`` switches ``stabilizer``."""
    switches = "\n".join(f"{key} = {str(value).lower()}" for key, value in stabilizer.items())
    fx, fy, fz = force_n
    return parse_scenario(
        f"""
name = "{name}"
description = "{description}"
duration_s = 6.75

[walk]
max_steps = 12

[[command]]
t_s = 0.0
sx_m = 0.15
sy_m = 0.16

[[push]]
body = "pelvis"
force_n = [{fx}, {fy}, {fz}]
t_s = 3.75
duration_s = 0.1

[stabilizer]
{switches}

[expect]
no_fall = true
"""
    )
