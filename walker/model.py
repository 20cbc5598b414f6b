"""The compiled robot and every name walker looks up in it, in one place.

The robot's own names (its pelvis, its leg joints) come from its description
(``models/<name>/robot.toml``, :mod:`walker.robots.description`); the names of what
the builder adds (sole sites, F/T and contact sensors, the ``home`` keyframe) are
walker's, in :mod:`walker.robots.builder`. Nothing else in walker indexes
``qpos``/``qvel``/``sensordata`` by a magic number: it asks :class:`RobotModel` for
the addresses, which are looked up by name once.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import hashlib
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from walker.components.settings import StabilizerGains
from walker.errors import DescriptionError, FieldError, ModelError
from walker.planning.footsteps import Side
from walker.robots import DEFAULT_ROBOT, find_description, models_dir
from walker.robots.builder import (
    ACCEL_SENSOR,
    COM_SENSOR,
    COM_VEL_SENSOR,
    CONTACT_SENSOR,
    FEET_CONTACT_SENSOR,
    FORCE_SENSOR,
    FT_SITE,
    GYRO_SENSOR,
    HOME_KEY,
    SOLE_GEOM,
    SOLE_SITE,
    TORQUE_SENSOR,
    build_legs_model,
    build_model,
)
from walker.robots.description import ModelSource, RobotDescription
from walker.robots.leg_ik import LegChain, chain_forward, leg_chain
from walker.terrain import Terrain

SIDES: tuple[Side, Side] = ("left", "right")
__all__ = [
    "ACCEL_SENSOR",
    "COM_SENSOR",
    "COM_VEL_SENSOR",
    "CONTACT_SENSOR",
    "FORCE_SENSOR",
    "FT_SITE",
    "GYRO_SENSOR",
    "HOME_KEY",
    "SIDES",
    "SOLE_GEOM",
    "SOLE_SITE",
    "TORQUE_SENSOR",
    "LegGeometry",
    "RobotModel",
]
CLOSED_FORM_TOLERANCE = 1e-9
"""How exactly a leg must have HRP-2's structure for the closed-form IK, m and rad."""


def default_model_dir() -> Path:
    """``models/hrp2l`` of this checkout (the reference robot's folder)."""
    return models_dir() / DEFAULT_ROBOT


def default_scene_path() -> Path:
    """The reference robot's MJCF scene."""
    return default_model_dir() / "scene.xml"


@dataclass(frozen=True)
class LegGeometry:
    """One leg of HRP-2's kind, for the closed-form IK (all in the pelvis frame).

    Attributes:
        hip_in_pelvis_m: Hip joint centre, where the three hip axes intersect, (3,).
        thigh_m: Hip to knee.
        shank_m: Knee to ankle.
        ankle_to_sole_m: Ankle joint centre to the sole, along the foot's -z.
        ankle_in_sole_m: The ankle centre in the sole frame, (3,) (x, y may be nonzero
            when the sole is not centred under the ankle).
    """

    hip_in_pelvis_m: np.ndarray
    thigh_m: float
    shank_m: float
    ankle_to_sole_m: float
    ankle_in_sole_m: np.ndarray


@dataclass(frozen=True)
class LegSpan:
    """The straight leg's reach, for any leg (in the pelvis frame, zero angles).

    Attributes:
        hip_in_pelvis_m: The first hip joint's anchor, (3,).
        length_m: From there to the last ankle joint's anchor, the leg straight.
        ankle_in_sole_m: That ankle anchor in the sole frame, (3,).
    """

    hip_in_pelvis_m: np.ndarray
    length_m: float
    ankle_in_sole_m: np.ndarray


def leg_span(chain: LegChain, geometry: LegGeometry | None) -> LegSpan:
    """The leg's :class:`LegSpan`; HRP-2's kind from its closed-form dimensions."""
    if geometry is not None:
        return LegSpan(
            geometry.hip_in_pelvis_m, geometry.thigh_m + geometry.shank_m, geometry.ankle_in_sole_m
        )
    _, _, _, anchors = chain_forward(chain, np.zeros((1, 6)))
    hip, ankle = anchors[0, 0], anchors[0, 5]
    return LegSpan(
        hip.copy(),
        float(np.linalg.norm(ankle - hip)),
        chain.sole_rot.T @ (chain.anchor[5] - chain.sole_pos),
    )


def closed_form_geometry(chain: LegChain) -> LegGeometry | None:
    """The leg's dimensions when HRP-2's closed-form IK applies to it, else ``None``.

    It applies when, at zero angles and in the pelvis frame, the joints are hip yaw (z),
    roll (x), pitch (y) about one point, the knee (y) straight below it, ankle pitch (y)
    and roll (x) about one point straight below the knee, and the sole frame is the
    pelvis frame's orientation.
    """
    R, _, axes, anchors = chain_forward(chain, np.zeros((1, 6)))
    axes, anchors = axes[0], anchors[0]
    expected = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0], [0, 1, 0], [0, 1, 0], [1, 0, 0]])
    tol = CLOSED_FORM_TOLERANCE
    hip, knee, ankle = anchors[0], anchors[3], anchors[4]
    if (
        np.abs(axes - expected).max() > tol
        or np.abs(anchors[:3] - hip).max() > tol
        or np.abs(anchors[5] - ankle).max() > tol
        or np.abs(knee[:2] - hip[:2]).max() > tol
        or np.abs(ankle[:2] - hip[:2]).max() > tol
        or np.abs(R[0] - np.eye(3)).max() > tol
    ):
        return None
    # In the foot's own frame (exact for a hand-written model's round numbers).
    ankle_in_sole = chain.sole_rot.T @ (chain.anchor[5] - chain.sole_pos)
    return LegGeometry(
        hip_in_pelvis_m=hip.copy(),
        thigh_m=float(np.linalg.norm(knee - hip)),
        shank_m=float(np.linalg.norm(ankle - knee)),
        ankle_to_sole_m=float(ankle_in_sole[2]),
        ankle_in_sole_m=ankle_in_sole,
    )


def check_stabilizer_table(description: RobotDescription) -> None:
    """Check a description's ``[walk.stabilizer]`` table against
    :class:`~walker.components.settings.StabilizerGains`: every key one of its fields,
    of its type, in its range.

    Raises:
        DescriptionError: Naming the robot.toml and the dotted key.
    """
    where = str(description.path)
    fields = {f.name: f for f in dataclasses.fields(StabilizerGains) if f.name != "kind_params"}
    defaults = StabilizerGains()
    for key, value in description.stabilizer.items():
        dotted = f"walk.stabilizer.{key}"
        if key not in fields:
            close = difflib.get_close_matches(key, fields, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise DescriptionError(
                where, dotted, f"unknown key; {hint}allowed: {', '.join(fields)}"
            )
        default = getattr(defaults, key)
        if isinstance(default, bool):
            ok, kind = isinstance(value, bool), "true or false"
        elif isinstance(default, str):
            ok, kind = isinstance(value, str), "a string"
        else:
            ok, kind = not isinstance(value, bool) and isinstance(value, int | float), "a number"
        if not ok:
            raise DescriptionError(where, dotted, f"must be {kind}, got {value!r}")
    try:
        StabilizerGains(**description.stabilizer)
    except FieldError as err:
        raise DescriptionError(where, f"walk.stabilizer.{err.key}", err.message) from None


class RobotModel:
    """A compiled robot with the addresses walker needs, looked up by name once.

    Args:
        path: An MJCF scene to load instead of the description's own source (it must
            use the description's names); ``None`` builds the description's model.
        robot: The robot: a name under ``models/`` (default ``hrp2l``) or a description.

    Raises:
        DescriptionError: No such robot, or its description is invalid.
        ModelError: The model is missing, fails to compile (MuJoCo's message is kept),
            or lacks a joint, site, sensor or keyframe that walker needs.
    """

    def __init__(
        self,
        path: str | os.PathLike[str] | None = None,
        robot: str | RobotDescription | None = None,
    ) -> None:
        description = (
            robot
            if isinstance(robot, RobotDescription)
            else find_description(robot or DEFAULT_ROBOT)
        )
        check_stabilizer_table(description)
        if path is not None:
            scene = Path(path)
            if scene.is_dir():
                raise ModelError(f"{scene}: is a directory; expected an MJCF .xml file")
            if not scene.is_file():
                raise ModelError(f"{scene}: model file not found")
            description = dataclasses.replace(description, source=ModelSource(mjcf=scene.resolve()))
        self._setup(description, Path(path) if path is not None else description.path,
                    build_model(description))  # fmt: skip

    def with_terrain(self, terrain: Terrain) -> RobotModel:
        """The same robot on a terrain (:mod:`walker.terrain`): its model with the
        terrain's geometry, and :attr:`terrain` set. A flat terrain gives ``self``.

        The legs-only model (:attr:`legs`: the IK, the feedforward, the horizon's
        inverse dynamics) has no contacts to change and stays the flat one.
        """
        if terrain == self.terrain:
            return self
        view = RobotModel.__new__(RobotModel)
        view._setup(self.description, self.path, build_model(self.description, terrain), terrain)
        return view

    def _setup(
        self,
        description: RobotDescription,
        path: Path,
        model: mujoco.MjModel,
        terrain: Terrain | None = None,
    ) -> None:
        """Look up every address on a built model."""
        self.description = description
        self.terrain = terrain if terrain is not None else Terrain()
        """The ground the model was built with (flat: the robot's own model)."""
        self.name = description.name
        self.path = path
        self.model = model
        m = self.model
        self.joint_names: tuple[str, ...] = description.joint_names
        self.pelvis_name = description.pelvis_body
        try:
            self.pelvis_body = m.body(self.pelvis_name).id
            free = [
                j
                for j in range(m.njnt)
                if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
                and int(m.jnt_bodyid[j]) == self.pelvis_body
            ]
            if not free:
                raise KeyError(f"a free joint on {self.pelvis_name!r}")
            self.root_joint = free[0]
            self.root_qpos = int(m.jnt_qposadr[free[0]])
            self.root_dof = int(m.jnt_dofadr[free[0]])
            self.joint_qpos = np.array([m.jnt_qposadr[m.joint(n).id] for n in self.joint_names])
            self.joint_dof = np.array([m.jnt_dofadr[m.joint(n).id] for n in self.joint_names])
            actuated = {int(m.actuator_trnid[i, 0]): i for i in range(m.nu)}
            self.actuator = np.array([actuated[m.joint(n).id] for n in self.joint_names])
            self.foot_body = {
                s: int(m.jnt_bodyid[m.joint(description.leg_joints[s][-1]).id]) for s in SIDES
            }
            self.sole_site = {s: m.site(SOLE_SITE[s]).id for s in SIDES}
            self.sole_geom = {s: m.geom(SOLE_GEOM[s]).id for s in SIDES}
            self.ft_site = {s: m.site(FT_SITE[s]).id for s in SIDES}
            self.sensor = {
                name: (int(m.sensor(name).adr[0]), int(m.sensor(name).dim[0]))
                for name in (
                    *FORCE_SENSOR.values(),
                    *TORQUE_SENSOR.values(),
                    *CONTACT_SENSOR.values(),
                    COM_SENSOR,
                    COM_VEL_SENSOR,
                    GYRO_SENSOR,
                    ACCEL_SENSOR,
                    FEET_CONTACT_SENSOR,
                )
            }
            self.home_key = m.key(HOME_KEY).id
        except KeyError as exc:
            raise ModelError(f"{self.path}: the model lacks a required element: {exc}") from exc
        # Joints outside the legs, held at their home angles by their servos.
        legs = set(self.joint_names)
        self.upper_joint_names = tuple(
            m.joint(j).name
            for j in range(m.njnt)
            if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE and m.joint(j).name not in legs
        )
        self.chain = {
            s: leg_chain(m, self.pelvis_name, description.leg_joints[s], SOLE_SITE[s])
            for s in SIDES
        }
        geometry = {s: closed_form_geometry(self.chain[s]) for s in SIDES}
        self.leg_span = {s: leg_span(self.chain[s], geometry[s]) for s in SIDES}
        # The closed-form horizon IK where both legs have HRP-2's structure.
        self.leg: dict[str, LegGeometry] | None = (
            {s: g for s, g in geometry.items() if g is not None}
            if all(g is not None for g in geometry.values())
            else None
        )
        self.total_mass_kg = float(m.body_subtreemass[self.pelvis_body])
        home = mujoco.MjData(m)
        self.reset_home(home)
        self.home_qpos = home.qpos.copy()
        # The default cart height z_c: the CoM height at the ``home`` keyframe, m.
        self.home_com_height_m = float(home.subtree_com[self.pelvis_body][2])
        self.sha256 = hashlib.sha256(self._model_text()).hexdigest()
        self.sole_size_m = (description.sole.length_m, description.sole.width_m)
        geom = m.geom(self.sole_geom["left"])
        if geom.type == mujoco.mjtGeom.mjGEOM_BOX:  # an MJCF's own sole box decides
            self.sole_size_m = (2.0 * float(geom.size[0]), 2.0 * float(geom.size[1]))
        self.body_names = tuple(m.body(i).name for i in range(m.nbody))
        self.joint_range = np.array([m.jnt_range[m.joint(n).id] for n in self.joint_names])
        self.ankle_index = {
            s: (self.joint_names.index(description.leg_joints[s][4]),
                self.joint_names.index(description.leg_joints[s][5]))
            for s in SIDES
        }  # fmt: skip

    @functools.cached_property
    def legs(self) -> RobotModel:
        """The robot with its upper body welded at home: the free joint and the legs.

        The loop's IK, its torque feedforward and the horizon's inverse dynamics run on
        it (the same masses; half the degrees of freedom of Talos or G1). A robot with
        no joint outside its legs is its own.
        """
        if not self.upper_joint_names:
            return self
        view = RobotModel.__new__(RobotModel)
        view._setup(self.description, self.path, build_legs_model(self.description))
        return view

    def legs_qpos(self, qpos: np.ndarray) -> np.ndarray:
        """A configuration of this model in the layout of :attr:`legs`."""
        legs = self.legs
        if legs is self:
            return np.asarray(qpos, dtype=float).copy()
        out = legs.model.qpos0.copy()
        out[legs.root_qpos : legs.root_qpos + 7] = qpos[self.root_qpos : self.root_qpos + 7]
        out[legs.joint_qpos] = qpos[self.joint_qpos]
        return out

    def _model_text(self) -> bytes:
        """The description and the source files: what the model was built from."""
        source = self.description.source
        texts = [self.description.path.read_bytes()] if self.description.path.is_file() else []
        if source.mjcf is not None:
            texts.append(source.mjcf.read_bytes())
            try:
                includes = [
                    e.get("file", "") for e in ET.parse(source.mjcf).getroot().iter("include")
                ]
            except (ET.ParseError, OSError):
                includes = []
            for name in includes:
                included = source.mjcf.parent / name
                if name and included.is_file():
                    texts.append(included.read_bytes())
        return b"".join(texts)

    def stabilizer_gains(self, **overrides: Any) -> StabilizerGains:
        """walker's stabilizer gains with this robot's ``walk.stabilizer`` on top, then
        ``overrides``."""
        return StabilizerGains(**{**self.description.stabilizer, **overrides})

    def sensor_data(self, data: mujoco.MjData, name: str) -> np.ndarray:
        """A copy of one sensor's output."""
        adr, dim = self.sensor[name]
        return data.sensordata[adr : adr + dim].copy()

    def reset_home(self, data: mujoco.MjData) -> None:
        """Reset ``data`` to the ``home`` keyframe and run forward kinematics."""
        mujoco.mj_resetDataKeyframe(self.model, data, self.home_key)
        mujoco.mj_forward(self.model, data)

    def joint_positions(self, data: mujoco.MjData) -> np.ndarray:
        """The 12 leg joint angles in :attr:`joint_names` order."""
        return data.qpos[self.joint_qpos].copy()
