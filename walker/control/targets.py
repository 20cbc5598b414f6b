"""Targets for the IK from the pattern: the pelvis and soles at a sample, and the
swing-sole correction that keeps the airborne sole on its planned path.

placo's ``update_tasks(trajectory, t)`` in walker's terms: :func:`body_targets` reads the
pattern at one sample; every caller (the loop, the horizon's multi-body evaluation)
gets its pelvis the same way, from the CoM and the constant CoM offset in the pelvis.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np

from walker.control.measurement import ZmpMeasurement
from walker.control.vec import norm
from walker.model import SIDES, RobotModel
from walker.planning.pattern import Pattern
from walker.planning.support import SupportPhase
from walker.planning.swing import quintic_blend

SWING_CORRECTION_MAX = np.array([0.01, 0.01, 0.005, 0.02, 0.02])
"""Bounds of the swing-sole correction: x, y, z (m), roll, pitch (rad)."""
SWING_CORRECTION_RELEASE_S = 0.05
"""Time constant with which the correction decays once the sole is down, s."""
_MAX = SWING_CORRECTION_MAX.tolist()


@dataclass(frozen=True)
class BodyTargets:
    """Where the pattern wants the pelvis and the soles at one sample.

    Attributes:
        p_world_pelvis: Pelvis origin, shape (3,), m.
        pelvis_yaw_rad: Pelvis heading (the mean of the soles' headings).
        soles: Per side, sole centre x, y, z (m) and yaw (rad), shape (4,).
    """

    p_world_pelvis: np.ndarray
    pelvis_yaw_rad: float
    soles: dict[str, np.ndarray]


class BodyFrame(Protocol):
    """Where the pelvis sits relative to the CoM: what :func:`body_targets` reads of the
    multi-body model (:class:`~walker.control.multibody.MultibodyZmp`)."""

    com_in_pelvis_m: np.ndarray
    pelvis_height_m: float


def body_targets(
    pattern: Pattern, k: int, multibody: BodyFrame, pelvis_height_offset_m: float = 0.0
) -> BodyTargets:
    """The pelvis and sole targets at sample ``k`` (clamped to the horizon).

    ``pelvis_height_offset_m`` is added to the pelvis height (the start-up transition to
    a new CoM height, :func:`height_offset_m`).

    The pelvis follows the cart: :math:`p_{pelvis} = c - R_z(\\psi)\\, r_{com/pelvis}`
    with the CoM offset :math:`r_{com/pelvis}` held constant (docs/method.md,
    "The multi-body correction").
    """
    s = pattern.sampled
    k = min(k, len(pattern.t) - 1)
    # pelvis_yaw on one sample, on floats (Python's float % is numpy's remainder).
    left_yaw, right_yaw = float(s.left_foot[k, 3]), float(s.right_foot[k, 3])
    yaw = left_yaw + 0.5 * ((right_yaw - left_yaw + math.pi) % (2.0 * math.pi) - math.pi)
    c, si = math.cos(yaw), math.sin(yaw)
    offset = multibody.com_in_pelvis_m
    pelvis = np.array(
        [
            pattern.com[k, 0] - (c * offset[0] - si * offset[1]),
            pattern.com[k, 1] - (si * offset[0] + c * offset[1]),
            multibody.pelvis_height_m + pelvis_height_offset_m,
        ]
    )
    if pattern.pelvis_drop_m is not None:
        pelvis[2] -= pattern.pelvis_drop_m[k]
    return BodyTargets(pelvis, yaw, {"left": s.left_foot[k], "right": s.right_foot[k]})


def height_offset_m(t_s: float, change_m: float, duration_s: float) -> float:
    """Pelvis height relative to the walking height during the start-up transition.

    .. math:: \\Delta z(t) = -\\Delta\\,(1 - h(t / T)), \\qquad h(s) = 10s^3 - 15s^4 + 6s^5,

    so the pelvis leaves the home height and reaches the walking height (``change_m``
    above home) with zero velocity and acceleration at both ends.

    Args:
        t_s: Time since the start, s.
        change_m: Walking pelvis height minus home pelvis height, m.
        duration_s: Duration T of the transition, s (0: none).
    """
    if change_m == 0.0 or t_s >= duration_s:
        return 0.0
    return -change_m * (1.0 - float(quintic_blend(np.array(t_s / duration_s))))


def support_phase(pattern: Pattern, k: int) -> SupportPhase:
    """The planned support phase at sample ``k`` (clamped to the horizon)."""
    return SupportPhase(int(pattern.sampled.support[min(k, len(pattern.t) - 1)]))


def support_weights(pattern: Pattern, k: int) -> dict[str, float]:
    """Share of the ground wrench per foot at sample ``k``.

    The support foot carries everything; in double support the share follows the
    planned ZMP along the line between the feet, :math:`w_L = (p - r_R)\\cdot(r_L - r_R)
    / |r_L - r_R|^2`, clipped to [0, 1].
    """
    k = min(k, len(pattern.t) - 1)
    code = int(pattern.sampled.support[k])
    if code != SupportPhase.DOUBLE:
        share = 1.0 if code == SupportPhase.LEFT else 0.0
        return {"left": share, "right": 1.0 - share}
    left = pattern.sampled.left_foot[k, :2]
    right = pattern.sampled.right_foot[k, :2]
    axis = left - right
    w = float(np.clip(np.dot(pattern.zmp_planned[k] - right, axis) / np.dot(axis, axis), 0, 1))
    return {"left": w, "right": 1.0 - w}


class SwingSoleCorrection:
    """Integrates the swing sole's measured pose error into its IK target.

    Ankle compliance and the stabilizer's ankle offsets tilt the robot by a few
    milliradians, which lowers and pitches the swing sole by about a millimetre at its
    heel: with a landing profile that is flat at touchdown, that is tens of milliseconds
    of early landing. The swing sole's world-frame error (x, y, z, roll, pitch) is
    integrated into its target while it is airborne (time constant ``time_constant_s``)
    and released once it is in contact. It is suspended while the DCM error exceeds the
    ankles' reach (a push): then the body's tilt carries the swing foot towards where
    it must land, and holding the foot on its planned place would undo that passive
    step adjustment.

    Args:
        robot: The robot model (sole sites).
        time_constant_s: Integration time constant; 0 disables the correction.
        ankle_reach_m: DCM error above which the correction is suspended, m.
    """

    def __init__(self, robot: RobotModel, time_constant_s: float, ankle_reach_m: float) -> None:
        self.robot = robot
        self.time_constant_s = time_constant_s
        self.ankle_reach_m = ankle_reach_m
        self.correction: dict[str, np.ndarray] = {side: np.zeros(5) for side in SIDES}

    def reset(self) -> None:
        """No correction."""
        for corr in self.correction.values():
            corr[:] = 0.0

    def update(
        self,
        dt_s: float,
        support: SupportPhase,
        soles: dict[str, np.ndarray],
        meas: ZmpMeasurement,
        dcm_error: np.ndarray,
        data: mujoco.MjData,
        pitch_rad: Mapping[str, float] | None = None,
    ) -> None:
        """One control period: integrate the airborne sole's error, release the others.

        Args:
            dt_s: Control period.
            support: The planned support phase now.
            soles: The planned sole poses now, per side (x, y, z, yaw), shape (4,).
            meas: This period's measurement (contact flags).
            dcm_error: Measured minus planned DCM, shape (2,), m.
            data: The simulation's data (measured sole poses).
            pitch_rad: The soles' target pitch (known sloped ground), per side;
                ``None``: flat soles.
        """
        pushed = norm(dcm_error) > self.ankle_reach_m
        tau = self.time_constant_s
        for side in SIDES:
            swinging = not support.supports(side)
            corr = self.correction[side]
            values = corr.tolist()
            if swinging and not pushed and not meas.feet[side].in_contact and tau > 0:
                site = self.robot.sole_site[side]
                R = data.site_xmat[site]  # row-major 3x3: R[:, 2] is entries 2, 5, 8
                zx, zy = float(R[2]), float(R[5])
                target = soles[side]
                yaw = float(target[3])
                c, s = math.cos(yaw), math.sin(yaw)
                # Tilt of the sole in its heading frame: roll about x, pitch about y.
                z_local_x, z_local_y = c * zx + s * zy, -s * zx + c * zy
                px, py, pz = data.site_xpos[site].tolist()
                error = (
                    float(target[0]) - px,
                    float(target[1]) - py,
                    float(target[2]) - pz,
                    z_local_y,  # roll error: -(measured roll)
                    -z_local_x,  # pitch error: -(measured pitch)
                )
                if pitch_rad is not None:
                    error = (*error[:4], math.sin(pitch_rad[side]) - z_local_x)
                values = [v + (e * dt_s) / tau for v, e in zip(values, error, strict=True)]
            else:
                f = min(1.0, dt_s / SWING_CORRECTION_RELEASE_S)
                values = [v - v * f for v in values]
            corr[:] = [min(max(v, -b), b) for v, b in zip(values, _MAX, strict=True)]

    def apply(
        self, soles: dict[str, np.ndarray], height_offsets_m: dict[str, float]
    ) -> dict[str, np.ndarray]:
        """The corrected sole targets (x, y, z, yaw, roll, pitch), shape (6,) per side.

        Args:
            soles: The planned sole poses (x, y, z, yaw), per side.
            height_offsets_m: The stabilizer's foot-force-difference lift, per side, m.
        """
        out = {}
        for side, pose in soles.items():
            corr = self.correction[side]
            out[side] = np.array(
                [
                    pose[0] + corr[0],
                    pose[1] + corr[1],
                    pose[2] + corr[2] + height_offsets_m[side],
                    pose[3],
                    corr[3],
                    corr[4],
                ]
            )
        return out
