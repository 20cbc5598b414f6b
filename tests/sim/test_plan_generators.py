"""``walker plan``'s generator comparison in process: the book's parameters, leg reach,
foot-place modifications and the bench's LIP timing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from walker.control.multibody import MultibodyZmp
from walker.frontends.bench import bench_lip_regeneration
from walker.frontends.plan import (
    leg_extension_m,
    plan_config,
    plan_generators,
    plan_scenario,
    reachable_com_height,
)
from walker.model import RobotModel
from walker.scenario import load_scenario

pytestmark = pytest.mark.sim

ROOT = Path(__file__).resolve().parents[2]
FORWARD = ROOT / "scenarios" / "forward.toml"


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def book(robot: RobotModel):  # noqa: ANN201
    scenario = load_scenario(FORWARD, robot.body_names)
    return plan_generators(scenario, robot=robot, book=True)


def test_book_config_is_the_books(robot: RobotModel) -> None:
    scenario = load_scenario(FORWARD, robot.body_names)
    config = plan_config(scenario, robot, "lip", book=True)
    assert config.z_c_m == 0.8 and config.generator == "lip"
    assert (config.single_support_s, config.double_support_s) == (0.7, 0.1)
    assert (config.lip_weight_position, config.lip_weight_velocity) == (10.0, 1.0)
    assert config.max_steps == scenario.walk.max_steps  # the scenario's footing stays


def test_book_height_is_out_of_reach_and_evaluated_lower(book) -> None:  # noqa: ANN001
    lip, cart = book["lip"], book["cart_table"]
    assert lip.com_height_m == cart.com_height_m == 0.8
    height = lip.evaluation_com_height_m
    assert height == cart.evaluation_com_height_m < 0.8
    # At the evaluation height both legs reach along every executed pattern; 5 mm
    # higher (the search grid) they do not on some walk.
    assert lip.leg_extension_mm < 0 and cart.leg_extension_mm < 0
    assert math.isfinite(lip.zmp_error["height_mismatch_rms_mm"])


def test_reachable_height_search(robot: RobotModel, book) -> None:  # noqa: ANN001
    from walker.frontends.plan import _uncorrected_patterns

    scenario = load_scenario(FORWARD, robot.body_names)
    config = plan_config(scenario, robot, "cart_table", book=True)
    patterns = _uncorrected_patterns(scenario, config, robot)
    multibody = MultibodyZmp(robot, iterations=0)
    multibody.set_com_height(0.8)
    assert max(leg_extension_m(multibody, p) for p in patterns) > 0  # stretched at 0.8 m
    height = reachable_com_height(robot, patterns, 0.8)
    multibody.set_com_height(height)
    assert max(leg_extension_m(multibody, p) for p in patterns) < 0
    multibody.set_com_height(height + 0.005)
    assert max(leg_extension_m(multibody, p) for p in patterns) > -1e-3


def test_lip_modifies_foot_places_the_cart_table_does_not(book) -> None:  # noqa: ANN001
    lip, cart = book["lip"], book["cart_table"]
    assert lip.modification_max_mm > 1.0
    assert cart.modification_max_mm == 0.0
    moved = [math.hypot(f["x"] - f["planned_x"], f["y"] - f["planned_y"]) for f in lip.footsteps]
    assert max(moved) == pytest.approx(1e-3 * lip.modification_max_mm)
    assert all(f["x"] == f["planned_x"] and f["y"] == f["planned_y"] for f in cart.footsteps)


def test_errors_and_timings(book) -> None:  # noqa: ANN001
    lip, cart = book["lip"], book["cart_table"]
    assert lip.zmp_error["before_rms_mm"] > 10 * cart.zmp_error["after_rms_mm"]
    assert math.isnan(lip.zmp_error["after_rms_mm"])
    assert 0 < lip.generation_ms < cart.generation_ms  # no multi-body correction


def test_bench_lip_regeneration(robot: RobotModel) -> None:
    scenario = load_scenario(FORWARD, robot.body_names)
    ms, count = bench_lip_regeneration(robot, scenario, walks=1)
    assert ms > 0 and count >= 5


def test_walker_plan_fits_the_landings_onto_known_terrain(robot: RobotModel) -> None:
    """``walker plan`` on a known-terrain scenario: every landing lies on one surface."""
    from walker.planning.footsteps import Footstep, StepLimits
    from walker.planning.footsteps.terrain_fit import FIT_TOLERANCE_M, sole_misfit_m

    path = Path(__file__).parents[2] / "scenarios" / "terrain" / "stairs_fitted.toml"
    scenario = load_scenario(path)
    result = plan_scenario(scenario, robot=robot)
    steps = [Footstep(f["side"], f["x"], f["y"], f["yaw"]) for f in result.footsteps]
    assert len(steps) >= 12
    misfit = [sole_misfit_m(scenario.terrain, s, StepLimits()) for s in steps]
    assert max(misfit) <= FIT_TOLERANCE_M
    assert {round(s.x_m - p.x_m, 3) for p, s in zip(steps, steps[1:], strict=False)} >= {0.25}


def test_walker_plan_corrects_the_lifted_stairs_walk_and_draws_the_stairs(
    robot: RobotModel, tmp_path: Path
) -> None:
    """On known stairs ``walker plan`` corrects the horizon lifted onto them, as the loop
    does: before the correction its multi-body ZMP misses the plan by the swings'
    climb and the CoM's rise as well (17 mm RMS, against 12 mm for the same walk on
    the flat), after it by 0.1 mm; the figure draws the stairs' height map."""
    import dataclasses

    from walker.frontends.plan_plot import plot_plan
    from walker.scenario import with_overrides
    from walker.terrain import Terrain

    path = Path(__file__).parents[2] / "scenarios" / "terrain" / "stairs_known.toml"
    scenario = load_scenario(path)
    (stairs,) = scenario.terrain.features
    flat = with_overrides(scenario, terrain=Terrain((dataclasses.replace(stairs, known=False),)))

    def rms_mm(samples: dict, key: str) -> float:
        error = samples[key] - samples["zmp_planned"]
        return float(1e3 * np.sqrt(np.mean(np.sum(error**2, axis=1))))

    on_stairs = plan_scenario(scenario, robot=robot)
    on_flat = plan_scenario(flat, robot=robot)
    assert rms_mm(on_stairs.samples, "zmp_multibody_after") < 1.0
    before = rms_mm(on_stairs.samples, "zmp_multibody_before")
    assert before > rms_mm(on_flat.samples, "zmp_multibody_before") + 3.0
    png = plot_plan(on_stairs, tmp_path / "stairs.png", robot.sole_size_m, scenario.terrain)
    assert png.stat().st_size > 10_000
