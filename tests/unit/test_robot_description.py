"""Robot descriptions: the shipped ones parse, and every mistake is one line naming the key
(no MuJoCo: the description is plain TOML)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from walker.errors import DescriptionError
from walker.robots import find_description, models_dir, robot_names
from walker.robots.description import RobotDescription, parse_description

HRP2L = (models_dir() / "hrp2l" / "robot.toml").read_text(encoding="utf-8")
PATH = Path("/robots/hrp2l/robot.toml")


def _error(text: str) -> DescriptionError:
    with pytest.raises(DescriptionError) as info:
        parse_description(text, PATH)
    assert "\n" not in str(info.value)
    assert str(info.value).startswith(str(PATH))
    return info.value


@pytest.mark.parametrize("name", ["hrp2l", "talos", "g1"])
def test_the_shipped_descriptions_parse(name: str) -> None:
    assert name in robot_names()
    d = find_description(name)
    assert isinstance(d, RobotDescription) and d.name == name
    assert len(d.joint_names) == 12 == len(set(d.joint_names))
    low, high = d.com_height_band_m
    assert 0 < low < high
    if d.home_com_height_m is not None:
        assert low <= d.home_com_height_m <= high
    assert d.sole.length_m > d.sole.width_m > 0
    assert d.licence


def test_the_hrp2l_description_is_the_reference_robots() -> None:
    d = parse_description(HRP2L, PATH)
    assert d.source.mjcf == (PATH.parent / "scene.xml").resolve()
    assert d.leg_joints["left"][3] == "left_knee"
    assert d.reach["stheta_max_rad"] == pytest.approx(math.radians(30.0))
    assert d.servo.kp_nm_per_rad == 20000.0
    assert d.fall_height_m == 0.45


@pytest.mark.parametrize(
    ("edit", "key", "fragment"),
    [
        (("[legs]", "[lges]"), "lges", "unknown key; did you mean 'legs'?"),
        (('"left_ankle_roll"]', '"left_ankle_roll", "x"]'), "legs.left", "6 leg joint names"),
        (("length_m = 0.24", "length_m = -0.24"), "sole.length_m", "positive finite number"),
        (("length_m = 0.24", 'length_m = "long"'), "sole.length_m", "must be a number"),
        (("[0.60, 0.76]", "[0.76, 0.60]"), "walk.com_height_band_m", "needs 0 < low < high"),
        (('mjcf = "scene.xml"', 'urdf = "x.urdf"'), "model.package", "installed package"),
        (("kp_nm_per_rad = 20000", "kp = 20000"), "servo.kp", "unknown key; allowed: kp_nm"),
        (("sx_max_m = 0.30", "sx_max = 0.30"), "walk.reach.sx_max", "allowed: sx_min_m"),
        (('name = "hrp2l"', "name = 3"), "name", "non-empty string"),
    ],
)
def test_a_mistake_is_one_line_naming_the_key(
    edit: tuple[str, str], key: str | None, fragment: str
) -> None:
    assert edit[0] in HRP2L
    err = _error(HRP2L.replace(*edit, 1))
    assert err.key == key
    assert fragment in str(err)


def test_a_urdf_robot_needs_its_home_height() -> None:
    text = HRP2L.replace('mjcf = "scene.xml"', 'urdf = "r.urdf"\npackage = "p"')
    err = _error(text)
    assert err.key == "walk.home_com_height_m"


def test_the_upper_body_may_not_hold_a_leg_joint() -> None:
    err = _error(HRP2L + "\n[upper_body.home_deg]\nleft_knee = 10.0\n")
    assert err.key == "upper_body.home_deg.left_knee"
    assert "is a leg joint" in str(err)


def test_invalid_toml_is_named() -> None:
    assert "invalid TOML" in str(_error("name = \n"))


def test_an_unknown_robot_lists_the_installed_ones() -> None:
    with pytest.raises(DescriptionError, match="no such robot; installed: g1, hrp2l, talos"):
        find_description("asimo")
