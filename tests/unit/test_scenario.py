"""Scenario parsing: shipped files load, bad files fail with the file and key named."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from walker.errors import ConfigError, ScenarioError
from walker.planning.config import WalkConfig
from walker.planning.footsteps import WalkParameters
from walker.scenario import (
    CommandEvent,
    Expectation,
    Push,
    Scenario,
    command_at,
    load_scenario,
    parse_scenario,
    with_overrides,
)

SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"
SHIPPED = sorted(SCENARIO_DIR.glob("*.toml"))
BODIES = ("world", "pelvis", "left_foot", "right_foot")
ANGLE_TOL_RAD = 1e-12

VALID = """\
name = "test"
description = "A small valid scenario."
duration_s = 5.0

[walk]
single_support_s = 0.7
double_support_s = 0.1

[[command]]
t_s = 0.0
sx_m = 0.2

[[command]]
t_s = 2.0
sx_m = 0.1
stheta_deg = 10

[[command]]
t_s = 3.0
stop = true

[[push]]
body = "pelvis"
force_n = [0.0, 80, 0.0]
t_s = 1.5
duration_s = 0.1

[expect]
no_fall = true
zmp_error_rms_mm_max = 20.0
"""


def _parse_error(text: str, body_names: tuple[str, ...] | None = None) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, "bad.toml", body_names)
    return info.value


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_scenario_loads(path: Path) -> None:
    scenario = load_scenario(path, body_names=BODIES)
    assert scenario.name == path.stem
    assert scenario.description.strip()
    assert scenario.expect, "every shipped scenario states what it must meet"
    assert any(e.metric == "no_fall" and e.limit is True for e in scenario.expect)
    assert scenario.path == str(path)
    assert scenario.text == path.read_text(encoding="utf-8")


def test_shipped_set_is_complete() -> None:
    names = {p.stem for p in SHIPPED}
    assert names >= {
        "forward", "turn", "sidestep", "backward", "joystick", "push_lateral",
        "push_forward", "push_standing", "stroll",
    }  # fmt: skip


def test_valid_scenario_values() -> None:
    scenario = parse_scenario(VALID)
    assert scenario.path == "<string>"
    assert scenario.seed == 0
    assert scenario.walk.com_height_m is None
    assert scenario.walk.max_steps is None
    assert scenario.walk.step_s == pytest.approx(0.8)
    assert isinstance(scenario.commands, tuple)
    assert scenario.commands[1].params.stheta_rad == pytest.approx(
        math.radians(10.0), abs=ANGLE_TOL_RAD
    )
    assert scenario.commands[2].params.stop
    push = scenario.pushes[0]
    assert push.force_n == (0.0, 80.0, 0.0)
    assert all(isinstance(f, float) for f in push.force_n)
    assert push.impulse_ns == pytest.approx(8.0)
    assert scenario.stabilizer.enabled and scenario.stabilizer.dcm_gain == 1.2


def test_minimal_scenario_defaults() -> None:
    scenario = parse_scenario('name = "a"\ndescription = "b"\nduration_s = 1\n')
    assert scenario.duration_s == 1.0 and isinstance(scenario.duration_s, float)
    assert scenario.walk == WalkConfig()
    assert scenario.commands == () and scenario.pushes == () and scenario.expect == ()
    assert command_at(scenario, 0.5) is None


def test_command_at_picks_latest_command() -> None:
    scenario = parse_scenario(VALID)
    assert command_at(scenario, -0.1) is None
    first, second, stop = (c.params for c in scenario.commands)
    assert command_at(scenario, 0.0) == first
    assert command_at(scenario, 1.99) == first
    assert command_at(scenario, 2.0) == second
    assert command_at(scenario, 4.9) == stop and stop.stop


def test_without_stabilizer_and_overrides() -> None:
    scenario = parse_scenario(VALID)
    off = scenario.without_stabilizer()
    assert not off.stabilizer.enabled and scenario.stabilizer.enabled
    assert off.text == scenario.text
    assert with_overrides(scenario, seed=3).seed == 3
    with pytest.raises(ConfigError):
        with_overrides(scenario, duration_s=-1.0)


def test_dataclasses_validate_on_construction() -> None:
    with pytest.raises(ConfigError, match="double_support_s"):
        WalkConfig(single_support_s=0.5, double_support_s=0.5)
    with pytest.raises(ConfigError, match="force_n"):
        Push("pelvis", (0.0, 3000.0, 0.0), 1.0, 0.1)
    with pytest.raises(ConfigError, match="unknown metric"):
        Expectation("speed", "max", 1.0)
    with pytest.raises(ConfigError, match="t_s"):
        CommandEvent(-1.0, WalkParameters())
    base = parse_scenario(VALID)
    with pytest.raises(ConfigError, match="strictly increase"):
        Scenario("a", "b", 5.0, commands=(base.commands[1], base.commands[0]))


def _replace(old: str, new: str) -> str:
    assert old in VALID
    return VALID.replace(old, new, 1)


BAD_CASES = {
    "invalid_toml": (_replace("duration_s = 5.0", "duration_s = "), None, "invalid TOML"),
    "unknown_top_key": (
        _replace("duration_s = 5.0", "duration_s = 5.0\nduraton = 3"),
        "duraton",
        "did you mean 'duration_s'?",
    ),
    "unknown_walk_key": (
        _replace("single_support_s = 0.7", "singel_support_s = 0.7"),
        "walk.singel_support_s",
        "did you mean 'single_support_s'?",
    ),
    "unknown_command_key": (
        _replace("sx_m = 0.2", "sx = 0.2"),
        "command[0].sx",
        "did you mean 'sx_m'?",
    ),
    "unknown_expect_key": (
        _replace("zmp_error_rms_mm_max", "zmp_eror_rms_mm_max"),
        "expect.zmp_eror_rms_mm_max",
        "did you mean 'zmp_error_rms_mm_max'?",
    ),
    "string_duration": (_replace("duration_s = 5.0", 'duration_s = "5"'), "duration_s", "number"),
    "bool_duration": (_replace("duration_s = 5.0", "duration_s = true"), "duration_s", "number"),
    "bool_force": (_replace("[0.0, 80, 0.0]", "[0.0, true, 0.0]"), "push[0].force_n", "3 numbers"),
    "short_force": (_replace("[0.0, 80, 0.0]", "[0.0, 80]"), "push[0].force_n", "3 numbers"),
    "huge_force": (_replace("[0.0, 80, 0.0]", "[0.0, 2500, 0.0]"), "push[0].force_n", "2000"),
    "nan_number": (_replace("sx_m = 0.2", "sx_m = nan"), "command[0].sx_m", "finite"),
    "float_seed": (_replace("duration_s = 5.0", "duration_s = 5.0\nseed = 1.5"), "seed", "integer"),
    "negative_seed": (_replace("duration_s = 5.0", "duration_s = 5.0\nseed = -1"), "seed", ">= 0"),
    "bool_string": (_replace("stop = true", 'stop = "yes"'), "command[2].stop", "true or false"),
    "missing_name": (_replace('name = "test"\n', ""), "name", "missing required key"),
    "missing_push_body": (_replace('body = "pelvis"\n', ""), "push[0].body", "missing"),
    "missing_command_time": (_replace("t_s = 2.0\n", ""), "command[1].t_s", "missing"),
    "zero_duration": (_replace("duration_s = 5.0", "duration_s = 0"), "duration_s", "(0, 3600]"),
    "negative_duration": (_replace("duration_s = 5.0", "duration_s = -2.0"), "duration_s", "(0"),
    "long_double_support": (
        _replace("double_support_s = 0.1", "double_support_s = 0.7"),
        "walk.double_support_s",
        "shorter than single_support_s",
    ),
    "bad_first_swing": (
        _replace("[walk]", '[walk]\nfirst_swing = "middle"'),
        "walk.first_swing",
        "'left' or 'right'",
    ),
    "sx_beyond_reach": (
        _replace("sx_m = 0.2", "sx_m = 0.5"),
        "command[0].sx_m",
        "beyond the reach",
    ),
    "stheta_beyond_reach": (
        _replace("stheta_deg = 10", "stheta_deg = 45"),
        "command[1].stheta_deg",
        "beyond the reach",
    ),
    "com_height_low": (
        _replace("[walk]", "[walk]\ncom_height_m = 0.3"),
        "walk.com_height_m",
        "[0.6, 0.76]",
    ),
    "step_height_high": (
        _replace("[walk]", "[walk]\nstep_height_m = 0.3"),
        "walk.step_height_m",
        "[0.01, 0.15]",
    ),
    "dcm_gain_one": (
        VALID + "\n[stabilizer]\ndcm_gain = 1.0\n",
        "stabilizer.dcm_gain",
        "(1, 10]",
    ),
    "times_not_increasing": (
        _replace("t_s = 3.0", "t_s = 2.0"),
        "command[2].t_s",
        "strictly increase",
    ),
    "command_after_end": (_replace("t_s = 3.0", "t_s = 5.0"), "command[2].t_s", "[0, 5)"),
    "push_after_end": (_replace("t_s = 1.5", "t_s = 6.0"), "push[0].t_s", "[0, 5)"),
    "push_zero_duration": (
        _replace("duration_s = 0.1", "duration_s = 0.0"),
        "push[0].duration_s",
        "(0, 2]",
    ),
    "no_fall_number": (
        _replace("no_fall = true", "no_fall = 1"),
        "expect.no_fall",
        "true or false",
    ),
    "limit_string": (
        _replace("zmp_error_rms_mm_max = 20.0", 'zmp_error_rms_mm_max = "20"'),
        "expect.zmp_error_rms_mm_max",
        "number",
    ),
}


@pytest.mark.parametrize(("text", "key", "fragment"), BAD_CASES.values(), ids=BAD_CASES.keys())
def test_bad_input_names_file_and_key(text: str, key: str | None, fragment: str) -> None:
    err = _parse_error(text)
    assert err.path == "bad.toml"
    assert str(err).startswith("bad.toml")
    if key is not None:
        assert err.key == key
        assert f"bad.toml: {key}: " in str(err)
    assert fragment in str(err)


def test_invalid_toml_gives_line_and_column() -> None:
    err = _parse_error('name = "a"\nduration_s = = 3\n')
    assert err.key is None
    assert "line 2" in str(err)


def test_redefined_table_is_invalid_toml() -> None:
    err = _parse_error(VALID.replace("[[command]]", "[command]", 1))
    assert "invalid TOML" in str(err)


def test_command_table_instead_of_array() -> None:
    text = 'name = "a"\ndescription = "b"\nduration_s = 1\n[command]\nt_s = 0.0\n'
    err = _parse_error(text)
    assert err.key == "command"
    assert "[[command]]" in str(err)


def test_walk_not_a_table() -> None:
    err = _parse_error('name = "a"\ndescription = "b"\nduration_s = 1\nwalk = 3\n')
    assert err.key == "walk"
    assert "table" in str(err)


def test_int_accepted_for_float() -> None:
    scenario = parse_scenario(_replace("duration_s = 5.0", "duration_s = 5"))
    assert scenario.duration_s == 5.0
    assert isinstance(scenario.duration_s, float)


def test_push_on_unknown_body_lists_bodies() -> None:
    err = _parse_error(_replace('body = "pelvis"', 'body = "torso"'), body_names=BODIES)
    assert err.key == "push[0].body"
    assert "'torso'" in str(err)
    assert "pelvis" in str(err) and "left_foot" in str(err)
    # Without body names any body is accepted; the simulation checks it later.
    assert parse_scenario(_replace('body = "pelvis"', 'body = "torso"')).pushes[0].body == "torso"


def test_sx_beyond_reach_ignored_when_stopping() -> None:
    scenario = parse_scenario(_replace("stop = true", "stop = true\nsx_m = 0.9"))
    assert scenario.commands[2].params.stop


def test_nonexistent_file(tmp_path: Path) -> None:
    path = tmp_path / "missing.toml"
    with pytest.raises(ScenarioError, match="no such file") as info:
        load_scenario(path)
    assert str(info.value).startswith(str(path))


def test_directory_is_rejected(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="is a directory") as info:
        load_scenario(tmp_path)
    assert str(info.value).startswith(str(tmp_path))


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'name = "\xe9"\n')
    with pytest.raises(ScenarioError, match="UTF-8"):
        load_scenario(path)


def test_load_error_names_file_and_key(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(_replace("sx_m = 0.2", "sx_m = 0.5"), encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f"{path}: command[0].sx_m: ")


def test_expectation_max_min() -> None:
    upper = Expectation("zmp_error_rms_mm", "max", 20.0)
    assert upper.key == "zmp_error_rms_mm_max"
    assert upper.check({"zmp_error_rms_mm": 20.0}) == (20.0, True)
    assert upper.check({"zmp_error_rms_mm": 20.5}) == (20.5, False)
    lower = Expectation("zmp_margin_min_mm", "min", 10.0)
    assert lower.check({"zmp_margin_min_mm": 10.0}) == (10.0, True)
    assert lower.check({"zmp_margin_min_mm": 9.0}) == (9.0, False)


def test_expectation_nan_or_missing_fails() -> None:
    upper = Expectation("zmp_error_rms_mm", "max", 20.0)
    lower = Expectation("zmp_margin_min_mm", "min", 10.0)
    for expectation in (upper, lower):
        value, passed = expectation.check({expectation.metric: math.nan})
        assert math.isnan(value) and not passed
        value, passed = expectation.check({})
        assert math.isnan(value) and not passed


def test_expectation_no_fall() -> None:
    no_fall = Expectation("no_fall", "equal", True)
    assert no_fall.key == "no_fall"
    assert no_fall.check({"fell": False}) == (True, True)
    assert no_fall.check({"fell": True}) == (False, False)
    assert not no_fall.check({})[1]
    must_fall = Expectation("no_fall", "equal", False)
    assert must_fall.check({"fell": True}) == (False, True)


def test_expectations_parsed_from_file() -> None:
    scenario = parse_scenario(VALID)
    by_key = {e.key: e for e in scenario.expect}
    assert by_key["no_fall"] == Expectation("no_fall", "equal", True)
    assert by_key["zmp_error_rms_mm_max"] == Expectation("zmp_error_rms_mm", "max", 20.0)


def test_the_scenario_format_documents_every_key() -> None:
    """scenarios/README.md lists every key a scenario file accepts."""
    from pathlib import Path

    from walker.scenario import _COMMAND_KEYS, _PUSH_KEYS, _STABILIZER_KEYS, _TOP_KEYS, _WALK_KEYS

    text = (Path(__file__).parents[2] / "scenarios" / "README.md").read_text()
    keys = (*_TOP_KEYS, *_WALK_KEYS, *_COMMAND_KEYS, *_PUSH_KEYS, *_STABILIZER_KEYS)
    missing = [
        key
        for key in keys
        if not any(form in text for form in (f"`{key}`", f"[{key}]", f"[[{key}]]"))
    ]
    assert not missing, f"scenarios/README.md does not document {missing}"
