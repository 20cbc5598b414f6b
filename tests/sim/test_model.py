"""The HRP-2L-like MJCF model: structure, masses, standing, noisy stepping, ZMP sensors."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from walker.control.measurement import ZmpSensors
from walker.model import SIDES, SOLE_GEOM, RobotModel
from walker.planning.geometry import signed_distance_inside, sole_corners
from walker.robots.builder import ROOT_JOINT

JOINT_NAMES = tuple(
    f"{side}_{joint}"
    for side in SIDES
    for joint in ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
)
"""The HRP-2L's leg joints, as its description names them."""

pytestmark = pytest.mark.sim

MASS_KG = 58.2  # the HRP-2L's mass (Kajita et al. 2014, §4.3)
MASS_TOLERANCE_KG = 0.3
SOLE_SIZE_M = (0.24, 0.14)
LENGTH_TOLERANCE_M = 1e-9
STANDING_S = 10.0
PELVIS_DRIFT_MAX_M = 5e-3
FOOT_TILT_MAX_RAD = math.radians(0.5)
NOISE_RAD = 0.02
# Ankle F/T ZMP against contact ZMP, sampled over the last second. Reached: ~3e-11 mm
# standing, 0.076 mm under the push: the contact sensor's net-force reduction reports a
# residual torque (0.01-0.03 N m per foot here) that its CoP point leaves out and the F/T
# sees (not rolling friction: the same with condim 3).
FT_AGREEMENT_STANDING_M = 1e-4
FT_AGREEMENT_PUSHED_M = 5e-4
PUSH_N = 30.0
AXES = {
    "hip_yaw": (0, 0, 1),
    "hip_roll": (1, 0, 0),
    "hip_pitch": (0, 1, 0),
    "knee": (0, 1, 0),
    "ankle_pitch": (0, 1, 0),
    "ankle_roll": (1, 0, 0),
}


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


def warnings_raised(data: mujoco.MjData) -> dict[str, int]:
    return {
        mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number
    }


def ft_contact_disagreement_m(sensors: ZmpSensors, data: mujoco.MjData) -> float:
    z = sensors.measure(data)
    assert z.zmp_ft is not None and z.zmp_contact is not None
    return float(np.linalg.norm(z.zmp_ft - z.zmp_contact))


def sole_yaw(data: mujoco.MjData, site: int) -> float:
    R = data.site_xmat[site].reshape(3, 3)
    return math.atan2(R[1, 0], R[0, 0])


def test_scene_compiles_with_a_floor(robot: RobotModel) -> None:
    m = robot.model
    assert m.geom("floor").type == mujoco.mjtGeom.mjGEOM_PLANE
    assert m.key("home").id == robot.home_key


def test_total_mass(robot: RobotModel) -> None:
    assert robot.total_mass_kg == pytest.approx(MASS_KG, abs=MASS_TOLERANCE_KG)
    assert float(np.sum(robot.model.body_mass)) == pytest.approx(robot.total_mass_kg, abs=1e-9)


def test_battery_and_dummy_weights(robot: RobotModel) -> None:
    m = robot.model
    assert m.body("battery").mass[0] == pytest.approx(11.4, abs=1e-9)
    assert m.body("upper_body_dummy").mass[0] == pytest.approx(22.6, abs=1e-9)
    for name in ("battery", "upper_body_dummy"):
        assert m.body(name).parentid[0] == robot.pelvis_body  # carried rigidly


def test_twelve_hinges_in_hrp2_order_and_the_free_joint(robot: RobotModel) -> None:
    m = robot.model
    assert m.njnt == 13
    assert m.joint(0).name == ROOT_JOINT
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    names = tuple(m.joint(i).name for i in range(1, m.njnt))
    assert names == JOINT_NAMES == robot.joint_names
    for i in range(1, m.njnt):
        assert m.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE
        axis = AXES[m.joint(i).name.split("_", 1)[1]]
        assert tuple(m.jnt_axis[i]) == pytest.approx(axis)
    # One position actuator per joint, named after it, in the same order.
    assert tuple(m.actuator(i).name for i in range(m.nu)) == JOINT_NAMES


def test_joint_ranges_are_read_in_degrees(robot: RobotModel) -> None:
    """The compiler's angle unit is explicit: the knee range is [-2, 150] deg."""
    knee = robot.joint_range[JOINT_NAMES.index("left_knee")]
    assert np.degrees(knee) == pytest.approx([-2.0, 150.0], abs=1e-9)


def test_sole_geometry(robot: RobotModel) -> None:
    m = robot.model
    assert robot.sole_size_m == pytest.approx(SOLE_SIZE_M, abs=LENGTH_TOLERANCE_M)
    for side in SIDES:
        geom = m.geom(SOLE_GEOM[side])
        assert geom.type == mujoco.mjtGeom.mjGEOM_BOX
        bottom = geom.pos[2] - geom.size[2]
        assert m.site(robot.sole_site[side]).pos[2] == pytest.approx(bottom, abs=1e-12)
        assert robot.leg[side].thigh_m == pytest.approx(0.30, abs=LENGTH_TOLERANCE_M)
        assert robot.leg[side].shank_m == pytest.approx(0.30, abs=LENGTH_TOLERANCE_M)
        assert robot.leg[side].ankle_to_sole_m == pytest.approx(0.10, abs=LENGTH_TOLERANCE_M)


def sole_contacts(model: mujoco.MjModel, data: mujoco.MjData) -> int:
    left, right = model.geom("left_sole").id, model.geom("right_sole").id
    return sum(
        1 for c in data.contact[: data.ncon] if {int(c.geom1), int(c.geom2)} == {left, right}
    )


def overlapping_feet(model: mujoco.MjModel) -> mujoco.MjData:
    """Pelvis in the air, the left leg swung under the right foot by its hip roll."""
    data = mujoco.MjData(model)
    data.qpos[2] = 1.5
    data.qpos[3] = 1.0
    data.qpos[model.jnt_qposadr[model.joint("left_hip_roll").id]] = math.radians(-13.0)
    mujoco.mj_forward(model, data)
    return data


def test_the_feet_collide_and_the_sensor_sees_it(robot: RobotModel) -> None:
    """No exclude between the feet: overlapping soles touch, and ``feet_contact`` says so."""
    m = robot.model
    assert m.nexclude == 0
    d = overlapping_feet(m)
    left, right = (d.geom_xpos[m.geom(f"{s}_sole").id] for s in SIDES)
    assert np.linalg.norm(left - right) < 0.05  # the soles do overlap
    assert sole_contacts(m, d) > 0
    mujoco.mj_forward(m, d)
    assert robot.sensor_data(d, "feet_contact")[0] > 0
    home = mujoco.MjData(m)
    robot.reset_home(home)
    assert robot.sensor_data(home, "feet_contact")[0] == 0


@pytest.fixture(scope="module")
def standing(robot: RobotModel) -> dict:
    """Ten seconds at home under the position servos holding the home targets."""
    m = robot.model
    d = mujoco.MjData(m)
    robot.reset_home(d)
    sensors = ZmpSensors(robot)
    ctrl = d.ctrl.copy()
    pelvis_start = d.xpos[robot.pelvis_body].copy()
    steps = int(round(STANDING_S / m.opt.timestep))
    disagreement = []
    for i in range(steps):
        mujoco.mj_step(m, d)
        if i >= steps - int(round(1.0 / m.opt.timestep)) and i % 10 == 0:
            disagreement.append(ft_contact_disagreement_m(sensors, d))
    np.testing.assert_array_equal(d.ctrl, ctrl)  # nothing moved the targets
    return {
        "data": d,
        "drift_m": float(np.linalg.norm(d.xpos[robot.pelvis_body] - pelvis_start)),
        "ft_disagreement_m": max(disagreement),
        "measurement": sensors.measure(d),
    }


def test_standing_holds_still_without_warnings(robot: RobotModel, standing: dict) -> None:
    assert standing["drift_m"] < PELVIS_DRIFT_MAX_M, f"pelvis moved {standing['drift_m']:.4g} m"
    assert warnings_raised(standing["data"]) == {}


def test_standing_feet_are_flat_with_the_cop_inside_each_sole(
    robot: RobotModel, standing: dict
) -> None:
    d = standing["data"]
    meas = standing["measurement"]
    for side in SIDES:
        site = robot.sole_site[side]
        z_axis = d.site_xmat[site].reshape(3, 3)[:, 2]
        assert math.acos(min(1.0, float(z_axis[2]))) < FOOT_TILT_MAX_RAD
        foot = meas.feet[side]
        assert foot.in_contact
        sole = sole_corners(d.site_xpos[site], sole_yaw(d, site), robot.sole_size_m)
        assert signed_distance_inside(foot.cop_world, sole) > 0.0, side
    weight_n = robot.total_mass_kg * 9.81
    total_n = sum(meas.feet[s].normal_force_n for s in SIDES)
    assert total_n == pytest.approx(weight_n, rel=1e-3)


def test_ft_zmp_agrees_with_contact_zmp_standing(standing: dict) -> None:
    assert standing["ft_disagreement_m"] < FT_AGREEMENT_STANDING_M, standing["ft_disagreement_m"]


def test_ft_zmp_agrees_with_contact_zmp_under_a_lateral_push(robot: RobotModel) -> None:
    m = robot.model
    d = mujoco.MjData(m)
    robot.reset_home(d)
    sensors = ZmpSensors(robot)
    d.xfrc_applied[robot.pelvis_body, 1] = PUSH_N
    steps = int(round(3.0 / m.opt.timestep))
    disagreement = []
    for i in range(steps):
        mujoco.mj_step(m, d)
        if i >= steps - int(round(1.0 / m.opt.timestep)) and i % 10 == 0:
            disagreement.append(ft_contact_disagreement_m(sensors, d))
    assert max(disagreement) < FT_AGREEMENT_PUSHED_M, max(disagreement)
    assert warnings_raised(d) == {}
    # Statics: moments about the ZMP balance, p_y = c_y + F h / (m g), with h the height
    # of the pelvis body's CoM, where MuJoCo applies xfrc_applied.
    zmp = sensors.measure(d).zmp_contact
    assert zmp is not None
    h = float(d.xipos[robot.pelvis_body][2])
    com_y = float(d.subtree_com[robot.pelvis_body][1])
    expected_m = com_y + PUSH_N * h / (robot.total_mass_kg * 9.81)
    assert zmp[1] == pytest.approx(expected_m, abs=FT_AGREEMENT_PUSHED_M)


def test_noisy_controls_raise_no_warning(robot: RobotModel) -> None:
    """Menagerie's CI check: one second of stepping under noisy controls."""
    m = robot.model
    d = mujoco.MjData(m)
    robot.reset_home(d)
    home = d.ctrl.copy()
    rng = np.random.default_rng(0)
    for _ in range(int(round(1.0 / m.opt.timestep))):
        d.ctrl[:] = home + rng.normal(0.0, NOISE_RAD, size=m.nu)
        mujoco.mj_step(m, d)
    assert warnings_raised(d) == {}
    assert np.all(np.isfinite(d.qpos))
