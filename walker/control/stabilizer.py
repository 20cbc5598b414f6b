"""Closing the loop on the measured state: DCM feedback, ankle damping, step adjustment.

* **DCM feedback** (Englsberger et al., Morisawa et al.). With
  :math:`\\xi = c + \\dot c/\\omega`, command the ZMP

  .. math:: p_{cmd} = p_{ref} + k_\\xi (\\xi_{meas} - \\xi_{ref}), \\qquad k_\\xi > 1,

  clamped to the support polygon shrunk by a margin.
* **Ankle damping control** (Kajita et al., IROS 2010). Each foot in contact gets a CoP
  target; its ankle angle offsets follow

  .. math:: \\Delta\\dot\\theta = (\\tau_d - \\tau_m)/D - \\Delta\\theta / T_v,

  where :math:`\\tau_d - \\tau_m = f_z (p_{target} - p_{meas})` is the ankle torque
  that moves the foot's CoP to its target. A positive ankle pitch pushes the toe down
  (CoP forward); a positive ankle roll lifts the +y edge (CoP to -y).
* **Foot force difference control** (same paper). In double support, and at every
  touchdown, the difference of the soles' heights follows the error of the difference
  of their normal forces,

  .. math:: \\Delta\\dot z = \\frac{(f_L - f_R) - (f_L^d - f_R^d)}{D_z} - \\Delta z/T_z,

  applied by raising one sole: the left by dz when dz > 0, the right by -dz otherwise.
  A foot that lands early or carries more than planned is raised, so that the stiff
  servos do not slam the weight onto it; no foot is ever lowered below its plan, which
  would make the next swing land early.
* **Step adjustment**. The part of the DCM error that the ankles cannot absorb grows as
  :math:`e^{\\omega t}`; at regeneration the next footstep moves by that part at its
  touchdown time.

Pure numpy: the simulation passes measurements in and applies the outputs.
:class:`WalkerStabilizer` is this stabilizer as the loop's ``walker`` component
(:mod:`walker.components.stabilizer`); :class:`StabilizerGains` is also the scenario's
``[stabilizer]`` table, which chooses the components (``kind``, ``push_recovery``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from walker.components.settings import StabilizerGains
from walker.components.stabilizer import (
    FootInput,
    StabilizerContext,
    StabilizerInput,
    StabilizerOutput,
)
from walker.planning.footsteps import Side
from walker.planning.geometry import (
    Edges,
    project_into_polygon,
    project_into_shrunk,
    shrunk_polygon,
)


class _PolygonProjection:
    """:func:`~walker.planning.geometry.project_into_polygon`, with the polygon's own
    work (:func:`~walker.planning.geometry.shrunk_polygon`) done once per polygon: the
    support polygon stays the same for a whole phase."""

    def __init__(self) -> None:
        self._key: tuple[bytes, float] | None = None
        self._poly: Edges = []
        self._edges: Edges = []

    def __call__(self, point: np.ndarray, polygon: np.ndarray, margin_m: float) -> np.ndarray:
        if len(polygon) < 3:
            return project_into_polygon(point, polygon, margin_m)
        key = (np.ascontiguousarray(polygon, dtype=float).tobytes(), margin_m)
        if key != self._key:
            self._poly, self._edges = shrunk_polygon(polygon, margin_m)
            self._key = key
        return project_into_shrunk(point, self._poly, self._edges)


class Stabilizer:
    """DCM feedback with ankle damping control.

    Args:
        gains: The gains.
        omega: Pendulum frequency sqrt(g / z_c), 1/s.
    """

    def __init__(self, gains: StabilizerGains, omega: float) -> None:
        self.gains = gains
        self.omega = omega
        self.offsets = {"left": np.zeros(2), "right": np.zeros(2)}
        self.height_difference_m = 0.0
        self._project = _PolygonProjection()

    def reset(self) -> None:
        """Zero the ankle and height offsets."""
        for v in self.offsets.values():
            v[:] = 0.0
        self.height_difference_m = 0.0

    def dcm_error(
        self, com_meas: np.ndarray, vel_meas: np.ndarray, com_ref: np.ndarray, vel_ref: np.ndarray
    ) -> np.ndarray:
        """:func:`dcm_error_xy` at this stabilizer's :math:`\\omega`."""
        return dcm_error_xy(com_meas, vel_meas, com_ref, vel_ref, self.omega)

    def update(
        self,
        dt_s: float,
        zmp_planned: np.ndarray,
        dcm_error: np.ndarray,
        polygon: np.ndarray,
        feet: Mapping[Side, FootInput],
        zmp_measured: np.ndarray | None,
        desired_force_n: Mapping[Side, float] | None = None,
    ) -> StabilizerOutput:
        """One control period.

        Args:
            dt_s: Control period.
            zmp_planned: The plan's ZMP now, shape (2,).
            dcm_error: From :meth:`dcm_error`.
            polygon: Planned support polygon (CCW), shape (K, 2).
            feet: Per side, the foot's measurement and planned sole yaw.
            zmp_measured: Measured total ZMP, or ``None`` in the air.
            desired_force_n: Planned normal force per foot (for the force difference
                control); ``None`` disables it this period.

        Returns:
            The ZMP command and the ankle offsets to add to the references.
        """
        g = self.gains
        k = g.dcm_gain_at(math.hypot(float(dcm_error[0]), float(dcm_error[1])))
        p_cmd = zmp_planned + k * dcm_error
        p_cmd = self._project(p_cmd, polygon, g.polygon_margin_m)
        # Per-foot arithmetic on plain floats (numpy costs ~1 us per op on 2-vectors);
        # each line is the same IEEE operation as its vector form.
        shift = None
        if zmp_measured is not None:
            shift = (float(p_cmd[0] - zmp_measured[0]), float(p_cmd[1] - zmp_measured[1]))
        limit, T_v, D = g.max_ankle_offset_rad, g.return_time_s, g.damping_nms
        for side, foot in feet.items():
            off = self.offsets[side]
            o0, o1 = float(off[0]), float(off[1])
            r0, r1 = -o0 / T_v, -o1 / T_v
            cop = foot.cop_world_xy
            if g.ankle_damping and foot.in_contact and shift is not None:
                c0, c1 = float(cop[0]), float(cop[1])
                if math.isfinite(c0) and math.isfinite(c1):
                    fz, yaw = foot.normal_force_n, foot.sole_yaw_rad
                    e0 = (c0 + shift[0]) - c0
                    e1 = (c1 + shift[1]) - c1
                    c, s = math.cos(yaw), math.sin(yaw)
                    err_x = c * e0 + s * e1
                    err_y = -s * e0 + c * e1
                    r0 = r0 + (fz * err_x) / D
                    r1 = r1 + (-fz * err_y) / D
            off[0] = min(max(o0 + r0 * dt_s, -limit), limit)
            off[1] = min(max(o1 + r1 * dt_s, -limit), limit)
        dz = self.height_difference_m
        dz_rate = -dz / g.force_return_time_s
        if g.force_difference and desired_force_n is not None:
            measured = feet["left"].normal_force_n - feet["right"].normal_force_n
            desired = desired_force_n["left"] - desired_force_n["right"]
            dz_rate += (measured - desired) / g.force_damping_ns_m
        dz = min(max(float(dz + dz_rate * dt_s), -g.max_height_offset_m), g.max_height_offset_m)
        self.height_difference_m = dz
        return StabilizerOutput(
            p_cmd,
            dcm_error,
            {k: v.copy() for k, v in self.offsets.items()},
            {"left": max(dz, 0.0), "right": max(-dz, 0.0)},
        )

    def step_offset(self, dcm_error: np.ndarray, time_to_touchdown_s: float) -> np.ndarray:
        """:func:`step_offset_xy` with these gains (zero when step adjustment is off)."""
        return step_offset_xy(self.gains, self.omega, dcm_error, time_to_touchdown_s)


def dcm_error_xy(
    com_meas: np.ndarray,
    vel_meas: np.ndarray,
    com_ref: np.ndarray,
    vel_ref: np.ndarray,
    omega: float,
) -> np.ndarray:
    """:math:`\\xi_{meas} - \\xi_{ref}` in the ground plane, shape (2,), m.

    .. math:: \\xi = c + \\dot c / \\omega

    Args:
        com_meas, vel_meas: Measured CoM position (m) and velocity (m/s), shape (>= 2,).
        com_ref, vel_ref: The planned ones.
        omega: sqrt(g / z_c), 1/s.
    """
    w = omega
    return np.array(
        [
            (float(com_meas[0]) - float(com_ref[0])) + (float(vel_meas[0]) - float(vel_ref[0])) / w,
            (float(com_meas[1]) - float(com_ref[1])) + (float(vel_meas[1]) - float(vel_ref[1])) / w,
        ]
    )


def step_offset_xy(
    gains: StabilizerGains, omega: float, dcm_error: np.ndarray, time_to_touchdown_s: float
) -> np.ndarray:
    """Capture-point step adjustment for a footstep landing in the given time.

    .. math:: \\Delta = \\min\\big((|e| - r)\\, e^{\\omega t}, \\Delta_{max}\\big)\\, \\hat e

    Returns:
        Offset in the world frame, shape (2,), m; zero within the ankles' reach r.
    """
    g = gains
    norm = float(np.linalg.norm(dcm_error))
    if not (g.enabled and g.step_adjustment) or norm <= g.ankle_reach_m:
        return np.zeros(2)
    excess = (norm - g.ankle_reach_m) * math.exp(omega * time_to_touchdown_s)
    return dcm_error / norm * min(excess, g.max_step_offset_m)


class WalkerStabilizer:
    """walker's stabilizer as the loop's ``walker`` component: :class:`Stabilizer` with
    the ``[stabilizer]`` table's gains.

    Args:
        params: Unused: walker's gains are the ``[stabilizer]`` table's own keys.
        context: The gains (``context.gains``) and :math:`\\omega`.
    """

    def __init__(self, params: Any, context: StabilizerContext) -> None:
        self.stabilizer = Stabilizer(context.gains, context.omega_1_s)

    def reset(self) -> None:
        """Zero the ankle and height offsets."""
        self.stabilizer.reset()

    def update(self, inputs: StabilizerInput) -> StabilizerOutput:
        """:meth:`Stabilizer.update` on the period's inputs."""
        i = inputs
        return self.stabilizer.update(
            i.dt_s, i.zmp_planned_xy, i.dcm_error_xy, i.support_polygon_xy, i.feet,
            i.zmp_measured_xy, i.desired_force_n,
        )  # fmt: skip


__all__ = [
    "FootInput",
    "Stabilizer",
    "StabilizerGains",
    "StabilizerOutput",
    "WalkerStabilizer",
    "dcm_error_xy",
    "step_offset_xy",
]
