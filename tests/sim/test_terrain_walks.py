"""Terrain in the simulation: the built model holds the geometry the terrain query
describes, and the robot walks the unknown-terrain scenarios (about 8 s of runs)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

from walker.frontends.run import run_scenario
from walker.logs.reader import read_log
from walker.metrics import StateSeries, compute_metrics
from walker.model import RobotModel
from walker.planning.footsteps import StepLimits
from walker.robots.builder import build_model
from walker.scenario import load_scenario, with_overrides
from walker.terrain import Friction, Rough, Slope, Stairs, Step, Terrain

pytestmark = pytest.mark.sim

TERRAIN_DIR = Path(__file__).resolve().parents[2] / "scenarios" / "terrain"
RAY_TOL_M = 1e-6  # the height field is stored in float32
MIXED = Terrain(
    (
        Step(0.5, 0.02, 0.6),
        Stairs(1.3, 0.1, 0.25, 2, landing_m=0.5),
        Slope(3.0, math.radians(10.0), 0.6, mu_ground=0.7),
        Rough(5.2, 0.8, 0.01, width_m=1.0, seed=3),
        Friction(0.4),
    )
)


@pytest.fixture(scope="module")
def mixed(robot: RobotModel) -> RobotModel:
    return robot.with_terrain(MIXED)


def test_a_flat_terrain_is_the_robots_own_model(robot: RobotModel) -> None:
    assert robot.with_terrain(Terrain()) is robot
    flat, own = build_model(robot.description, Terrain()), build_model(robot.description)
    assert (flat.ngeom, flat.nhfield, flat.nq) == (own.ngeom, own.nhfield, own.nq)
    np.testing.assert_array_equal(flat.geom_friction, own.geom_friction)


def test_the_model_holds_every_features_geoms(mixed: RobotModel, robot: RobotModel) -> None:
    m = mixed.model
    names = {m.geom(g).name for g in range(m.ngeom)}
    assert {"terrain/0/0", "terrain/1/0", "terrain/1/1", "terrain/1/2"} <= names
    assert {"terrain/2/up", "terrain/2/landing", "terrain/2/down", "terrain/3/hfield"} <= names
    assert m.nhfield == 1 and m.hfield("terrain/3").nrow[0] == MIXED.features[3].shape[0]
    assert m.ngeom == robot.model.ngeom + 8  # 1 + 3 (tread, landing, tread) + 3 + 1
    floor = m.geom("floor")
    assert floor.friction[0] == 0.4 and floor.priority[0] == 2
    slope = m.geom("terrain/2/up")
    assert slope.friction[0] == 0.7 and slope.priority[0] == 2
    assert m.geom("terrain/0/0").priority[0] == 0  # the sole's contact decides
    assert m.nq == robot.model.nq


def test_the_model_surface_is_the_terrain_query(mixed: RobotModel) -> None:
    """Rays cast down onto the built model hit the heights the query gives."""
    m = mixed.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    rng = np.random.default_rng(0)
    geom = np.zeros(1, np.int32)
    for x, y in rng.uniform([0.3, -0.45], [6.2, 0.45], size=(400, 2)):
        distance = mujoco.mj_ray(m, d, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]),
                                 None, 1, -1, geom)  # fmt: skip
        assert 1.0 - distance == pytest.approx(float(MIXED.height_m(x, y)), abs=RAY_TOL_M)


def test_the_robot_stands_on_a_terrain_model(mixed: RobotModel) -> None:
    d = mujoco.MjData(mixed.model)
    mixed.reset_home(d)
    mujoco.mj_step(mixed.model, d, nstep=300)
    assert not d.warning.number.any()
    assert d.xpos[mixed.pelvis_body][2] > 0.9 * mixed.model.key("home").qpos[2]


def test_a_hidden_step_is_met_early_logged_and_absorbed(tmp_path: Path) -> None:
    scenario = load_scenario(TERRAIN_DIR / "step_unknown.toml")
    log = tmp_path / "step.mcap"
    result = run_scenario(scenario, log_path=log)
    assert result.passed and not result.fell  # within the flat floor's targets
    # Only the first foot onto the platform lands early: the other is sent onto the
    # ground it found.
    assert result.touchdowns_early == 1
    events = [e for e in read_log(log).events if e["kind"] == "touchdown"]
    assert len(events) == result.touchdowns_early + result.touchdowns_late
    assert "early by" in events[0]["detail"]
    metrics = compute_metrics(StateSeries.from_log(read_log(log).states), (0.24, 0.14))
    assert metrics.touchdowns_early == result.touchdowns_early
    with open(log, "rb") as f:
        _, _, message = next(make_reader(f).iter_messages(topics=["/robot"]))
    scene = SceneUpdate.FromString(message.data)
    (terrain,) = [e for e in scene.entities if e.id == "terrain"]
    assert len(terrain.cubes) == 1


def test_the_ground_adaptation_and_the_stabilizer_are_what_absorbs_the_step(
    tmp_path: Path,
) -> None:
    """Without the adaptation the soles keep landing early and the ZMP error doubles;
    open loop, the robot falls."""
    scenario = load_scenario(TERRAIN_DIR / "step_unknown.toml")
    adapted = run_scenario(scenario, log_path=tmp_path / "a.mcap")
    gains = dataclasses.replace(scenario.stabilizer, touchdown_adaptation=False)
    result = run_scenario(with_overrides(scenario, stabilizer=gains), log_path=tmp_path / "b.mcap")
    assert not result.passed
    assert result.touchdowns_early > adapted.touchdowns_early
    assert result.zmp_error_rms_mm > 1.5 * adapted.zmp_error_rms_mm
    open_loop = run_scenario(scenario, log_path=tmp_path / "c.mcap", stabilizer=False)
    assert open_loop.fell


def test_flat_ground_with_low_friction_has_no_touchdown_events(tmp_path: Path) -> None:
    scenario = load_scenario(TERRAIN_DIR / "low_friction.toml")
    result = run_scenario(scenario, log_path=tmp_path / "mu.mcap")
    assert result.passed
    assert (result.touchdowns_early, result.touchdowns_late) == (0, 0)
    assert not [e for e in read_log(tmp_path / "mu.mcap").events if e["kind"] == "touchdown"]


def test_the_rough_patch_is_crossed(tmp_path: Path) -> None:
    result = run_scenario(
        load_scenario(TERRAIN_DIR / "rough_unknown.toml"), log_path=tmp_path / "r.mcap"
    )
    assert result.passed and not result.fell
    assert result.distance_m > 1.8


class _EachPeriod:
    """An episode recorder that hands every control period's record to a function."""

    def __init__(self, on_period: Any) -> None:
        self.period = on_period

    def command(self, t_s: float, command: object) -> None: ...
    def push(self, t_s: float, push: object) -> None: ...
    def end(self, end: object) -> None: ...


def _walk_known(name: str) -> tuple[Any, list[Any], list[tuple[float, float]]]:
    """Run a known-terrain scenario closed loop: its end, its records, and (x, pitch)
    of every sole in planned and measured support (pitch: of the sole's normal, rad)."""
    from walker.control.episode import run_episode
    from walker.frontends.run import episode_for, simulation_for
    from walker.scenario import command_at

    scenario = load_scenario(TERRAIN_DIR / f"{name}.toml")
    robot = RobotModel().with_terrain(scenario.terrain)
    sim = simulation_for(scenario, robot)
    episode = episode_for(scenario, sim)
    records: list[Any] = []
    tilts: list[tuple[float, float]] = []

    def keep(record: Any) -> None:
        records.append(record)
        for side in ("left", "right"):
            if record.in_contact(side) and record.support.supports(side):
                site = robot.sole_site[side]
                R = sim.data.site_xmat[site].reshape(3, 3)
                tilts.append((float(sim.data.site_xpos[site][0]), math.atan2(R[0, 2], R[2, 2])))

    episode.recorders.append(_EachPeriod(keep))
    end = run_episode(episode, lambda t: command_at(scenario, t), scenario.duration_s)
    return end, records, tilts


def test_known_stairs_are_climbed_and_descended_tread_by_tread() -> None:
    end, records, _ = _walk_known("stairs_known")
    assert end.reason.value == "completed"
    # Every sole that stands still stands on the ground under it (within the
    # compliant contact's sinking), and the top landing was reached.
    terrain = load_scenario(TERRAIN_DIR / "stairs_known.toml").terrain
    heights = []
    for r in records:
        for side, sole in r.soles.items():
            if r.in_contact(side) and r.support.supports(side):
                x, y, z = sole.p_world_sole
                heights.append(z - float(terrain.height_m(x, y)))
    assert max(abs(h) for h in heights) < 0.012
    assert max(r.p_world_pelvis[2] for r in records) > records[0].p_world_pelvis[2] + 0.35
    # The flat floor's targets (the swing sole's orientation soft in the IK: with every
    # IK task weighed alike the margin is 0, as the supporting sole rolls heel to toe).
    metrics = compute_metrics(StateSeries.from_records(records), (0.24, 0.14))
    assert metrics.zmp_error_rms_mm <= 20.0 and metrics.zmp_margin_min_mm >= 10.0, metrics


def test_on_the_known_slope_the_soles_land_tilted_with_it() -> None:
    end, records, tilts = _walk_known("slope_known")
    assert end.reason.value == "completed"
    theta = math.radians(10.0)
    up = [pitch for x, pitch in tilts if 0.7 < x < 1.45]  # soles on the incline up
    down = [pitch for x, pitch in tilts if 2.2 < x < 2.95]
    assert up and down
    assert np.median(up) == pytest.approx(-theta, abs=math.radians(1.5))
    assert np.median(down) == pytest.approx(theta, abs=math.radians(1.5))
    metrics = compute_metrics(StateSeries.from_records(records), (0.24, 0.14))
    assert metrics.zmp_error_rms_mm <= 20.0 and metrics.zmp_margin_min_mm >= 10.0, metrics
    assert metrics.touchdowns_early == 0


def test_stairs_commanded_off_the_treads_are_walked_on_fitted_landings(tmp_path: Path) -> None:
    """At 0.2 m a step on 0.25 m treads every landing is moved onto one tread (clip
    events with the reason ``terrain``), every sole that stands lies on one surface,
    and the walk completes; without the fit it falls (the scenario's comment)."""
    from walker.planning.footsteps.terrain_fit import FIT_TOLERANCE_M, sole_misfit_m

    end, records, _ = _walk_known("stairs_fitted")
    assert end.reason.value == "completed"
    terrain = load_scenario(TERRAIN_DIR / "stairs_fitted.toml").terrain
    limits = StepLimits()
    landed = [r.regeneration.landed for r in records if r.regeneration is not None]
    landed = [s for s in landed if s is not None]
    assert len(landed) >= 12
    assert all(sole_misfit_m(terrain, s, limits) <= FIT_TOLERANCE_M for s in landed)
    clips = [r.regeneration.clips for r in records if r.regeneration is not None]
    reasons = [c.reason for cs in clips for c in cs]
    assert sum("terrain" in r.split("+") for r in reasons) >= 6
    assert max(r.p_world_pelvis[2] for r in records) > records[0].p_world_pelvis[2] + 0.35


@pytest.mark.parametrize("correction", [True, False])
def test_stairs_of_014_m_need_the_correction_on_the_lifted_horizon(correction: bool) -> None:
    """``stairs_known`` with 0.14 m risers: corrected on the horizon lifted onto the
    stairs (the default) the walk climbs and descends them; corrected on the flat plan,
    the legs reach for the treads out of the drop's range and the robot falls."""
    from walker.control.episode import run_episode
    from walker.control.simulation import LoopSettings, WalkingSimulation
    from walker.frontends.run import episode_for
    from walker.scenario import command_at

    scenario = load_scenario(TERRAIN_DIR / "stairs_known.toml")
    (stairs,) = scenario.terrain.features
    terrain = Terrain((dataclasses.replace(stairs, rise_m=0.14),))
    scenario = with_overrides(scenario, terrain=terrain)
    robot = RobotModel().with_terrain(terrain)
    loop = LoopSettings(terrain_correction=correction)
    sim = WalkingSimulation(robot, scenario.walk, scenario.stabilizer, loop)
    end = run_episode(
        episode_for(scenario, sim), lambda t: command_at(scenario, t), scenario.duration_s
    )
    if correction:
        assert end.reason.value == "completed", end
    else:
        assert end.reason.value == "fall", end


def _walk_hidden(
    name: str,
    change: dict[str, Any],
    configure: Any = None,
    on_period: Any = None,
    walk: dict[str, Any] | None = None,
) -> str:
    """Run ``scenarios/terrain/<name>.toml`` closed loop with its one feature's fields
    ``change``d (and its ``[walk]`` fields ``walk``), after ``configure(sim)`` if given,
    calling ``on_period(record)`` every control period if given: how the walk ended."""
    from walker.control.episode import run_episode
    from walker.frontends.run import episode_for, simulation_for
    from walker.scenario import command_at

    scenario = load_scenario(TERRAIN_DIR / f"{name}.toml")
    (feature,) = scenario.terrain.features
    terrain = Terrain((dataclasses.replace(feature, **change),))
    scenario = with_overrides(scenario, terrain=terrain)
    if walk:
        scenario = dataclasses.replace(scenario, walk=dataclasses.replace(scenario.walk, **walk))
    sim = simulation_for(scenario, RobotModel().with_terrain(terrain))
    if configure is not None:
        configure(sim)
    episode = episode_for(scenario, sim)
    if on_period is not None:
        episode.recorders.append(_EachPeriod(on_period))
    end = run_episode(episode, lambda t: command_at(scenario, t), scenario.duration_s)
    return str(end.reason.value)


@pytest.mark.parametrize("lagged", [True, False])
def test_a_hidden_40_mm_step_up_needs_the_pelvis_lift_to_lag(lagged: bool) -> None:
    """``step_unknown`` onto a 40 mm platform: with the pelvis following the ground found
    by its 0.2 s lag the walk climbs it; lifted at once (the weights' ramp alone), the
    trailing leg overstretches while its sole still stands on the floor, and it falls
    (at 30 mm it no longer does, with the swing sent onto the ground found)."""
    from walker.control.ground_adaptation import PelvisLift

    def at_once(sim: Any) -> None:
        sim.pelvis_lift = {ahead: PelvisLift(sim.walk.dt_s, tau_s=0.0) for ahead in (False, True)}

    end = _walk_hidden("step_unknown", {"rise_m": 0.04}, None if lagged else at_once)
    assert end == ("completed" if lagged else "fall")


@pytest.mark.parametrize("vertical", [True, False])
def test_vertical_ends_walk_a_hidden_40_mm_platform_up_and_down(vertical: bool) -> None:
    """``step_unknown`` onto a 1 m, 40 mm platform and down off its far end: with the
    swing rising and landing straight from 40 mm (the scenario's ``landing_height_m``)
    the walk completes; with the plain profile each early sole strikes short of its
    place, moving forward, and the robot falls."""
    walk = None if vertical else {"landing_height_m": 0.0}
    end = _walk_hidden("step_unknown", {"rise_m": 0.04, "length_m": 1.0}, walk=walk)
    assert end == ("completed" if vertical else "fall")


@pytest.mark.parametrize("sent", [True, False])
def test_the_other_foot_is_sent_onto_the_ground_the_first_found(sent: bool) -> None:
    """``step_unknown`` onto a 40 mm platform: the left sole meets it early, and the
    right foot's swing is sent onto the ground the left found, lands on time and stands
    on the platform (one early touchdown in the walk). Landing on its own ground
    instead, its swing travels at 40 mm over the 40 mm platform, catches it 11 cm
    short of its landing, and the robot falls."""

    def own_ground(sim: Any) -> None:
        assert sim.ground is not None
        sim.ground.landing_on_support_ground = False

    early: list[Any] = []

    def keep(record: Any) -> None:
        if record.touchdown is not None and record.touchdown.timing.value == "early":
            early.append(record.touchdown)

    end = _walk_hidden("step_unknown", {"rise_m": 0.04}, None if sent else own_ground, keep)
    if sent:
        assert end == "completed" and [td.side for td in early] == ["left"]
    else:
        assert end == "fall" and len(early) > 1


@pytest.mark.parametrize("confirmed", [True, False])
def test_a_jolt_on_rough_ground_is_not_taken_for_a_touchdown(confirmed: bool) -> None:
    """``rough_unknown`` at seed 1, ±4 mm: after mid-swing a support sole rocks onto
    other bumps, and the jolt reaches the airborne right foot's F/T sensor (at seed 2,
    ±3 mm, with the earlier stabilizer gains and swing, it read +68, +71, then -118 N).
    Confirmed by a lasting load, that is no touchdown and the walk crosses the patch;
    taken at its first period over the threshold (8.57 s, "335 ms early"), the sole
    freezes 54 mm above the ground and the robot steps onto the air and falls."""
    from walker.control.touchdown import TouchdownDetector

    def unconfirmed(sim: Any) -> None:
        sim.touchdowns = TouchdownDetector(confirm_periods=1)
        assert sim.ground is not None
        sim.ground.detector = sim.touchdowns

    change = {"seed": 1, "amplitude_m": 0.004}
    end = _walk_hidden("rough_unknown", change, None if confirmed else unconfirmed)
    assert end == ("completed" if confirmed else "fall")


@pytest.mark.parametrize("refined", [True, False])
def test_the_stance_refines_the_height_of_a_hidden_step(refined: bool) -> None:
    """``step_unknown``'s 20 mm platform: the first sole's touchdown reads it 1 mm low,
    still settling into the contact (and the other foot is sent onto that). Refined by
    the stances on it, both ground errors end within 0.3 mm of 20 mm, and the four
    steps walked on the platform (6.4-11.2 s) measure a ZMP error under 17.5 mm RMS
    (16.4 mm here); kept at the touchdown's height, both soles land a millimetre into
    the platform, and the error is over 19 mm (20.0 mm)."""
    from walker.control.ground_adaptation import GroundAdaptation

    squared: list[float] = []
    errors: dict[str, float] = {}
    grounds: list[GroundAdaptation] = []

    def adaptation(sim: Any) -> None:
        sim.ground = GroundAdaptation(sim.touchdowns, refine=refined)
        grounds.append(sim.ground)

    def platform(record: Any) -> None:
        zmp = record.measurement.zmp_contact
        if 6.4 <= record.t_s < 11.2 and zmp is not None:
            squared.append(float(np.sum((zmp - record.zmp_planned_xy) ** 2)))
        if abs(record.t_s - 10.0) < 1e-6:
            errors.update(grounds[0].ground_error_m)

    assert _walk_hidden("step_unknown", {}, adaptation, platform) == "completed"
    rms_mm = 1e3 * math.sqrt(sum(squared) / len(squared))
    bias_mm = max(abs(e - 0.02) for e in errors.values()) * 1e3
    if refined:
        assert bias_mm < 0.3 and rms_mm < 17.5
    else:
        assert bias_mm > 0.8 and rms_mm > 19.0
