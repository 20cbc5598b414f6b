"""Every robot of ``models/``: built from its description, kinematics checked against
MuJoCo, the numeric leg IK against the closed form, errors in one line, scenarios mapped
onto another robot, and the env on any robot."""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from walker.control.multibody import MultibodyZmp, midpoints_filled, solved_samples
from walker.control.simulation import robot_step_limits
from walker.errors import EXIT_BAD_INPUT, DescriptionError, ModelError, ScenarioError
from walker.frontends.plan import home_stance, offline_regenerations
from walker.model import SIDES, RobotModel
from walker.planning.online import OnlinePlanner
from walker.retarget import scenario_for_robot
from walker.robots import find_description, models_dir, robot_names
from walker.robots.builder import COLLISION_GROUP, SOLE_GEOM, build_legs_model
from walker.robots.description import load_description, parse_description
from walker.robots.leg_ik import NumericLegIk, chain_forward, leg_ik, rot_z
from walker.scenario import load_scenario, parse_scenario

pytestmark = pytest.mark.sim

ROBOTS = ("hrp2l", "talos", "g1")
SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
ANGLE_TOL_RAD = 1e-6
"""Closed form and numeric IK agree to this, rad."""
POSE_TOL = 1e-9
"""The chain's forward kinematics and MuJoCo's agree to this, m and rad."""


@pytest.fixture(scope="module", params=ROBOTS)
def any_robot(request: pytest.FixtureRequest) -> RobotModel:
    return RobotModel(robot=request.param)


def test_every_robot_folder_is_listed() -> None:
    assert set(ROBOTS) <= set(robot_names())
    for name in ROBOTS:
        assert (models_dir() / name / "README.md").is_file()


# ------------------------------------------------------------------- built models


def test_the_builder_adds_what_walker_needs(any_robot: RobotModel) -> None:
    robot, m = any_robot, any_robot.model
    free = m.jnt_type[robot.root_joint]
    assert (
        free == mujoco.mjtJoint.mjJNT_FREE and m.jnt_bodyid[robot.root_joint] == robot.pelvis_body
    )
    hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    actuated = {int(m.actuator_trnid[i, 0]) for i in range(m.nu)}
    assert set(hinges) == actuated, "a position servo on every joint"
    assert len(robot.joint_names) == 12 == len(set(robot.joint_names))
    for side in SIDES:
        assert m.site_bodyid[robot.ft_site[side]] == robot.foot_body[side]
        assert m.geom_bodyid[robot.sole_geom[side]] == robot.foot_body[side]
    assert m.opt.timestep == pytest.approx(0.001)


def test_only_the_soles_and_the_floor_collide(any_robot: RobotModel) -> None:
    m = any_robot.model
    colliding = {
        m.geom(g).name for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]
    }
    assert colliding == {"floor", SOLE_GEOM["left"], SOLE_GEOM["right"]}
    if any_robot.description.source.urdf is not None:
        # The meshes are visual only; the sole boxes are the collision class, and
        # nothing keeps the two soles from touching each other.
        assert all(m.geom_group[any_robot.sole_geom[s]] == COLLISION_GROUP for s in SIDES)
        assert m.nexclude == 0


def test_the_home_keyframe_stands_on_flat_soles(any_robot: RobotModel) -> None:
    robot, m = any_robot, any_robot.model
    data = mujoco.MjData(m)
    robot.reset_home(data)
    for side in SIDES:
        site = robot.sole_site[side]
        assert abs(data.site_xpos[site][2]) < 1e-6
        assert data.site_xmat[site][8] == pytest.approx(1.0, abs=1e-9)  # level
    if robot.description.home_com_height_m is not None:  # solved by the builder
        com = data.subtree_com[robot.pelvis_body]
        assert com[2] == pytest.approx(robot.description.home_com_height_m, abs=1e-6)
        assert abs(com[0]) < 1e-6  # over the middle of the soles


def test_every_robot_stands_a_second_under_noisy_servos(any_robot: RobotModel) -> None:
    """Menagerie's check: step the scene under noisy controls, no MuJoCo warning."""
    robot, m = any_robot, any_robot.model
    data = mujoco.MjData(m)
    robot.reset_home(data)
    home_ctrl = data.ctrl.copy()
    rng = np.random.default_rng(0)
    start = data.xpos[robot.pelvis_body].copy()
    for _ in range(100):
        data.ctrl[:] = home_ctrl + rng.normal(0.0, 0.01, m.nu)
        mujoco.mj_step(m, data, nstep=10)
    assert not any(w.number for w in data.warning)
    assert abs(data.xpos[robot.pelvis_body][2] - start[2]) < 0.01  # still standing
    assert data.xmat[robot.pelvis_body][8] > math.cos(math.radians(5.0))  # upright


# ------------------------------------------------------------------- leg kinematics


def test_the_legs_forward_kinematics_is_mujocos(any_robot: RobotModel) -> None:
    robot, m = any_robot, any_robot.model
    data = mujoco.MjData(m)
    rng = np.random.default_rng(1)
    for side in SIDES:
        chain = robot.chain[side]
        q = rng.uniform(chain.lower_rad, chain.upper_rad, (5, 6))
        R, p, _, _ = chain_forward(chain, q)
        for k in range(5):
            data.qpos[:] = robot.home_qpos
            data.qpos[robot.joint_qpos[6 * SIDES.index(side) : 6 * SIDES.index(side) + 6]] = q[k]
            mujoco.mj_kinematics(m, data)
            R_pelvis = data.xmat[robot.pelvis_body].reshape(3, 3)
            site = robot.sole_site[side]
            p_mj = R_pelvis.T @ (data.site_xpos[site] - data.xpos[robot.pelvis_body])
            R_mj = R_pelvis.T @ data.site_xmat[site].reshape(3, 3)
            assert np.abs(p[k] - p_mj).max() < POSE_TOL
            assert np.abs(R[k] - R_mj).max() < POSE_TOL


def _horizon_targets(robot: RobotModel) -> dict[str, tuple[np.ndarray, ...]]:
    """Pelvis and sole targets of a real three-step forward horizon, per side."""
    scenario = scenario_for_robot(load_scenario(SCENARIOS / "forward.toml"), robot)
    config = scenario.walk.for_model(robot.home_com_height_m, -float(robot.model.opt.gravity[2]))
    multibody = MultibodyZmp(robot, iterations=0)
    left, right, com_xy = home_stance(robot)
    limits = robot_step_limits(robot, float(np.linalg.norm(left.xy - right.xy)))
    planner = OnlinePlanner(config, limits, left, right, com_xy, config.first_swing, 10)
    pattern = [r.pattern for r in offline_regenerations(scenario, planner)][2]
    pos, yaw = multibody.pelvis_trajectory(pattern)
    feet = {"left": pattern.sampled.left_foot, "right": pattern.sampled.right_foot}
    return {s: (pos, rot_z(yaw), feet[s][:, :3], rot_z(feet[s][:, 3])) for s in SIDES}


@pytest.mark.parametrize("name", ["hrp2l", "talos"])
def test_the_numeric_leg_ik_agrees_with_the_closed_form(name: str) -> None:
    robot = RobotModel(robot=name)
    assert robot.leg is not None, f"{name}'s legs have HRP-2's structure"
    for side, (pos, R_pelvis, sole, R_sole) in _horizon_targets(robot).items():
        leg = robot.leg[side]
        hip = pos + R_pelvis @ leg.hip_in_pelvis_m
        ankle = sole + R_sole @ leg.ankle_in_sole_m
        closed = leg_ik(hip, R_pelvis, ankle, R_sole, leg.thigh_m, leg.shank_m)
        numeric = NumericLegIk(robot.chain[side]).solve(pos, R_pelvis, sole, R_sole)
        assert np.abs(numeric - closed).max() < ANGLE_TOL_RAD


def test_the_numeric_leg_ik_reaches_g1s_targets() -> None:
    """G1's hips are offset and tilted: no closed form; the numeric IK lands the sole."""
    robot = RobotModel(robot="g1")
    assert robot.leg is None
    for side, (pos, R_pelvis, sole, R_sole) in _horizon_targets(robot).items():
        ik = NumericLegIk(robot.chain[side])
        q = ik.solve(pos, R_pelvis, sole, R_sole)
        R, p, _, _ = chain_forward(robot.chain[side], q)
        p_world = pos + np.einsum("nij,nj->ni", R_pelvis, p)
        assert np.abs(p_world - sole).max() < 1e-8
        assert np.abs(R_pelvis @ R - R_sole).max() < 1e-8
        assert (q >= robot.chain[side].lower_rad - 1e-9).all()
        assert (q <= robot.chain[side].upper_rad + 1e-9).all()


def test_midpoints_are_exact_for_cubics_inside() -> None:
    for n in (9, 10, 33):
        t = np.arange(n, dtype=float)
        f = 0.3 * t**3 - t**2 + 2.0 * t
        filled = midpoints_filled(f[solved_samples(n)][:, None], n)[:, 0]
        # Catmull-Rom between the second and the second-to-last solved samples.
        assert np.abs(filled[3:-3] - f[3:-3]).max() < 1e-9


def test_the_legs_only_model_has_the_full_models_inverse_dynamics() -> None:
    """The welded upper body: the same ground wrench for the same leg motion."""
    robot = RobotModel(robot="talos")
    legs = build_legs_model(robot.description)
    full = robot.model
    for model in (legs, full):
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    rng = np.random.default_rng(2)
    d_full, d_legs = mujoco.MjData(full), mujoco.MjData(legs)
    d_full.qpos[:] = robot.home_qpos
    d_full.qpos[robot.joint_qpos] += rng.normal(0, 0.1, 12)
    d_full.qvel[robot.joint_dof] = rng.normal(0, 0.5, 12)
    d_full.qacc[robot.joint_dof] = rng.normal(0, 2.0, 12)
    d_full.qacc[robot.root_dof : robot.root_dof + 6] = rng.normal(0, 1.0, 6)
    for name in robot.joint_names:
        jf, jl = full.joint(name).id, legs.joint(name).id
        d_legs.qpos[legs.jnt_qposadr[jl]] = d_full.qpos[full.jnt_qposadr[jf]]
        d_legs.qvel[legs.jnt_dofadr[jl]] = d_full.qvel[full.jnt_dofadr[jf]]
        d_legs.qacc[legs.jnt_dofadr[jl]] = d_full.qacc[full.jnt_dofadr[jf]]
    d_legs.qpos[:7] = d_full.qpos[robot.root_qpos : robot.root_qpos + 7]
    d_legs.qacc[:6] = d_full.qacc[robot.root_dof : robot.root_dof + 6]
    mujoco.mj_inverse(full, d_full)
    mujoco.mj_inverse(legs, d_legs)
    base_full = d_full.qfrc_inverse[robot.root_dof : robot.root_dof + 6]
    assert np.abs(d_legs.qfrc_inverse[:6] - base_full).max() < 1e-6 * np.abs(base_full).max()


# ------------------------------------------------------------------- descriptions


def _description_text(name: str) -> str:
    return (models_dir() / name / "robot.toml").read_text(encoding="utf-8")


def test_a_misspelled_joint_is_named_with_the_models_joints(tmp_path: Path) -> None:
    text = _description_text("g1").replace('"left_knee_joint"', '"left_kne_joint"')
    path = tmp_path / "g1" / "robot.toml"
    path.parent.mkdir()
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ModelError) as info:
        RobotModel(robot=load_description(path))
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: legs.left: no joint 'left_kne_joint' in the model")
    assert "its joints:" in message and "left_knee_joint" in message


def test_a_robot_whose_package_is_missing_names_the_extra(tmp_path: Path) -> None:
    text = _description_text("talos").replace(
        'package = "example-robot-data"', 'package = "no-such-robot-package"'
    )
    description = parse_description(text, tmp_path / "talos" / "robot.toml")
    with pytest.raises(ModelError, match=r"not installed; install the robots extra: pip install"):
        RobotModel(robot=description)


def test_a_robot_named_unlike_its_folder_is_refused(tmp_path: Path) -> None:
    text = _description_text("hrp2l").replace('name = "hrp2l"', 'name = "../../etc/passwd"')
    with pytest.raises(DescriptionError, match=r"name: must be the robot's folder name, 'hrp2l'"):
        parse_description(text, tmp_path / "hrp2l" / "robot.toml")


def test_a_robot_folder_is_walked_by_its_path(tmp_path: Path) -> None:
    folder = tmp_path / "mine"
    shutil.copytree(models_dir() / "hrp2l", folder)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text().replace('name = "hrp2l"', 'name = "mine"'))
    robot = RobotModel(robot=find_description(f"{folder}/"))
    assert robot.name == "mine" and robot.description.path == toml.resolve()
    with pytest.raises(DescriptionError, match="no robot.toml at"):
        find_description(str(tmp_path / "nowhere") + "/")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t + '\n[walk.stabilizer]\nbogus = 1\n', "walk.stabilizer.bogus: unknown key"),
        (lambda t: t + '\n[walk.stabilizer]\ndcm_gain = "x"\n',
         "walk.stabilizer.dcm_gain: must be a number, got 'x'"),
        (lambda t: t + '\n[walk.stabilizer]\ndcm_gain = 0.5\n', "walk.stabilizer.dcm_gain: got"),
        (lambda t: t.replace('"left_hip_yaw", "left_hip_roll"', '"left_hip_roll", "left_hip_yaw"'),
         "legs.left: joint 'left_hip_yaw' is not below 'left_hip_roll_link'"),
        (lambda t: t.replace("left = [", "LEFT = [").replace("right = [", "left = [")
         .replace("LEFT = [", "right = ["), "legs: the left leg's joints are on the right"),
        (lambda t: t.replace("stheta_max_deg = 30.0", "stheta_max_deg = 95.0"),
         "walk.reach.stheta_max_deg: got 95 deg; allowed (0, 90) deg"),
    ],
)  # fmt: skip
def test_a_description_is_checked_against_the_gains_and_the_model(
    tmp_path: Path, edit: Any, message: str
) -> None:
    folder = tmp_path / "hrp2l"
    shutil.copytree(models_dir() / "hrp2l", folder)
    toml = folder / "robot.toml"
    toml.write_text(edit(toml.read_text()))
    with pytest.raises(DescriptionError) as info:
        RobotModel(robot=load_description(toml))
    assert str(info.value).startswith(f"{toml}: ") and message in str(info.value)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda x: x.replace('timestep="0.001"', 'timestep="0"'),
         "option timestep must be positive, got 0"),
        (lambda x: x.replace('mass="6.0"', 'mass="nan"', 1), "has a mass that is not finite"),
    ],
)  # fmt: skip
def test_a_model_files_problem_names_the_model_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, edit: Any, message: str
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning on the NaN to MUJOCO_LOG.TXT
    folder = tmp_path / "hrp2l"
    shutil.copytree(models_dir() / "hrp2l", folder)
    xml = folder / "hrp2l.xml"
    xml.write_text(edit(xml.read_text()))
    with pytest.raises(ModelError) as info:
        RobotModel(robot=load_description(folder / "robot.toml"))
    assert str(info.value).startswith(f"{folder / 'scene.xml'}: ") and message in str(info.value)


def test_an_unknown_robot_lists_the_installed_ones() -> None:
    with pytest.raises(DescriptionError, match="no such robot; installed: g1, hrp2l, talos"):
        RobotModel(robot="asimo")


# ------------------------------------------------------------------- scenarios


def test_a_scenario_is_mapped_onto_a_smaller_robot() -> None:
    hrp2l, g1 = RobotModel(), RobotModel(robot="g1")
    scenario = load_scenario(SCENARIOS / "joystick.toml")
    mapped = scenario_for_robot(scenario, g1)
    assert mapped.robot == "g1" and scenario.robot == "hrp2l"
    source, target = robot_step_limits(hrp2l), robot_step_limits(g1)
    for before, after in zip(scenario.commands, mapped.commands, strict=True):
        b, a = before.params, after.params
        assert after.t_s == before.t_s and a.stop == b.stop
        if b.stop:
            continue
        assert target.sx_min_m <= a.sx_m <= target.sx_max_m
        assert target.sy_min_m <= a.sy_m <= target.sy_max_m
        if b.sx_m > 0:
            assert a.sx_m == pytest.approx(b.sx_m * target.sx_max_m / source.sx_max_m)
        if abs(b.sy_m - source.stance_width_m) < 1e-9:
            assert a.sy_m == pytest.approx(target.stance_width_m)
        assert a.stheta_rad == pytest.approx(
            b.stheta_rad * target.stheta_max_rad / source.stheta_max_rad
        )
    push = scenario_for_robot(load_scenario(SCENARIOS / "push_swing_side.toml"), g1).pushes[0]
    assert push.body == g1.pelvis_name
    assert push.force_n[1] == pytest.approx(-360.0 * g1.total_mass_kg / hrp2l.total_mass_kg)
    low = scenario_for_robot(load_scenario(SCENARIOS / "low_walk.toml"), g1).walk.com_height_m
    lo, hi = g1.description.com_height_band_m
    assert lo <= low < g1.home_com_height_m


def test_a_command_beyond_the_named_robots_reach_is_refused() -> None:
    text = 'name = "x"\ndescription = "x"\nduration_s = 2.0\nrobot = "g1"\n'
    text += "[[command]]\nt_s = 0.0\nsx_m = 0.3\n"
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, "g1.toml")
    assert str(info.value) == (
        "g1.toml: command[0].sx_m: sx = 0.3 m is beyond the reach of g1; allowed [-0.15, 0.22] m"
    )
    with pytest.raises(ScenarioError, match="no robot 'asimo'; installed: g1, hrp2l, talos"):
        parse_scenario(text.replace('"g1"', '"asimo"'), "x.toml")


def test_the_cli_refuses_a_command_beyond_reach(tmp_path: Path, capsys) -> None:
    from walker.cli import main

    path = tmp_path / "far.toml"
    path.write_text(
        'name = "far"\ndescription = "x"\nduration_s = 2.0\nrobot = "g1"\n'
        "[[command]]\nt_s = 0.0\nsy_m = 0.5\n",
        encoding="utf-8",
    )
    code = main(["run", str(path), "--log", str(tmp_path / "far.mcap")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == EXIT_BAD_INPUT
    assert len(err) == 1 and "beyond the reach of g1; allowed [0.2, 0.32] m" in err[0]


# ------------------------------------------------------------------- the env


@pytest.mark.parametrize("name", ["talos", "g1"])
def test_the_env_walks_any_robot(name: str) -> None:
    env = gym.make("walker.envs:walker/Walk-v0", robot=name)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    total = 0.0
    for _ in range(20):
        obs, reward, terminated, truncated, info = env.step(
            np.array([0.5, 0.0, 0.0], dtype=np.float32)
        )
        total += float(reward)
        assert not terminated, info.get("fall_reason")
    assert math.isfinite(total)
    assert env.unwrapped.robot.name == name
    env.close()


def test_a_description_keeps_its_numbers() -> None:
    g1 = load_description(models_dir() / "g1")
    assert g1.sole.length_m == 0.18 and g1.sole.width_m == 0.07
    assert dataclasses.asdict(g1.source)["package"] == "example-robot-data"
