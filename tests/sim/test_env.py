"""The gymnasium environment ``walker/HRP2LWalk-v0`` (MuJoCo, about a minute)."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import walker.envs  # noqa: F401  (registers the ids)
import walker.frontends.env_registration as registration
from walker.errors import ActionError, ConfigError, LogError
from walker.frontends.env import (
    OBSERVATION_LAYOUT,
    HRP2LWalkEnv,
    action_from_command,
    command_from_action,
    command_from_velocity,
)
from walker.logs.reader import read_log
from walker.planning.footsteps import StepLimits

pytestmark = pytest.mark.sim

SX_FORWARD_M = 0.2
FORWARD_ACTION = np.array([SX_FORWARD_M / StepLimits().sx_max_m, 0.0, 0.0], dtype=np.float32)
MIN_FORWARD_PROGRESS_M = 2.0  # 20 s at sx = 0.2 m per 0.8 s step is about 4.5 m
IN_PLACE_DRIFT_M = 0.1


@pytest.fixture(scope="module", autouse=True)
def _registered() -> None:
    registration.register_envs()


# ---------------------------------------------------------------------- pure maps
def test_command_map_neutral_and_extremes() -> None:
    limits = StepLimits()
    neutral = command_from_action(np.zeros(3), limits)
    assert (neutral.sx_m, neutral.sy_m, neutral.stheta_rad) == (0.0, 0.16, 0.0)
    low = command_from_action(-np.ones(3), limits)
    high = command_from_action(np.ones(3), limits)
    assert (low.sx_m, low.sy_m, low.stheta_rad) == pytest.approx(
        (limits.sx_min_m, limits.sy_min_m, -limits.stheta_max_rad)
    )
    assert (high.sx_m, high.sy_m, high.stheta_rad) == pytest.approx(
        (limits.sx_max_m, limits.sy_max_m, limits.stheta_max_rad)
    )
    assert command_from_action(FORWARD_ACTION, limits).sx_m == pytest.approx(SX_FORWARD_M)
    for a in (np.array([-0.5, 0.3, 0.9]), np.array([0.7, -0.2, -1.0])):
        assert action_from_command(command_from_action(a, limits), limits) == pytest.approx(a)


def test_velocity_command_alternates_width_to_side_step() -> None:
    limits, step_s = StepLimits(), 0.8
    forward = command_from_velocity(np.array([0.25, 0.0, 0.1]), step_s, limits, "left")
    assert (forward.sx_m, forward.sy_m, forward.stheta_rad) == pytest.approx((0.2, 0.16, 0.08))
    leading = command_from_velocity(np.array([0.0, 0.05, 0.0]), step_s, limits, "left")
    trailing = command_from_velocity(np.array([0.0, 0.05, 0.0]), step_s, limits, "right")
    assert leading.sy_m == pytest.approx(0.16 + 2 * 0.05 * step_s)
    assert trailing.sy_m == pytest.approx(0.16)
    fast = command_from_velocity(np.array([5.0, 0.0, -5.0]), step_s, limits, "left")
    assert (fast.sx_m, fast.stheta_rad) == (limits.sx_max_m, -limits.stheta_max_rad)


# ---------------------------------------------------------------------- gymnasium API
@pytest.mark.parametrize("action_mode", ["command", "joint_residual"])
def test_check_env(action_mode: str) -> None:
    env = HRP2LWalkEnv(action_mode=action_mode)
    with pytest.warns(UserWarning, match="infinity"):  # the unbounded Box, as in Humanoid
        check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (sum(n for _, n in OBSERVATION_LAYOUT),)
    assert env.action_space.shape == ((3,) if action_mode == "command" else (12,))
    env.close()


def test_rgb_array_frames_have_the_declared_size() -> None:
    env = HRP2LWalkEnv(render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    env.close()
    assert frame.shape == (120, 160, 3)
    assert frame.dtype == np.uint8
    assert frame.std() > 0  # not a blank frame


def test_same_seed_same_observations() -> None:
    def rollout(env: HRP2LWalkEnv) -> list[np.ndarray]:
        rng = np.random.default_rng(5)
        obs, _ = env.reset(seed=7)
        out = [obs]
        for _ in range(50):
            obs, *_ = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
            out.append(obs)
        return out

    first = HRP2LWalkEnv(decision_period_s=0.05, reset_noise_scale=0.01)
    second = HRP2LWalkEnv(decision_period_s=0.05, reset_noise_scale=0.01)
    a, b, again = rollout(first), rollout(second), rollout(first)
    for x, y, z in zip(a, b, again, strict=True):
        assert np.array_equal(x, y)
        assert np.array_equal(x, z)
    assert not np.array_equal(a[0], first.reset(seed=8)[0])  # the seed matters


def test_observation_is_a_copy() -> None:
    env = HRP2LWalkEnv()
    obs, _ = env.reset(seed=0)
    kept = obs.copy()
    env.step(FORWARD_ACTION)
    assert np.array_equal(obs, kept)


def test_reset_options_set_the_target_velocity() -> None:
    env = HRP2LWalkEnv()
    obs, info = env.reset(seed=0, options={"target_velocity": [0.1, 0.0, 0.05]})
    assert obs[env.observation_structure["target_velocity"]] == pytest.approx([0.1, 0.0, 0.05])
    assert info["target_velocity"] == pytest.approx([0.1, 0.0, 0.05])
    with pytest.raises(ConfigError, match="unknown reset option"):
        env.reset(options={"speed": 1.0})
    with pytest.raises(ConfigError, match="target_velocity"):
        env.reset(options={"target_velocity": [0.1, math.nan, 0.0]})


def test_bad_configuration_is_rejected() -> None:
    with pytest.raises(ConfigError, match="whole multiple"):
        HRP2LWalkEnv(decision_period_s=0.0123)
    with pytest.raises(ConfigError, match="action_mode"):
        HRP2LWalkEnv(action_mode="torque")
    with pytest.raises(ConfigError, match="target_velocity"):
        HRP2LWalkEnv(target_velocity=(0.1, 0.0))  # type: ignore[arg-type]
    with pytest.raises(LogError, match="cannot create log_path"):
        HRP2LWalkEnv(log_path="/proc/walker-logs")


def test_log_path_is_made_when_missing(tmp_path: Path) -> None:
    env = HRP2LWalkEnv(log_path=tmp_path / "new" / "logs")
    env.reset(seed=0)
    env.step(np.zeros(3, dtype=np.float32))
    env.close()
    assert list((tmp_path / "new" / "logs").glob("episode_*.mcap"))


# ---------------------------------------------------------------------- actions
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_actions_raise(bad: float) -> None:
    env = HRP2LWalkEnv()
    env.reset(seed=0)
    with pytest.raises(ActionError, match="NaN or inf"):
        env.step(np.array([0.0, bad, 0.0], dtype=np.float32))


def test_wrong_shape_raises() -> None:
    env = HRP2LWalkEnv(action_mode="joint_residual")
    env.reset(seed=0)
    with pytest.raises(ActionError, match=r"shape \(3,\); expected \(12,\)"):
        env.step(np.zeros(3, dtype=np.float32))


def test_out_of_range_actions_are_clipped() -> None:
    clipped, raw = HRP2LWalkEnv(), HRP2LWalkEnv()
    clipped.reset(seed=3)
    raw.reset(seed=3)
    for _ in range(10):
        obs_clipped, r_clipped, *_ = clipped.step(np.array([1.0, -1.0, 0.5], dtype=np.float32))
        obs_raw, r_raw, *_ = raw.step(np.array([4.0, -2.5, 0.5], dtype=np.float32))
        assert np.array_equal(obs_clipped, obs_raw)
        assert r_clipped == r_raw


def test_joint_residual_reaches_the_references() -> None:
    env = HRP2LWalkEnv(action_mode="joint_residual", residual_scale_rad=0.02)
    env.reset(seed=0)
    action = np.linspace(-1, 1, 12).astype(np.float32)
    env.step(action)
    assert env.sim.joint_residual == pytest.approx(0.02 * action)


# ---------------------------------------------------------------------- walking
def test_constant_command_walks_forward() -> None:
    env = HRP2LWalkEnv(target_velocity=(0.25, 0.0, 0.0))
    _, info = env.reset(seed=0)
    x0 = info["x_position"]
    for _ in range(200):  # 20 s
        _, reward, terminated, _, info = env.step(FORWARD_ACTION)
        assert not terminated, info["fall_reason"]
        assert math.isfinite(reward)
    assert info["sim_time_s"] == pytest.approx(20.0)
    assert info["x_position"] - x0 > MIN_FORWARD_PROGRESS_M


def test_zero_action_steps_in_place() -> None:
    env = HRP2LWalkEnv()
    _, info = env.reset(seed=0)
    x0 = info["x_position"]
    for _ in range(100):  # 10 s, about 11 steps
        _, _, terminated, _, info = env.step(np.zeros(3, dtype=np.float32))
        assert not terminated, info["fall_reason"]
    assert env.sim.planner.steps_taken >= 8
    assert abs(info["x_position"] - x0) < IN_PLACE_DRIFT_M


def test_random_actions_never_raise() -> None:
    # 2,000 decisions of 0.05 s (100 s simulated, about 30 s here) through the registered
    # env and its TimeLimit; falls end an episode and are reset, never raised.
    env = gymnasium.make(registration.ENV_ID, decision_period_s=0.05)
    env.action_space.seed(0)
    obs, _ = env.reset(seed=0)
    episodes = 1
    for _ in range(2000):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert math.isfinite(reward)
        if terminated:
            assert info["fell"] and info["fall_reason"]
        if terminated or truncated:
            obs, _ = env.reset()
            episodes += 1
    env.close()
    assert episodes >= 2  # the 1,000-step time limit truncates at least once


def test_a_fall_terminates_without_raising(tmp_path: Path) -> None:
    # Random residuals of 0.2 rad on every joint topple the robot within seconds.
    env = HRP2LWalkEnv(action_mode="joint_residual", residual_scale_rad=0.2, log_path=tmp_path)
    standing, _ = env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(100):
        obs, _, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated:
            break
    assert terminated and not truncated
    assert info["fell"] and "pelvis" in info["fall_reason"]
    assert info["reward_healthy"] == 0.0
    assert np.all(np.isfinite(obs))
    assert np.array_equal(env.reset(seed=0)[0], standing)  # nothing of the fall remains
    env.close()
    events = read_log(tmp_path / "episode_0000.mcap").events
    assert [e["kind"] for e in events[-2:]] == ["fall", "end"]
    assert events[-1]["detail"] == "fall"


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_envs(mode: str) -> None:
    envs = gymnasium.make_vec(registration.ENV_ID, num_envs=2, vectorization_mode=mode)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 60)
    envs.action_space.seed(0)
    for _ in range(3):
        obs, reward, terminated, truncated, _ = envs.step(envs.action_space.sample())
    assert obs.shape == (2, 60) and reward.shape == (2,)
    assert not terminated.any() and not truncated.any()
    envs.close()


def test_registration_is_idempotent() -> None:
    registration.register_envs()
    registration.register_envs()
    assert gymnasium.spec(registration.ENV_ID).max_episode_steps == 1000


# ---------------------------------------------------------------------- logging
def test_episode_log_reads_back(tmp_path: Path) -> None:
    env = HRP2LWalkEnv(log_path=tmp_path, target_velocity=(0.1, 0.0, 0.0))
    env.reset(seed=0)
    for _ in range(10):
        env.step(FORWARD_ACTION)
    env.reset(seed=1)  # ends episode 0, starts episode 1
    env.step(FORWARD_ACTION)
    env.close()
    log = read_log(tmp_path / "episode_0000.mcap")
    assert not log.truncated
    assert len(log.states) == len(log.joints) == 10 * 20
    assert any(plan["steps"] for plan in log.footsteps)
    kinds = [e["kind"] for e in log.events]
    assert kinds[0] == "start" and kinds[-1] == "end"
    assert {"command", "regenerate"} <= set(kinds)
    assert log.events[-1]["detail"] == "reset"
    assert set(log.metadata) >= {"scenario", "version", "model_sha256", "sole_size_m"}
    assert 'action_mode = "command"' in log.metadata["scenario"]
    assert log.sole_size_m == pytest.approx(env.robot.sole_size_m)
    second = read_log(tmp_path / "episode_0001.mcap")
    assert second.events[-1] == {"t": pytest.approx(0.1), "kind": "end", "detail": "closed"}


def test_a_scenario_puts_the_env_on_its_terrain_and_walk() -> None:
    """``scenario=`` builds the file's terrain into the env's model and walks with its
    [walk] and [stabilizer]; commanded forward, the robot climbs the stairs."""
    stairs = Path(__file__).parents[2] / "scenarios" / "terrain" / "stairs_fitted.toml"
    env = gymnasium.make("walker/Walk-v0", scenario=str(stairs)).unwrapped
    assert env.model.ngeom > HRP2LWalkEnv().model.ngeom
    assert env.sim.walk.com_height_m == pytest.approx(0.70) and env.sim.walk.max_steps is None
    env.reset(seed=0)
    pelvis_z0 = float(env.data.xpos[env.robot.pelvis_body][2])
    for _ in range(110):  # 11 s of 1 s steps at 0.2 m: up the four risers
        _, _, terminated, _, info = env.step(FORWARD_ACTION)
        assert not terminated, info["fall_reason"]
    assert float(env.data.xpos[env.robot.pelvis_body][2]) > pelvis_z0 + 0.3


def test_a_bad_scenario_for_the_env_is_one_error(tmp_path: Path) -> None:
    from walker.errors import ScenarioError

    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\ndescription = "x"\nduration_s = -1.0\n')
    with pytest.raises(ScenarioError, match="duration_s"):
        HRP2LWalkEnv(scenario=bad)
    stairs = Path(__file__).parents[2] / "scenarios" / "terrain" / "stairs_fitted.toml"
    with pytest.raises(ConfigError, match="cannot be combined"):
        HRP2LWalkEnv(
            scenario=stairs, xml_file=Path(__file__).parents[2] / "models" / "hrp2l" / "hrp2l.xml"
        )
