"""Closed-form inverse kinematics of a 6-DOF leg, vectorised over a horizon.

The legs are HRP-2's kind: the three hip axes (yaw z, roll x, pitch y) intersect at the
hip point and the two ankle axes (pitch y, roll x) at the ankle point, so the knee angle
follows from the hip-ankle distance and the rest from two rotations (Kajita et al.,
*Introduction to Humanoid Robotics*, section 2.5). The horizon of the pattern generator
uses this to evaluate the multi-body ZMP quickly; the control loop uses mink.
Pure numpy: rotations are (N, 3, 3) arrays.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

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


def rot_y(a: np.ndarray) -> np.ndarray:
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
        @ rot_y(-(knee + ankle_pitch))
    )
    hip_yaw = np.arctan2(-R[:, 0, 1], R[:, 1, 1])
    cz, sz = np.cos(hip_yaw), np.sin(hip_yaw)
    hip_roll = np.arctan2(R[:, 2, 1], -R[:, 0, 1] * sz + R[:, 1, 1] * cz)
    hip_pitch = np.arctan2(-R[:, 2, 0], R[:, 2, 2])
    return np.stack([hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll], axis=1)


# --------------------------------------------------------------------------- any 6-DOF leg


@dataclass(frozen=True)
class LegChain:
    """The kinematic chain of one leg, from the pelvis frame to the sole frame.

    Joint k rotates its body about ``axis[k]`` through ``anchor[k]`` (both in that
    body's frame); at zero angles body k sits at ``(rel_rot[k], rel_pos[k])`` in the
    frame of body k - 1 (body -1 is the pelvis). The sole frame is
    ``(sole_rot, sole_pos)`` in the last body's frame (the foot).

    Attributes:
        rel_rot: Shape (6, 3, 3).
        rel_pos: Shape (6, 3), m.
        axis: Unit joint axes, shape (6, 3).
        anchor: Joint anchors, shape (6, 3), m.
        sole_rot: Shape (3, 3).
        sole_pos: Shape (3,), m.
        lower_rad: Joint lower limits, shape (6,).
        upper_rad: Joint upper limits, shape (6,).
    """

    rel_rot: np.ndarray
    rel_pos: np.ndarray
    axis: np.ndarray
    anchor: np.ndarray
    sole_rot: np.ndarray
    sole_pos: np.ndarray
    lower_rad: np.ndarray
    upper_rad: np.ndarray

    @functools.cached_property
    def constants_t(self) -> np.ndarray:
        """What :func:`chain_forward` multiplies by, transposed, (6, 14, 3) (made once)."""
        return np.ascontiguousarray(_joint_constants(self).transpose(0, 2, 1))


def leg_chain(
    model: Any, pelvis_body: str, joints: tuple[str, ...], sole_site: str = ""
) -> LegChain:
    """Read a leg's chain from a compiled MuJoCo model.

    Args:
        model: The ``mujoco.MjModel``.
        pelvis_body: The floating base's body name.
        joints: The six hinge joints, hip to ankle, each on its own body, the bodies a
            chain below the pelvis (bodies between them without joints are folded in).
        sole_site: The sole site (on the foot body or a body fixed below it).

    Returns:
        The chain at zero joint angles.
    """
    bodies = [int(model.jnt_bodyid[model.joint(n).id]) for n in joints]
    pelvis = model.body(pelvis_body).id

    def pose_in(parent: int, child: int) -> tuple[np.ndarray, np.ndarray]:
        """Child body frame in an ancestor's frame at zero joint angles."""
        R, p = np.eye(3), np.zeros(3)
        b = child
        while b != parent:
            if b == 0:
                raise ValueError(f"body {model.body(child).name!r} is not below the chain")
            q = model.body_quat[b]
            Rb = _quat_to_mat(q)
            R, p = Rb @ R, Rb @ p + model.body_pos[b]
            b = int(model.body_parentid[b])
        return R, p

    rel_rot, rel_pos = np.empty((6, 3, 3)), np.empty((6, 3))
    parent = pelvis
    for k, b in enumerate(bodies):
        rel_rot[k], rel_pos[k] = pose_in(parent, b)
        parent = b
    ids = [model.joint(n).id for n in joints]
    site = model.site(sole_site).id
    if int(model.site_bodyid[site]) != bodies[-1]:
        R_site, p_site = pose_in(bodies[-1], int(model.site_bodyid[site]))
    else:
        R_site, p_site = np.eye(3), np.zeros(3)
    sole_rot = R_site @ _quat_to_mat(model.site_quat[site])
    sole_pos = R_site @ model.site_pos[site] + p_site
    axis = np.array([model.jnt_axis[i] for i in ids], dtype=float)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    return LegChain(
        rel_rot=rel_rot,
        rel_pos=rel_pos,
        axis=axis,
        anchor=np.array([model.jnt_pos[i] for i in ids], dtype=float),
        sole_rot=sole_rot,
        sole_pos=sole_pos,
        lower_rad=np.array([model.jnt_range[i][0] for i in ids], dtype=float),
        upper_rad=np.array([model.jnt_range[i][1] for i in ids], dtype=float),
    )


def _quat_to_mat(q: np.ndarray) -> np.ndarray:
    w, x, y, z = (float(c) for c in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _joint_constants(chain: LegChain) -> np.ndarray:
    """Per joint, the constant columns that :func:`chain_forward` multiplies by, (6, 3, 14).

    With :math:`A` the joint body's rest rotation, :math:`K` the cross-product matrix of
    its axis :math:`a` and :math:`o` its anchor, the joint's rotation is
    :math:`R_j = I + sK + (1 - c)K^2` (Rodrigues), so everything the parent frame is
    multiplied by is a combination of constants: columns
    ``[t + Ao, Aa, t, AKo, AK^2 o, A, AK, AK^2]``.
    """
    out = np.empty((6, 3, 14))
    for k in range(6):
        A, o, (x, y, z) = chain.rel_rot[k], chain.anchor[k], chain.axis[k]
        K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        AK, AKK = A @ K, A @ K @ K
        out[k, :, 0] = chain.rel_pos[k] + A @ o
        out[k, :, 1] = A @ chain.axis[k]
        out[k, :, 2] = chain.rel_pos[k]
        out[k, :, 3] = AK @ o
        out[k, :, 4] = AKK @ o
        out[k, :, 5:8], out[k, :, 8:11], out[k, :, 11:14] = A, AK, AKK
    return out


def chain_forward(
    chain: LegChain, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sole pose and joint axes of a leg, in the pelvis frame, for joint angles q.

    Body k's frame is :math:`T_k = T_{k-1}\\, T^{rel}_k\\, \\mathrm{Rot}(a_k, q_k)` about
    its anchor :math:`o_k`: :math:`p \\mapsto o_k + R(a_k, q_k)(p - o_k)`. One batched
    product by the joint's constant columns (:func:`_joint_constants`) a joint.

    Args:
        chain: The leg.
        q: Joint angles, shape (N, 6).

    Returns:
        ``(R_sole, p_sole, axes, anchors)``: shapes (N, 3, 3), (N, 3), (N, 6, 3),
        (N, 6, 3), all in the pelvis frame.
    """
    constants = chain.constants_t
    n = q.shape[0]
    s, c1 = np.sin(q), 1.0 - np.cos(q)
    # The rotations as columns: X[j] holds column j of every R_n, laid out (n, i), so
    # that one GEMM per joint multiplies all of them and the rest is contiguous.
    columns = np.zeros((3, n, 3))
    for j in range(3):
        columns[j, :, j] = 1.0
    X = columns.reshape(3, 3 * n)
    p = np.zeros((n, 3))
    axes, anchors = np.empty((n, 6, 3)), np.empty((n, 6, 3))
    for k in range(6):
        Z = constants[k] @ X  # (14, 3N): row j is (R_n C)[:, j] for every n
        anchors[:, k] = p + Z[0].reshape(n, 3)
        axes[:, k] = Z[1].reshape(n, 3)
        sk, ck = s[:, k, None], c1[:, k, None]
        p = p + Z[2].reshape(n, 3) - sk * Z[3].reshape(n, 3) - ck * Z[4].reshape(n, 3)
        s3, c3 = np.repeat(s[:, k], 3), np.repeat(c1[:, k], 3)
        X = Z[5:8] + s3 * Z[8:11] + c3 * Z[11:14]
    p_sole = p + (chain.sole_pos @ X).reshape(n, 3)
    R_sole = (chain.sole_rot.T @ X).reshape(3, n, 3).transpose(1, 2, 0)
    return R_sole, p_sole, axes, anchors


def bent_knee_start(chain: LegChain, knee_rad: float = 0.6) -> np.ndarray:
    """A first guess away from the stretched leg's singularity, shape (6,).

    The knee (4th joint) bent by ``knee_rad`` (towards the middle of its range), the hip
    pitch (the hip joint whose axis is nearest y) and the ankle pitch by half that the
    other way, so that the sole stays level.
    """
    q = np.zeros(6)
    knee_sign = 1.0 if chain.upper_rad[3] > -chain.lower_rad[3] else -1.0
    q[3] = knee_sign * knee_rad
    hip_pitch = int(np.argmax(np.abs(chain.axis[:3, 1])))
    q[hip_pitch] = -0.5 * q[3] * np.sign(chain.axis[hip_pitch, 1]) * np.sign(chain.axis[3, 1])
    q[4] = -0.5 * q[3] * np.sign(chain.axis[4, 1]) * np.sign(chain.axis[3, 1])
    return q


COARSE_STRIDE = 16
"""A new horizon's first guess: the IK of every this many samples, interpolated."""


class NumericLegIk:
    """Batched damped Newton IK of any 6-DOF leg: the sole pose from the pelvis pose.

    Every sample of a horizon is solved at once (numpy over the sample axis), and a
    sample leaves the batch once it has converged. Each iteration solves the Newton
    step :math:`J\\,\\Delta q = e` (the damped :math:`(J^T J + \\lambda I)\\,\\Delta q
    = J^T e` where J is singular, a stretched leg) with the geometric
    Jacobian :math:`J_k = [a_k \\times (p - o_k);\\ a_k]` and the error
    :math:`e = [p^* - p;\\ \\log(R^* R^T)^\\vee]`, all in the pelvis frame. The start
    is the previous call's solution when the horizon has the same length (the
    multi-body correction's passes move the pelvis by millimetres, so one or two
    iterations converge), else ``q_start`` or the zero pose; a sample whose guess is
    poor converges in a few more iterations, since the leg has no nearby second
    solution while the knee stays bent.

    Args:
        chain: The leg.
        tolerance: Largest position (m) and orientation (rad) error accepted.
        max_iterations: Iterations before giving up (the result is then the nearest
            configuration found, as the closed form's stretched knee is).
        damping: Levenberg-Marquardt damping :math:`\\lambda`.
    """

    def __init__(
        self,
        chain: LegChain,
        tolerance: float = 1e-9,
        max_iterations: int = 30,
        damping: float = 1e-9,
    ) -> None:
        self.chain = chain
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.damping = damping
        self._last: np.ndarray | None = None
        self.iterations_used = 0
        self.samples_solved = 0

    def reset(self) -> None:
        """No warm start: the next call starts from the bent-knee guess."""
        self._last = None

    def advance(self, samples: int) -> None:
        """The next horizon starts ``samples`` later: drop them from the warm start."""
        if self._last is not None and 0 < samples < self._last.shape[0]:
            self._last = self._last[samples:]

    @property
    def warm_start(self) -> np.ndarray | None:
        """The last solution, the next call's start, shape (N, 6); ``None`` before."""
        return self._last

    def solve(
        self,
        p_world_pelvis: np.ndarray,
        R_world_pelvis: np.ndarray,
        p_world_sole: np.ndarray,
        R_world_sole: np.ndarray,
        q_start: np.ndarray | None = None,
    ) -> np.ndarray:
        """Joint angles that put the sole on its target, shape (N, 6).

        Args:
            p_world_pelvis: Pelvis origins, shape (N, 3).
            R_world_pelvis: Pelvis orientations, shape (N, 3, 3).
            p_world_sole: Sole targets, shape (N, 3).
            R_world_sole: Sole orientations, shape (N, 3, 3).
            q_start: Initial guess, shape (N, 6) or (6,).
        """
        self.samples_solved = 0
        n = p_world_pelvis.shape[0]
        Rt = R_world_pelvis.transpose(0, 2, 1)
        p_target = np.einsum("nij,nj->ni", Rt, p_world_sole - p_world_pelvis)
        R_target = Rt @ R_world_sole
        if q_start is not None:
            q = np.broadcast_to(np.asarray(q_start, dtype=float), (n, 6)).copy()
        elif self._last is not None:
            # The previous horizon at the same samples, its last sample beyond it.
            q = np.empty((n, 6))
            m = min(n, self._last.shape[0])
            q[:m] = self._last[:m]
            q[m:] = self._last[-1]
        else:
            q = np.broadcast_to(bent_knee_start(self.chain), (n, 6)).copy()
        same_horizon = q_start is None and self._last is not None and len(self._last) == n
        if not same_horizon and n >= 4 * COARSE_STRIDE:
            # A new horizon: solve every COARSE_STRIDE-th sample first, then start every
            # sample from the angles interpolated between them (a first guess within
            # ~1e-3 rad, two Newton iterations from the tolerance).
            coarse = np.unique(np.append(np.arange(0, n, COARSE_STRIDE), n - 1))
            q_coarse, _ = self._newton(p_target[coarse], R_target[coarse], q[coarse])
            q = np.stack([np.interp(np.arange(n), coarse, q_coarse[:, j]) for j in range(6)], 1)
        q, self.iterations_used = self._newton(p_target, R_target, q)
        self._last = q.copy()
        return q

    def _newton(
        self, p_target: np.ndarray, R_target: np.ndarray, q: np.ndarray
    ) -> tuple[np.ndarray, int]:
        """Newton iterations from ``q`` (N, 6) on targets in the pelvis frame."""
        q = q.copy()
        n = q.shape[0]
        eye = self.damping * np.eye(6)
        active = np.arange(n)  # samples not yet converged
        for iteration in range(self.max_iterations + 1):
            qa = q[active]
            R, p, axes, anchors = chain_forward(self.chain, qa)
            self.samples_solved += len(active)
            error = np.empty((len(active), 6))
            error[:, :3] = p_target[active] - p
            E = R_target[active] @ R.transpose(0, 2, 1)
            # log(E)^vee: the rotation vector of the orientation error.
            vee = 0.5 * np.stack(
                [E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], 1
            )
            cos = np.clip(0.5 * (np.trace(E, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
            angle = np.arccos(cos)
            sin = np.sin(angle)
            scale = np.where(sin > 1e-9, angle / np.maximum(sin, 1e-12), 1.0)
            error[:, 3:] = vee * scale[:, None]
            # Converged samples keep their angles; the others take a Newton step.
            todo = np.max(np.abs(error), axis=1) >= self.tolerance
            if not todo.any() or iteration == self.max_iterations:
                break
            if not todo.all():
                active, qa, error = active[todo], qa[todo], error[todo]
                p, axes, anchors = p[todo], axes[todo], anchors[todo]
            Jt = np.empty((len(active), 6, 6))  # J transposed: row k is joint k's column
            Jt[:, :, :3] = np.cross(axes, p[:, None, :] - anchors)
            Jt[:, :, 3:] = axes
            J = Jt.transpose(0, 2, 1)
            try:  # the leg's Jacobian is square: a Newton step
                dq = np.linalg.solve(J, error[..., None])[..., 0]
            except np.linalg.LinAlgError:  # a stretched leg: Levenberg-Marquardt
                dq = np.linalg.solve(Jt @ J + eye, np.einsum("nij,nj->ni", Jt, error)[..., None])
                dq = dq[..., 0]
            # A Newton step beyond 0.3 rad leaves the region where it is a good model.
            step = np.minimum(1.0, 0.3 / np.maximum(np.max(np.abs(dq), axis=1), 1e-12))
            q[active] = qa + dq * step[:, None]
        return q, iteration
