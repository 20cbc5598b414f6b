"""The ZMP measured in simulation: from the contact sensors and from the ankle F/T.

Contact sensors (``reduce="netforce"``) give each foot's net contact force in the world
frame (as the force on the floor, so the ground reaction is its negative) and its CoP.
On flat ground the ZMP is the CoP of both feet, weighted by their normal forces:
:math:`p = \\sum_k f_{z,k} r_k / \\sum_k f_{z,k}`.

The ankle F/T sensors measure the wrench that the parent exerts on the foot, in the
sensor frame, at the ankle joint a height d above the sole. With the foot's own weight
removed (the sensor carries it too), the ground reaction on the foot about the ankle
gives the foot's CoP,

.. math::

    p_x = a_x + \\frac{-\\tau_y - f_x d}{f_z}, \\qquad
    p_y = a_y + \\frac{\\tau_x - f_y d}{f_z},

in the world frame, and the two feet combine weighted by :math:`f_z`.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from walker.model import CONTACT_SENSOR, FORCE_SENSOR, SIDES, TORQUE_SENSOR, RobotModel
from walker.planning.footsteps import Side

CONTACT_THRESHOLD_N = 10.0


@dataclass(frozen=True)
class FootMeasurement:
    """What one foot measures.

    Attributes:
        in_contact: Normal force above the contact threshold.
        normal_force_n: Ground reaction along world z (contact sensor).
        cop_world: CoP from the contact sensor, shape (2,); NaN without contact.
        ft_normal_force_n: Ground reaction along world z from the F/T sensor.
        ft_cop_world: CoP from the F/T sensor, shape (2,); NaN without contact.
    """

    in_contact: bool
    normal_force_n: float
    cop_world: np.ndarray
    ft_normal_force_n: float
    ft_cop_world: np.ndarray


@dataclass(frozen=True)
class ZmpMeasurement:
    """The measured ZMP and the per-foot measurements.

    Attributes:
        zmp_contact: ZMP from the contact sensors, shape (2,), or ``None`` in the air.
        zmp_ft: ZMP from the ankle F/T sensors, shape (2,), or ``None`` in the air.
        feet: Per-foot measurements, keyed ``"left"``/``"right"``.
    """

    zmp_contact: np.ndarray | None
    zmp_ft: np.ndarray | None
    feet: dict[str, FootMeasurement]


class ZmpSensors:
    """Reads the ZMP from a simulation's sensors.

    Args:
        robot: The robot model (addresses, foot masses).
        threshold_n: Normal force above which a foot counts as in contact.
    """

    def __init__(self, robot: RobotModel, threshold_n: float = CONTACT_THRESHOLD_N) -> None:
        self.robot = robot
        self.threshold_n = threshold_n
        m = robot.model
        self.foot_mass_kg = {s: float(m.body_mass[robot.foot_body[s]]) for s in SIDES}
        self.gravity = np.array(m.opt.gravity)
        self._gravity = tuple(float(g) for g in self.gravity)
        self._contact_adr = {s: robot.sensor[CONTACT_SENSOR[s]] for s in SIDES}

    def measure(self, data: mujoco.MjData) -> ZmpMeasurement:
        """Measure the ZMP; ``data`` must have its sensors computed (after mj_step)."""
        feet: dict[str, FootMeasurement] = {}
        for side in SIDES:
            adr, dim = self._contact_adr[side]
            contact = data.sensordata[adr : adr + dim]
            found = contact[0] > 0
            fz = -float(contact[3]) if found else 0.0  # the ground reaction's z
            cop = contact[7:9].copy() if found and fz > 0 else np.full(2, np.nan)
            ft_fz, ft_cop = self._ft_cop(data, side)
            feet[side] = FootMeasurement(fz > self.threshold_n, fz, cop, ft_fz, ft_cop)
        return ZmpMeasurement(
            self._combine([(f.normal_force_n, f.cop_world) for f in feet.values() if f.in_contact]),
            self._combine(
                [
                    (f.ft_normal_force_n, f.ft_cop_world)
                    for f in feet.values()
                    if f.ft_normal_force_n > self.threshold_n
                ]
            ),
            feet,
        )

    def _ft_cop(self, data: mujoco.MjData, side: Side) -> tuple[float, np.ndarray]:
        robot = self.robot
        site = robot.ft_site[side]
        R = data.site_xmat[site].reshape(3, 3)
        p_world_ankle = data.site_xpos[site]
        force_on_foot = R @ robot.sensor_data(data, FORCE_SENSOR[side])
        torque_on_foot = R @ robot.sensor_data(data, TORQUE_SENSOR[side])
        # Ground reaction = -(parent wrench) - foot weight (quasi-static foot); on
        # floats, component by component as the vector form computes them.
        body = robot.foot_body[side]
        mass, (gx, gy, gz) = self.foot_mass_kg[side], self._gravity
        ax, ay, d = (float(v) for v in p_world_ankle)  # d: ankle height above z = 0
        cx, cy, _ = data.xipos[body].tolist()
        fx, fy, fz = force_on_foot.tolist()
        tx, ty, _ = torque_on_foot.tolist()
        fx, fy, fz = -fx - mass * gx, -fy - mass * gy, -fz - mass * gz
        # r_com x weight, with weight = (0, 0, w_z) (gravity along -z).
        wz = mass * gz
        torque_x = -tx - (cy - ay) * wz
        torque_y = -ty - (-(cx - ax) * wz)
        if fz <= self.threshold_n:
            return fz, np.full(2, np.nan)
        px = ax + (-torque_y - fx * d) / fz
        py = ay + (torque_x - fy * d) / fz
        return fz, np.array([px, py])

    @staticmethod
    def _combine(items: list[tuple[float, np.ndarray]]) -> np.ndarray | None:
        """The force-weighted mean of the points, on floats: for one or two feet the
        same sums, in the same order, as numpy's reduction over the rows."""
        if not items:
            return None
        (w, p), *rest = items
        w = float(w)
        sw, sx, sy = w, w * float(p[0]), w * float(p[1])
        for w_k, p_k in rest:
            w_k = float(w_k)
            sw += w_k
            sx += w_k * float(p_k[0])
            sy += w_k * float(p_k[1])
        return np.array([sx / sw, sy / sw])
