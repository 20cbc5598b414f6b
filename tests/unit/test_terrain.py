"""Terrain: the [terrain] table's parsing and errors, and the terrain query's analytic
heights and normals (no MuJoCo)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from walker.errors import ConfigError, ScenarioError
from walker.scenario import load_scenario, parse_scenario
from walker.terrain import Friction, Rough, Slope, Stairs, Step, Terrain

HEIGHT_TOL_M = 1e-12
NORMAL_TOL = 1e-12
TERRAIN_DIR = Path(__file__).resolve().parents[2] / "scenarios" / "terrain"

HEAD = 'name = "t"\ndescription = "terrain"\nduration_s = 2.0\n'


def _terrain(toml: str) -> Terrain:
    return parse_scenario(HEAD + toml, "t.toml").terrain


@pytest.mark.parametrize("path", sorted(TERRAIN_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_terrain_scenarios_load(path: Path) -> None:
    scenario = load_scenario(path)
    assert not scenario.terrain.flat
    assert scenario.expect, "a terrain scenario is a CI check: it needs [expect] limits"


def test_a_scenario_without_terrain_is_flat() -> None:
    assert parse_scenario(HEAD, "t.toml").terrain == Terrain()
    assert Terrain().flat


def test_every_kind_parses_into_its_record() -> None:
    terrain = _terrain(
        """
[[terrain.feature]]
kind = "step"
start_x_m = 0.5
rise_m = 0.02
length_m = 1.0

[[terrain.feature]]
kind = "stairs"
start_x_m = 2.0
rise_m = 0.1
run_m = 0.25
count = 4
known = true

[[terrain.feature]]
kind = "slope"
start_x_m = 5.0
angle_deg = 10
length_m = 1.0
known = true

[[terrain.feature]]
kind = "rough"
start_x_m = 8.0
length_m = 1.0
amplitude_m = 0.01
seed = 3
mu_ground = 0.6

[[terrain.feature]]
kind = "friction"
mu = 0.4
"""
    )
    step, stairs, slope, rough, friction = terrain.features
    assert step == Step(0.5, 0.02, 1.0)
    assert stairs == Stairs(2.0, 0.1, 0.25, 4, known=True)
    assert slope.angle_rad == pytest.approx(math.radians(10.0), abs=1e-15)
    assert rough == Rough(8.0, 1.0, 0.01, seed=3, mu_ground=0.6)
    assert friction == Friction(0.4)
    assert terrain.floor_mu == 0.4
    assert terrain.known().features == (stairs, slope)


@pytest.mark.parametrize(
    ("toml", "key", "fragment"),
    [
        ('[[terrain.feature]]\nkind = "stair"\n', "terrain.feature[0].kind", "allowed: 'step'"),
        ("[[terrain.feature]]\nstart_x_m = 1.0\n", "terrain.feature[0].kind", "missing"),
        (
            '[[terrain.feature]]\nkind = "stairs"\nstart_x_m = 1.0\nrise_m = 0.1\n',
            "terrain.feature[0].run_m",
            "missing required key",
        ),
        (
            '[[terrain.feature]]\nkind = "step"\nstart_x_m = 1.0\nrise_m = 0.02\nrsie_m = 1\n',
            "terrain.feature[0].rsie_m",
            "did you mean 'rise_m'",
        ),
        (
            '[[terrain.feature]]\nkind = "step"\nstart_x_m = 0.1\nrise_m = 0.02\n',
            "terrain.feature[0].start_x_m",
            "allowed [0.3, 100] m",
        ),
        (
            '[[terrain.feature]]\nkind = "step"\nstart_x_m = 1.0\nrise_m = "high"\n',
            "terrain.feature[0].rise_m",
            "must be a number",
        ),
        (
            '[[terrain.feature]]\nkind = "slope"\nstart_x_m = 1.0\nangle_deg = 30\n'
            "length_m = 1.0\n",
            "terrain.feature[0].angle_deg",
            "(0, 20] deg",
        ),
        (
            '[[terrain.feature]]\nkind = "rough"\nstart_x_m = 1.0\nlength_m = 1.0\n'
            "amplitude_m = 0.01\nknown = true\n",
            "terrain.feature[0].known",
            "cannot be known",
        ),
        (
            '[[terrain.feature]]\nkind = "step"\nstart_x_m = 1.0\nrise_m = 0.02\n'
            '[[terrain.feature]]\nkind = "step"\nstart_x_m = 2.0\nrise_m = 0.02\n',
            "terrain.feature[1].start_x_m",
            "overlaps feature[0]",
        ),
        (
            '[[terrain.feature]]\nkind = "friction"\nmu = 0.4\n'
            '[[terrain.feature]]\nkind = "friction"\nmu = 0.5\n',
            "terrain.feature[1].kind",
            "at most one",
        ),
        ("[terrain]\nfeatures = 1\n", "terrain.features", "did you mean 'feature'"),
        ('[[terrain.feature]]\nkind = "friction"\nmu = 0.01\n', "terrain.feature[0].mu", "got"),
    ],
)
def test_bad_terrain_names_the_file_and_the_key(toml: str, key: str, fragment: str) -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(HEAD + toml, "t.toml")
    assert info.value.path == "t.toml"
    assert info.value.key == key
    assert fragment in info.value.message
    assert "\n" not in str(info.value)


def test_records_validate_themselves() -> None:
    with pytest.raises(ConfigError):
        Stairs(1.0, 0.1, 0.25, 0)
    with pytest.raises(ConfigError):
        Step(1.0, -0.02)


def test_step_height_is_its_rise_on_the_platform_only() -> None:
    step = Step(0.5, 0.02, length_m=1.0, width_m=1.0)
    x = np.array([0.49, 0.5, 0.7, 1.5, 1.51, 0.7])
    y = np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.6])
    h = Terrain((step,)).height_m(x, y)
    np.testing.assert_allclose(h, [0.0, 0.02, 0.02, 0.02, 0.0, 0.0], atol=HEIGHT_TOL_M)


def test_stairs_climb_and_descend_tread_by_tread() -> None:
    stairs = Stairs(1.0, 0.1, 0.25, 4, landing_m=0.5)
    terrain = Terrain((stairs,))
    up = [terrain.height_m(1.0 + 0.25 * i + 0.1, 0.0) for i in range(3)]
    np.testing.assert_allclose(up, [0.1, 0.2, 0.3], atol=HEIGHT_TOL_M)
    assert terrain.height_m(1.8, 0.0) == pytest.approx(0.4, abs=HEIGHT_TOL_M)  # landing
    down = [terrain.height_m(2.25 + 0.25 * i + 0.1, 0.0) for i in range(3)]
    np.testing.assert_allclose(down, [0.3, 0.2, 0.1], atol=HEIGHT_TOL_M)
    assert stairs.end_x_m == pytest.approx(3.0)
    assert terrain.height_m(3.1, 0.0) == 0.0
    assert Stairs(1.0, 0.1, 0.25, 4, landing_m=0.5, down=False).end_x_m == pytest.approx(2.25)
    np.testing.assert_allclose(terrain.normal(1.6, 0.0), [0.0, 0.0, 1.0], atol=NORMAL_TOL)


def test_slope_height_and_normal_follow_its_angle() -> None:
    theta = math.radians(10.0)
    slope = Slope(1.0, theta, 1.0, landing_m=0.5)
    terrain = Terrain((slope,))
    assert terrain.height_m(1.5, 0.0) == pytest.approx(0.5 * math.tan(theta), abs=1e-12)
    assert terrain.height_m(2.2, 0.0) == pytest.approx(math.tan(theta), abs=1e-12)
    assert terrain.height_m(3.0, 0.0) == pytest.approx(0.5 * math.tan(theta), abs=1e-12)
    up, down = (-math.sin(theta), 0.0, math.cos(theta)), (math.sin(theta), 0.0, math.cos(theta))
    np.testing.assert_allclose(terrain.normal(1.5, 0.0), up, atol=NORMAL_TOL)
    np.testing.assert_allclose(terrain.normal(3.0, 0.0), down, atol=NORMAL_TOL)
    np.testing.assert_allclose(terrain.normal(2.2, 0.0), (0.0, 0.0, 1.0), atol=NORMAL_TOL)


def test_rough_patch_is_seeded_bounded_and_eased_in() -> None:
    rough = Rough(1.0, 1.0, 0.01, width_m=0.8, seed=4)
    z = rough.elevation_m()
    assert z.shape == rough.shape == (21, 26)
    assert z.min() >= 0.0 and z.max() <= 2 * 0.01 + 1e-15
    np.testing.assert_array_equal(z, Rough(1.0, 1.0, 0.01, width_m=0.8, seed=4).elevation_m())
    assert not np.array_equal(z, Rough(1.0, 1.0, 0.01, width_m=0.8, seed=5).elevation_m())
    assert np.all(z[0] == 0.0) and np.all(z[:, 0] == 0.0)  # the border meets the floor
    # At the nodes the query is the elevation; between them, a plane through a triangle.
    i, j = 7, 9
    x, y = 1.0 + j * rough.cell_m, -0.4 + i * rough.cell_m
    assert rough.height_m(np.array(x), np.array(y)) == pytest.approx(z[i, j], abs=1e-15)
    u = 0.3  # on the cell's lower edge (v = 0): linear between z[i, j] and z[i, j + 1]
    expected = (1 - u) * z[i, j] + u * z[i, j + 1]
    got = rough.height_m(np.array(x + u * rough.cell_m), np.array(y))
    assert got == pytest.approx(expected, abs=1e-15)


def test_normal_matches_finite_differences_of_the_height() -> None:
    terrain = Terrain((Rough(1.0, 1.0, 0.01, seed=2),))
    rng = np.random.default_rng(0)
    h = 1e-7
    checked = 0
    for x, y in rng.uniform([1.05, -0.45], [1.95, 0.45], size=(20, 2)):
        gx = (terrain.height_m(x + h, y) - terrain.height_m(x - h, y)) / (2 * h)
        gy = (terrain.height_m(x, y + h) - terrain.height_m(x, y - h)) / (2 * h)
        n = np.array([-gx, -gy, 1.0]) / math.sqrt(gx * gx + gy * gy + 1.0)
        # A difference across a triangle's edge averages two planes: skip those points.
        curvature = terrain.height_m(x + h, y) - 2 * terrain.height_m(x, y)
        if abs(curvature + terrain.height_m(x - h, y)) > 1e-12:
            continue
        np.testing.assert_allclose(terrain.normal(x, y), n, atol=1e-6)
        checked += 1
    assert checked >= 15
