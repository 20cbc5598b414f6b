"""Stabilizer: polygon projection, DCM error, capture-point step offset, gains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker.control.stabilizer import FootInput, Stabilizer, StabilizerGains
from walker.errors import ConfigError
from walker.planning.geometry import project_into_polygon, signed_distance_inside

OMEGA = math.sqrt(9.81 / 0.8)
POSITION_TOLERANCE_M = 1e-12
MARGIN_M = 0.02
HALF_M = 0.1
SQUARE = np.array([[-HALF_M, -HALF_M], [HALF_M, -HALF_M], [HALF_M, HALF_M], [-HALF_M, HALF_M]])
# project_into_polygon shrinks by moving each vertex MARGIN_M towards the centroid (its
# documented approximation): a square's corners move along the diagonals, so its edges
# move in by MARGIN_M / sqrt(2).
SHRUNK_HALF_M = HALF_M - MARGIN_M / math.sqrt(2.0)
SHRUNK_SQUARE = SQUARE * (SHRUNK_HALF_M / HALF_M)


@pytest.mark.parametrize("point", [(0.0, 0.0), (0.05, -0.03), (-0.08, 0.08)])
def test_points_inside_the_shrunk_polygon_are_kept(point: tuple[float, float]) -> None:
    out = project_into_polygon(np.array(point), SQUARE, MARGIN_M)
    assert out == pytest.approx(point, abs=POSITION_TOLERANCE_M)


@pytest.mark.parametrize(
    ("point", "expected"),
    [
        ((0.3, 0.0), (SHRUNK_HALF_M, 0.0)),  # beyond an edge: straight in
        ((0.095, 0.02), (SHRUNK_HALF_M, 0.02)),  # inside, but within the margin
        ((-0.05, -0.4), (-0.05, -SHRUNK_HALF_M)),
        ((0.5, 0.5), (SHRUNK_HALF_M, SHRUNK_HALF_M)),  # beyond a corner: to the corner
    ],
)
def test_points_outside_go_to_the_nearest_point_of_the_shrunk_boundary(
    point: tuple[float, float], expected: tuple[float, float]
) -> None:
    out = project_into_polygon(np.array(point), SQUARE, MARGIN_M)
    assert out == pytest.approx(expected, abs=POSITION_TOLERANCE_M)
    assert abs(signed_distance_inside(out.tolist(), SHRUNK_SQUARE)) < POSITION_TOLERANCE_M
    # The result is inside the original polygon, at least margin / sqrt(2) from its edges.
    assert signed_distance_inside(out.tolist(), SQUARE) >= MARGIN_M / math.sqrt(2.0) - 1e-12


def test_projection_onto_a_rotated_sole() -> None:
    yaw = math.radians(30.0)
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[0.12, 0.07], [-0.12, 0.07], [-0.12, -0.07], [0.12, -0.07]])  # CCW
    polygon = local @ np.array([[c, -s], [s, c]]).T
    far = 1.0 * np.array([c, s])  # far ahead along the sole's x
    out = project_into_polygon(far, polygon, MARGIN_M)
    assert signed_distance_inside(out.tolist(), polygon) > 0.0
    # Along the sole's axis: forward of the centre, on it laterally.
    assert float(np.dot(out, [c, s])) > 0.1
    assert abs(float(np.dot(out, [-s, c]))) < POSITION_TOLERANCE_M


def test_degenerate_polygon_returns_the_point() -> None:
    out = project_into_polygon(np.array([1.0, 2.0]), np.zeros((0, 2)), MARGIN_M)
    assert out == pytest.approx([1.0, 2.0])


def test_dcm_error_is_position_plus_velocity_over_omega() -> None:
    stabilizer = Stabilizer(StabilizerGains(), OMEGA)
    com_meas = np.array([0.02, -0.01, 0.8])
    vel_meas = np.array([0.3, 0.1, 0.0])
    com_ref = np.array([0.01, 0.0, 0.8])
    vel_ref = np.array([0.2, -0.05, 0.0])
    expected = np.array([0.01 + 0.1 / OMEGA, -0.01 + 0.15 / OMEGA])
    error = stabilizer.dcm_error(com_meas, vel_meas, com_ref, vel_ref)
    assert error == pytest.approx(expected, abs=POSITION_TOLERANCE_M)


def test_step_offset_is_zero_within_the_ankle_reach() -> None:
    gains = StabilizerGains()
    stabilizer = Stabilizer(gains, OMEGA)
    within = np.array([0.6, 0.8]) * gains.ankle_reach_m
    assert np.all(stabilizer.step_offset(within, 0.5) == 0.0)
    disabled = Stabilizer(StabilizerGains(step_adjustment=False), OMEGA)
    assert np.all(disabled.step_offset(np.array([0.1, 0.0]), 0.5) == 0.0)


def test_step_offset_grows_as_exp_omega_t_beyond_the_reach() -> None:
    gains = StabilizerGains(max_step_offset_m=10.0)
    stabilizer = Stabilizer(gains, OMEGA)
    direction = np.array([0.6, -0.8])
    error = direction * (gains.ankle_reach_m + 0.01)
    for t_s in (0.0, 0.2, 0.5):
        offset = stabilizer.step_offset(error, t_s)
        expected = direction * 0.01 * math.exp(OMEGA * t_s)
        assert offset == pytest.approx(expected, abs=POSITION_TOLERANCE_M)
    ratio = np.linalg.norm(stabilizer.step_offset(error, 0.6)) / np.linalg.norm(
        stabilizer.step_offset(error, 0.1)
    )
    assert ratio == pytest.approx(math.exp(OMEGA * 0.5), rel=1e-12)


def test_step_offset_is_capped() -> None:
    gains = StabilizerGains(max_step_offset_m=0.15)
    offset = Stabilizer(gains, OMEGA).step_offset(np.array([0.0, 0.2]), 0.7)
    assert offset == pytest.approx([0.0, 0.15], abs=POSITION_TOLERANCE_M)


@pytest.mark.parametrize("dcm_gain", [1.0, 0.5, 0.0, -2.0])
def test_gains_reject_dcm_gain_at_most_one(dcm_gain: float) -> None:
    with pytest.raises(ConfigError, match="dcm_gain"):
        StabilizerGains(dcm_gain=dcm_gain)


def test_zmp_command_is_dcm_feedback_when_inside() -> None:
    gains = StabilizerGains(dcm_gain=2.5, ankle_damping=False)
    stabilizer = Stabilizer(gains, OMEGA)
    error = np.array([0.01, -0.004])
    out = stabilizer.update(0.005, np.array([0.0, 0.02]), error, SQUARE, feet={}, zmp_measured=None)
    assert out.zmp_command == pytest.approx([0.025, 0.01], abs=POSITION_TOLERANCE_M)
    assert out.dcm_error == pytest.approx(error)


# ---------------------------------------------------------------- feedback signs
# Each feedback path must move its output in the correcting direction: a sign slip in
# any of them leaves the exact-value tests above for the other paths green.
DT_S = 0.005
FZ_N = 500.0


def _foot(cop: tuple[float, float], yaw_rad: float = 0.0, fz_n: float = FZ_N) -> FootInput:
    return FootInput(True, fz_n, np.array(cop), yaw_rad)


@pytest.mark.parametrize("axis", [0, 1])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_dcm_feedback_moves_the_zmp_command_towards_the_dcm_error(axis: int, sign: float) -> None:
    stabilizer = Stabilizer(StabilizerGains(ankle_damping=False), OMEGA)
    error = np.zeros(2)
    error[axis] = sign * 0.01
    planned = np.zeros(2)
    out = stabilizer.update(DT_S, planned, error, SQUARE, feet={}, zmp_measured=None)
    assert np.sign(out.zmp_command[axis] - planned[axis]) == sign
    assert out.zmp_command[1 - axis] == pytest.approx(planned[1 - axis])


def _ankle_offsets(target_ahead_world: tuple[float, float], yaw_rad: float = 0.0) -> np.ndarray:
    """Left ankle (pitch, roll) after one period with the commanded ZMP off the CoP."""
    stabilizer = Stabilizer(StabilizerGains(force_difference=False), OMEGA)
    planned = np.array(target_ahead_world)  # no DCM error: p_cmd = the planned ZMP
    feet = {"left": _foot((0.0, 0.0), yaw_rad)}
    out = stabilizer.update(DT_S, planned, np.zeros(2), SQUARE, feet, zmp_measured=np.zeros(2))
    return out.ankle_offsets["left"]


def test_ankle_damping_pitches_the_toe_down_when_the_cop_target_is_ahead() -> None:
    # Docstring: a positive ankle pitch pushes the toe down (CoP forward).
    pitch, roll = _ankle_offsets((0.02, 0.0))
    assert pitch > 0.0
    assert roll == pytest.approx(0.0, abs=1e-15)
    pitch_back, _ = _ankle_offsets((-0.02, 0.0))
    assert pitch_back < 0.0


def test_ankle_damping_rolls_towards_a_lateral_cop_target() -> None:
    # Docstring: a positive ankle roll lifts the +y edge (CoP to -y); a target to +y
    # needs a negative roll.
    pitch, roll = _ankle_offsets((0.0, 0.02))
    assert roll < 0.0
    assert pitch == pytest.approx(0.0, abs=1e-15)
    _, roll_right = _ankle_offsets((0.0, -0.02))
    assert roll_right > 0.0


def test_ankle_damping_resolves_the_cop_error_in_the_sole_frame() -> None:
    # A sole turned 90 deg left: a world +y target is ahead of its toe (pitch, no roll).
    pitch, roll = _ankle_offsets((0.0, 0.02), yaw_rad=math.pi / 2.0)
    assert pitch > 0.0
    assert roll == pytest.approx(0.0, abs=1e-12)


def test_ankle_damping_off_leaves_the_offsets_at_zero() -> None:
    stabilizer = Stabilizer(StabilizerGains(ankle_damping=False), OMEGA)
    feet = {"left": _foot((0.0, 0.0))}
    out = stabilizer.update(
        DT_S, np.array([0.02, 0.02]), np.zeros(2), SQUARE, feet, zmp_measured=np.zeros(2)
    )
    assert np.all(out.ankle_offsets["left"] == 0.0)


@pytest.mark.parametrize(("heavy", "light"), [("left", "right"), ("right", "left")])
def test_foot_force_difference_raises_the_foot_that_carries_more_than_planned(
    heavy: str, light: str
) -> None:
    stabilizer = Stabilizer(StabilizerGains(ankle_damping=False), OMEGA)
    feet = {heavy: _foot((0.0, 0.0), fz_n=400.0), light: _foot((0.0, 0.0), fz_n=100.0)}
    planned = {"left": 250.0, "right": 250.0}
    out = stabilizer.update(DT_S, np.zeros(2), np.zeros(2), SQUARE, feet, np.zeros(2), planned)
    assert out.height_offsets[heavy] > 0.0
    assert out.height_offsets[light] == 0.0  # no foot is lowered below its plan
    # 300 N more than planned for one period: dz = 300 / D_z * dt.
    expected = 300.0 / StabilizerGains().force_damping_ns_m * DT_S
    assert out.height_offsets[heavy] == pytest.approx(expected, rel=1e-12)


def test_foot_force_difference_is_idle_when_the_forces_are_as_planned() -> None:
    stabilizer = Stabilizer(StabilizerGains(ankle_damping=False), OMEGA)
    feet = {"left": _foot((0.0, 0.0), fz_n=300.0), "right": _foot((0.0, 0.0), fz_n=200.0)}
    planned = {"left": 300.0, "right": 200.0}
    out = stabilizer.update(DT_S, np.zeros(2), np.zeros(2), SQUARE, feet, np.zeros(2), planned)
    assert out.height_offsets == {"left": 0.0, "right": 0.0}


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_step_offset_follows_the_dcm_error_beyond_the_reach(sign: float) -> None:
    gains = StabilizerGains()
    stabilizer = Stabilizer(gains, OMEGA)
    beyond = np.array([0.0, sign * (gains.ankle_reach_m + 0.02)])
    offset = stabilizer.step_offset(beyond, 0.3)
    assert np.sign(offset[1]) == sign
    assert offset[0] == pytest.approx(0.0, abs=1e-15)
    within = np.array([0.0, sign * 0.9 * gains.ankle_reach_m])
    assert np.all(stabilizer.step_offset(within, 0.3) == 0.0)
    assert np.all(Stabilizer(StabilizerGains(enabled=False), OMEGA).step_offset(beyond, 0.3) == 0)


@pytest.mark.sim
@pytest.mark.parametrize("dz_m", [0.004, -0.004])
def test_swing_sole_correction_lifts_a_sole_below_its_target(robot, dz_m: float) -> None:
    """The airborne sole below (above) its target gets a positive (negative) z correction."""
    from types import SimpleNamespace

    import mujoco

    from walker.control.targets import SwingSoleCorrection
    from walker.planning.support import SupportPhase

    data = mujoco.MjData(robot.model)
    robot.reset_home(data)
    mujoco.mj_forward(robot.model, data)
    soles = {}
    for side in ("left", "right"):
        site = robot.sole_site[side]
        R = data.site_xmat[site].reshape(3, 3)
        yaw = math.atan2(R[1, 0], R[0, 0])
        soles[side] = np.array([*data.site_xpos[site], yaw])
    soles["right"][2] += dz_m  # the target is dz above the measured right sole
    airborne = SimpleNamespace(feet={s: SimpleNamespace(in_contact=False) for s in soles})
    correction = SwingSoleCorrection(robot, time_constant_s=0.1, ankle_reach_m=0.025)
    correction.update(DT_S, SupportPhase.LEFT, soles, airborne, np.zeros(2), data)
    assert np.sign(correction.correction["right"][2]) == np.sign(dz_m)
    assert correction.correction["right"][2] == pytest.approx(dz_m * DT_S / 0.1, rel=1e-6)
    assert np.all(correction.correction["left"] == 0.0)  # the support sole: none
    # Pushed (DCM error beyond the reach): suspended, and the correction decays.
    before = abs(correction.correction["right"][2])
    correction.update(DT_S, SupportPhase.LEFT, soles, airborne, np.array([0.05, 0.0]), data)
    assert abs(correction.correction["right"][2]) < before


def test_cached_projection_is_project_into_polygon() -> None:
    """The stabilizer's per-polygon cache gives project_into_polygon's result exactly."""
    from walker.control.stabilizer import _PolygonProjection
    from walker.planning.geometry import support_polygon

    rng = np.random.default_rng(11)
    project = _PolygonProjection()
    for _ in range(200):
        soles = [tuple(rng.uniform(-0.2, 0.2, 2)) + (rng.uniform(-0.5, 0.5),)]
        if rng.random() < 0.5:
            soles.append(tuple(rng.uniform(-0.2, 0.2, 2)) + (rng.uniform(-0.5, 0.5),))
        polygon = support_polygon(soles, (0.2, 0.1))
        for _ in range(5):
            point = rng.uniform(-0.4, 0.4, 2)
            expected = project_into_polygon(point, polygon, MARGIN_M)
            np.testing.assert_array_equal(project(point, polygon, MARGIN_M), expected)


def test_the_dcm_gain_rises_beyond_the_ankle_reach_to_the_pushed_gain() -> None:
    gains = StabilizerGains(dcm_gain=1.2, dcm_gain_pushed=2.0, ankle_reach_m=0.025)
    assert gains.dcm_gain_at(0.0) == gains.dcm_gain_at(0.025) == 1.2
    assert gains.dcm_gain_at(0.0375) == pytest.approx(1.6)
    assert gains.dcm_gain_at(0.05) == gains.dcm_gain_at(1.0) == 2.0
    # A pushed gain below the tracking gain leaves the gain constant.
    assert StabilizerGains(dcm_gain=2.5).dcm_gain_at(1.0) == 2.5


def test_a_pushed_dcm_error_gets_the_pushed_gain() -> None:
    gains = StabilizerGains(ankle_damping=False, force_difference=False)
    stabilizer = Stabilizer(gains, OMEGA)
    polygon = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    for error, gain in ((0.01, 1.2), (0.1, 2.0)):
        out = stabilizer.update(DT_S, np.zeros(2), np.array([error, 0.0]), polygon, {}, None)
        assert out.zmp_command[0] == pytest.approx(gain * error)
