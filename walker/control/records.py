"""Typed records at the loop's edge: one control period, how an episode ends.

:class:`ControlPeriod` is what :meth:`WalkingSimulation.step
<walker.control.simulation.WalkingSimulation.step>` returns: the measured state
against the plan at the period's start, what went to the servos, and the regeneration
made in this period, if any. Metrics, the MCAP log and the gym env all read it; only
the log layer turns it into messages (:mod:`walker.logs.episode_log`).

Frames and units are in the names: ``p_world_com`` is the CoM position in the world
frame (m), ``zmp_planned_xy`` a ground-plane point (m, world), ``quat_wxyz_world_pelvis``
the pelvis orientation as MuJoCo's (w, x, y, z).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from walker.control.measurement import ZmpMeasurement
from walker.control.touchdown import Touchdown
from walker.planning.footsteps import Side
from walker.planning.online import Regeneration
from walker.planning.support import SupportPhase


class EndReason(enum.Enum):
    """How an episode ended (the detail of the log's last ``end`` event)."""

    COMPLETED = "completed"
    """The simulated time reached the scenario's duration."""
    FALL = "fall"
    """The pelvis dropped or tilted past the fall limits."""
    DIVERGENCE = "divergence"
    """MuJoCo raised a warning, or the state became NaN."""
    SIGINT = "sigint"
    """SIGINT (Ctrl-C) arrived; the run stopped at the next control period."""
    SIGTERM = "sigterm"
    """SIGTERM arrived; likewise."""
    ERROR = "error"
    """An exception escaped the loop (re-raised after the log was closed)."""
    RESET = "reset"
    """The gym env was reset, or a live drive reset to standing, before the episode
    ended by itself."""
    CLOSED = "closed"
    """The gym env was closed, or a live drive's window or time ran out, before the
    episode ended by itself."""


@dataclass(frozen=True)
class EpisodeEnd:
    """The end of an episode.

    Attributes:
        reason: Why it ended.
        t_s: Simulated time at which it ended, s.
        detail: What happened, in words (``"pelvis tilt 41.0 deg > 40 deg"``).
    """

    reason: EndReason
    t_s: float
    detail: str = ""

    @property
    def fell(self) -> bool:
        """Whether the robot fell."""
        return self.reason is EndReason.FALL


@dataclass(frozen=True)
class SolePose:
    """A sole's measured pose.

    Attributes:
        p_world_sole: Sole centre (the ``*_sole`` site), shape (3,), m.
        yaw_rad: Heading of the sole about the world z axis.
    """

    p_world_sole: np.ndarray
    yaw_rad: float


@dataclass(frozen=True)
class ControlPeriod:
    """One control period, measured against planned at the period's start.

    Attributes:
        t_s: Simulated time at the start of the period, s.
        p_world_com: Measured CoM (``subtreecom`` sensor), shape (3,), m.
        p_world_com_planned: CoM of the IK configuration sent one period earlier (the
            planned multi-body CoM), shape (3,), m.
        zmp_reference_xy: The footstep plan's ZMP, shape (2,), m.
        zmp_planned_xy: The pattern's ZMP (reference plus start adjustment), (2,), m.
        zmp_command_xy: The stabilizer's ZMP command (the planned ZMP open loop), (2,).
        dcm_error_xy: Measured minus planned DCM, shape (2,), m.
        support: The planned support phase.
        measurement: The contact and F/T ZMP and the per-foot measurements.
        soles: The measured sole poses, by side.
        p_world_pelvis: Pelvis origin, shape (3,), m.
        quat_wxyz_world_pelvis: Pelvis orientation, shape (4,).
        ik_error_m: Largest pelvis or sole position error of the IK solve, m.
        q_rad: The 12 leg joint angles (``JOINT_NAMES`` order), rad.
        q_ref_rad: Their references from IK and the stabilizer, rad.
        tau_nm: The actuator torques, N m.
        regeneration: The pattern regeneration made in this period, or ``None``.
        feet_touching: The two soles are in contact with each other (MuJoCo's
            ``contact`` sensor between the sole geoms).
        touchdown: A foot touched down off its planned time in this period (early or
            late, from the F/T sensors), or ``None``.
    """

    t_s: float
    p_world_com: np.ndarray
    p_world_com_planned: np.ndarray
    zmp_reference_xy: np.ndarray
    zmp_planned_xy: np.ndarray
    zmp_command_xy: np.ndarray
    dcm_error_xy: np.ndarray
    support: SupportPhase
    measurement: ZmpMeasurement
    soles: Mapping[Side, SolePose]
    p_world_pelvis: np.ndarray
    quat_wxyz_world_pelvis: np.ndarray
    ik_error_m: float
    q_rad: np.ndarray
    q_ref_rad: np.ndarray
    tau_nm: np.ndarray
    regeneration: Regeneration | None
    feet_touching: bool = False
    touchdown: Touchdown | None = None

    @property
    def zmp_measured_xy(self) -> np.ndarray | None:
        """The ZMP from the contact sensors, or ``None`` with no foot on the ground."""
        return self.measurement.zmp_contact

    @property
    def zmp_ft_xy(self) -> np.ndarray | None:
        """The ZMP from the ankle F/T sensors, or ``None`` with no foot loaded."""
        return self.measurement.zmp_ft

    def in_contact(self, side: Side) -> bool:
        """Whether the foot measures a normal force above the contact threshold."""
        return self.measurement.feet[side].in_contact

    def is_finite(self) -> bool:
        """The measured and planned CoM, the planned ZMP and the references are finite."""
        values = (self.q_ref_rad, self.p_world_com, self.zmp_planned_xy, self.p_world_com_planned)
        return bool(np.isfinite(np.concatenate(values)).all())
