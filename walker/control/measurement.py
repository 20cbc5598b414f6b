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

**Ground that is not flat** (a model built with a terrain). Each sole's F/T CoP is
taken in that sole's own plane: the ground wrench is moved from the ankle to the sole
site o and expressed in the sole frame, :math:`p_s = (-\\tau_y / f_z,\\ \\tau_x / f_z)`,
then put back in the world, :math:`o + R_s (p_{s,x}, p_{s,y}, 0)`. Two soles on
different planes have no common ZMP on the ground; after Kajita et al. (Introduction
to Humanoid Robotics, ch. 3) the feet's wrenches combine on a **virtual plane**, here
the horizontal plane at their force-weighted mean height
:math:`z_v = \\sum_k f_{z,k} z_k / \\sum_k f_{z,k}`:

.. math::

    p_x = \\frac{\\sum_k (x_k f_{z,k} - (z_k - z_v) f_{x,k})}{\\sum_k f_{z,k}}, \\qquad
    p_y = \\frac{\\sum_k (y_k f_{z,k} - (z_k - z_v) f_{y,k})}{\\sum_k f_{z,k}},

for the contact sensors' CoPs and for the F/T ones alike (a tilted sole's torque about
its own normal is left out). The plan's ZMP is a horizontal point, on that plane as on
any. On the flat floor the plane is the floor and the formulas above reduce to the
flat ones up to the soles' sub-millimetre sinking, so a flat model keeps those
(bit for bit).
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
        self.virtual_plane = not robot.terrain.flat
        """Soles on different planes: CoPs in each sole's plane, combined on the
        virtual plane (a model built with a terrain)."""

    def measure(self, data: mujoco.MjData) -> ZmpMeasurement:
        """Measure the ZMP; ``data`` must have its sensors computed (after mj_step)."""
        if self.virtual_plane:
            return self._measure_on_terrain(data)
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

    def _measure_on_terrain(self, data: mujoco.MjData) -> ZmpMeasurement:
        """:meth:`measure` with the CoPs in each sole's plane, combined on the virtual
        plane."""
        feet: dict[str, FootMeasurement] = {}
        contact_points, ft_points = [], []
        for side in SIDES:
            adr, dim = self._contact_adr[side]
            contact = data.sensordata[adr : adr + dim]
            found = contact[0] > 0
            force = -np.asarray(contact[1:4], dtype=float) if found else np.zeros(3)
            fz = float(force[2])
            point = np.asarray(contact[7:10], dtype=float).copy()
            cop = point[:2].copy() if found and fz > 0 else np.full(2, np.nan)
            ft_force, ft_point = self._ft_wrench_in_sole_plane(data, side)
            ft_cop = ft_point[:2].copy() if ft_force[2] > self.threshold_n else np.full(2, np.nan)
            feet[side] = FootMeasurement(fz > self.threshold_n, fz, cop, float(ft_force[2]), ft_cop)
            if fz > self.threshold_n:
                contact_points.append((force, point))
            if ft_force[2] > self.threshold_n:
                ft_points.append((ft_force, ft_point))
        return ZmpMeasurement(virtual_plane_zmp(contact_points), virtual_plane_zmp(ft_points), feet)

    def _ft_wrench_in_sole_plane(
        self, data: mujoco.MjData, side: Side
    ) -> tuple[np.ndarray, np.ndarray]:
        """The ground reaction on a foot from its F/T sensor (world, N) and its CoP in
        the sole's plane (world point, m)."""
        robot = self.robot
        site = robot.ft_site[side]
        R = data.site_xmat[site].reshape(3, 3)
        p_world_ankle = data.site_xpos[site]
        weight = self.foot_mass_kg[side] * self.gravity
        r_com = data.xipos[robot.foot_body[side]] - p_world_ankle
        force = -(R @ robot.sensor_data(data, FORCE_SENSOR[side])) - weight
        torque = -(R @ robot.sensor_data(data, TORQUE_SENSOR[side])) - np.cross(r_com, weight)
        sole = robot.sole_site[side]
        R_sole = data.site_xmat[sole].reshape(3, 3)
        p_world_sole = data.site_xpos[sole]
        torque_sole = torque + np.cross(p_world_ankle - p_world_sole, force)
        f_s, t_s = R_sole.T @ force, R_sole.T @ torque_sole
        if f_s[2] <= self.threshold_n:
            return force, np.full(3, np.nan)
        cop_s = np.array([-t_s[1] / f_s[2], t_s[0] / f_s[2], 0.0])
        return force, p_world_sole + R_sole @ cop_s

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


def virtual_plane_zmp(feet: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray | None:
    """The ZMP of several soles' wrenches on the horizontal plane at their force-weighted
    mean height (module docstring).

    Args:
        feet: Per loaded sole, its ground reaction force (world, N, shape (3,)) and its
            CoP (world, m, shape (3,)).

    Returns:
        The ZMP (x, y), m, or ``None`` without a loaded sole.
    """
    if not feet:
        return None
    forces = np.array([f for f, _ in feet])
    points = np.array([p for _, p in feet])
    fz = forces[:, 2]
    z_v = float(np.dot(fz, points[:, 2]) / fz.sum())
    lever = points[:, 2] - z_v
    return (points[:, :2].T @ fz - forces[:, :2].T @ lever) / fz.sum()
