"""Closed-form inverse kinematics of a 6-DOF leg, vectorised over a horizon.

The legs are HRP-2's kind: the three hip axes (yaw z, roll x, pitch y) intersect at the
hip point and the two ankle axes (pitch y, roll x) at the ankle point, so the knee angle
follows from the hip-ankle distance and the rest from two rotations (Kajita et al.,
*Introduction to Humanoid Robotics*, section 2.5). The horizon of the pattern generator
uses this to evaluate the multi-body ZMP quickly; the control loop uses mink.
Pure numpy: rotations are (N, 3, 3) arrays.
"""

from __future__ import annotations

import numpy as np


def rot_z(yaw: np.ndarray) -> np.ndarray:
    """Rotations about z, shape (N, 3, 3)."""
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.zeros((*np.shape(yaw), 3, 3))
    out[..., 0, 0], out[..., 0, 1] = c, -s
    out[..., 1, 0], out[..., 1, 1] = s, c
    out[..., 2, 2] = 1.0
    return out


def _rot_x(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    out = np.zeros((*np.shape(a), 3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1], out[..., 1, 2] = c, -s
    out[..., 2, 1], out[..., 2, 2] = s, c
    return out


def _rot_y(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    out = np.zeros((*np.shape(a), 3, 3))
    out[..., 0, 0], out[..., 0, 2] = c, s
    out[..., 1, 1] = 1.0
    out[..., 2, 0], out[..., 2, 2] = -s, c
    return out


def leg_ik(
    p_world_hip: np.ndarray,
    R_world_pelvis: np.ndarray,
    p_world_ankle: np.ndarray,
    R_world_foot: np.ndarray,
    thigh_m: float,
    shank_m: float,
) -> np.ndarray:
    """Joint angles (hip yaw, roll, pitch, knee, ankle pitch, roll) of one leg.

    Args:
        p_world_hip: Hip points, shape (N, 3).
        R_world_pelvis: Pelvis orientations, shape (N, 3, 3).
        p_world_ankle: Ankle points, shape (N, 3).
        R_world_foot: Foot orientations, shape (N, 3, 3).
        thigh_m: Hip-knee length A.
        shank_m: Knee-ankle length B.

    Returns:
        Angles in radians, shape (N, 6). An out-of-reach target gives the stretched leg
        (the knee angle is clipped at zero).
    """
    A, B = thigh_m, shank_m
    # Hip seen from the ankle, in the foot frame.
    r = np.matmul(R_world_foot.transpose(0, 2, 1), (p_world_hip - p_world_ankle)[:, :, None])[
        :, :, 0
    ]
    C = np.linalg.norm(r, axis=1)
    cos_inner = np.clip((A * A + B * B - C * C) / (2.0 * A * B), -1.0, 1.0)
    knee = np.pi - np.arccos(cos_inner)
    alpha = np.arcsin(np.clip(A * np.sin(np.pi - knee) / np.maximum(C, 1e-9), -1.0, 1.0))
    ankle_roll = np.arctan2(r[:, 1], r[:, 2])
    ankle_pitch = -np.arctan2(r[:, 0], np.sign(r[:, 2]) * np.hypot(r[:, 1], r[:, 2])) - alpha
    # Remaining hip rotation: R_pelvis^T R_foot Rx(-roll) Ry(-(knee + ankle pitch)).
    R = (
        np.matmul(R_world_pelvis.transpose(0, 2, 1), R_world_foot)
        @ _rot_x(-ankle_roll)
        @ _rot_y(-(knee + ankle_pitch))
    )
    hip_yaw = np.arctan2(-R[:, 0, 1], R[:, 1, 1])
    cz, sz = np.cos(hip_yaw), np.sin(hip_yaw)
    hip_roll = np.arctan2(R[:, 2, 1], -R[:, 0, 1] * sz + R[:, 1, 1] * cz)
    hip_pitch = np.arctan2(-R[:, 2, 0], R[:, 2, 2])
    return np.stack([hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll], axis=1)
