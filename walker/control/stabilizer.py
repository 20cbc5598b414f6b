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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker.errors import ConfigError


@dataclass(frozen=True)
class StabilizerGains:
    """Gains of the stabilizer.

    Attributes:
        enabled: Master switch; when false the loop is open (pattern replay).
        dcm_gain: k_xi (> 1).
        ankle_damping: Enable the ankle damping control.
        step_adjustment: Enable capture-point step adjustment.
        damping_nms: D, ankle damping in N m s/rad.
        return_time_s: T_v, time constant that returns the ankle offsets to zero.
        max_ankle_offset_rad: Bound of each ankle offset.
        polygon_margin_m: p_cmd stays this far inside the support polygon.
        ankle_reach_m: DCM error the ankles absorb before steps are adjusted.
        max_step_offset_m: Largest step adjustment.
        force_difference: Enable the foot force difference control.
        force_damping_ns_m: D_z, N s/m.
        force_return_time_s: T_z.
        max_height_offset_m: Bound of the height difference.
    """

    enabled: bool = True
    dcm_gain: float = 2.0
    ankle_damping: bool = True
    step_adjustment: bool = True
    damping_nms: float = 800.0
    return_time_s: float = 0.2
    max_ankle_offset_rad: float = math.radians(6.0)
    polygon_margin_m: float = 0.02
    ankle_reach_m: float = 0.025
    max_step_offset_m: float = 0.15
    force_difference: bool = True
    force_damping_ns_m: float = 6.0e4
    force_return_time_s: float = 0.3
    max_height_offset_m: float = 0.01

    def __post_init__(self) -> None:
        if not self.dcm_gain > 1.0:
            raise ConfigError(f"StabilizerGains.dcm_gain must be > 1, got {self.dcm_gain}")
        for name in ("damping_nms", "return_time_s", "max_ankle_offset_rad", "ankle_reach_m"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"StabilizerGains.{name} must be positive")


def project_into_polygon(point: np.ndarray, polygon: np.ndarray, margin_m: float) -> np.ndarray:
    """The point itself if it lies ``margin_m`` inside a convex CCW polygon, else the
    nearest point of the polygon shrunk by ``margin_m`` (approximately: the nearest
    point on the polygon moved ``margin_m`` towards the centroid)."""
    if len(polygon) < 3:
        return np.asarray(point, dtype=float)
    # Plain Python floats: the loop projects once per control period onto a polygon of
    # at most eight vertices, where numpy's per-call overhead dominates.
    px, py = float(point[0]), float(point[1])
    verts = polygon.tolist()
    cx = sum(v[0] for v in verts) / len(verts)
    cy = sum(v[1] for v in verts) / len(verts)
    # Shrink by moving every vertex towards the centroid by the margin.
    poly = []
    for vx, vy in verts:
        dx, dy = cx - vx, cy - vy
        n = math.hypot(dx, dy)
        f = min(margin_m / n, 0.9) if n > 0 else 0.0
        poly.append((vx + f * dx, vy + f * dy))
    edges = [
        (poly[(i + 1) % len(poly)][0] - vx, poly[(i + 1) % len(poly)][1] - vy)
        for i, (vx, vy) in enumerate(poly)
    ]
    if all(
        ex * (py - vy) - ey * (px - vx) >= 0.0
        for (vx, vy), (ex, ey) in zip(poly, edges, strict=True)
    ):
        return np.array([px, py])
    best, best_d = (px, py), math.inf
    for (vx, vy), (ex, ey) in zip(poly, edges, strict=True):
        t = ((px - vx) * ex + (py - vy) * ey) / max(ex * ex + ey * ey, 1e-12)
        t = min(max(t, 0.0), 1.0)
        qx, qy = vx + t * ex, vy + t * ey
        dist = math.hypot(px - qx, py - qy)
        if dist < best_d:
            best, best_d = (qx, qy), dist
    return np.array(best)


@dataclass(frozen=True)
class StabilizerOutput:
    """What the stabilizer commands this control period.

    Attributes:
        zmp_command: p_cmd, shape (2,).
        dcm_error: xi_meas - xi_ref, shape (2,).
        ankle_offsets: Per side (pitch, roll) offsets added to the ankle references.
        height_offsets: Per side, offset added to the sole target height, m.
    """

    zmp_command: np.ndarray
    dcm_error: np.ndarray
    ankle_offsets: dict[str, np.ndarray]
    height_offsets: dict[str, float]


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

    def reset(self) -> None:
        """Zero the ankle and height offsets."""
        for v in self.offsets.values():
            v[:] = 0.0
        self.height_difference_m = 0.0

    def dcm_error(
        self, com_meas: np.ndarray, vel_meas: np.ndarray, com_ref: np.ndarray, vel_ref: np.ndarray
    ) -> np.ndarray:
        """:math:`\\xi_{meas} - \\xi_{ref}` in the ground plane, shape (2,)."""
        return (com_meas[:2] - com_ref[:2]) + (vel_meas[:2] - vel_ref[:2]) / self.omega

    def update(
        self,
        dt_s: float,
        zmp_planned: np.ndarray,
        dcm_error: np.ndarray,
        polygon: np.ndarray,
        feet: dict[str, tuple[bool, float, np.ndarray, float]],
        zmp_measured: np.ndarray | None,
        desired_force_n: dict[str, float] | None = None,
    ) -> StabilizerOutput:
        """One control period.

        Args:
            dt_s: Control period.
            zmp_planned: The plan's ZMP now, shape (2,).
            dcm_error: From :meth:`dcm_error`.
            polygon: Planned support polygon (CCW), shape (K, 2).
            feet: Per side: (in contact, normal force N, measured CoP (2,), sole yaw rad).
            zmp_measured: Measured total ZMP, or ``None`` in the air.
            desired_force_n: Planned normal force per foot (for the force difference
                control); ``None`` disables it this period.

        Returns:
            The ZMP command and the ankle offsets to add to the references.
        """
        g = self.gains
        p_cmd = zmp_planned + g.dcm_gain * dcm_error
        p_cmd = project_into_polygon(p_cmd, polygon, g.polygon_margin_m)
        shift = None if zmp_measured is None else p_cmd - zmp_measured
        for side, (contact, fz, cop, yaw) in feet.items():
            off = self.offsets[side]
            rate = -off / g.return_time_s
            if g.ankle_damping and contact and shift is not None and np.all(np.isfinite(cop)):
                target = cop + shift
                err_world = target - cop
                c, s = math.cos(yaw), math.sin(yaw)
                err_x = c * err_world[0] + s * err_world[1]
                err_y = -s * err_world[0] + c * err_world[1]
                rate = rate + np.array([fz * err_x, -fz * err_y]) / g.damping_nms
            off += rate * dt_s
            np.clip(off, -g.max_ankle_offset_rad, g.max_ankle_offset_rad, out=off)
        dz = self.height_difference_m
        dz_rate = -dz / g.force_return_time_s
        if g.force_difference and desired_force_n is not None:
            measured = feet["left"][1] - feet["right"][1]
            desired = desired_force_n["left"] - desired_force_n["right"]
            dz_rate += (measured - desired) / g.force_damping_ns_m
        dz = float(np.clip(dz + dz_rate * dt_s, -g.max_height_offset_m, g.max_height_offset_m))
        self.height_difference_m = dz
        return StabilizerOutput(
            p_cmd,
            dcm_error,
            {k: v.copy() for k, v in self.offsets.items()},
            {"left": max(dz, 0.0), "right": max(-dz, 0.0)},
        )

    def step_offset(self, dcm_error: np.ndarray, time_to_touchdown_s: float) -> np.ndarray:
        """Capture-point step adjustment for a footstep landing in the given time.

        Returns:
            Offset in the world frame, shape (2,); zero within the ankles' reach.
        """
        g = self.gains
        norm = float(np.linalg.norm(dcm_error))
        if not (g.enabled and g.step_adjustment) or norm <= g.ankle_reach_m:
            return np.zeros(2)
        excess = (norm - g.ankle_reach_m) * math.exp(self.omega * time_to_touchdown_s)
        return dcm_error / norm * min(excess, g.max_step_offset_m)
