"""The MJCF model and every name walker looks up in it, in one place.

Nothing else in walker indexes ``qpos``/``qvel``/``sensordata`` by a magic number:
it asks :class:`RobotModel` for the addresses, which are looked up by name once.
"""

from __future__ import annotations

import hashlib
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from walker.errors import ModelError
from walker.planning.footsteps import Side

SIDES: tuple[Side, Side] = ("left", "right")
LEG_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
JOINT_NAMES = tuple(f"{side}_{j}" for side in SIDES for j in LEG_JOINTS)
ROOT_JOINT = "root"
PELVIS_BODY = "pelvis"
FOOT_BODY = {"left": "left_foot", "right": "right_foot"}
SOLE_SITE = {"left": "left_sole", "right": "right_sole"}
SOLE_GEOM = {"left": "left_sole", "right": "right_sole"}
FT_SITE = {"left": "left_ankle_ft", "right": "right_ankle_ft"}
FORCE_SENSOR = {"left": "left_ankle_force", "right": "right_ankle_force"}
TORQUE_SENSOR = {"left": "left_ankle_torque", "right": "right_ankle_torque"}
CONTACT_SENSOR = {"left": "left_foot_contact", "right": "right_foot_contact"}
COM_SENSOR = "com"
COM_VEL_SENSOR = "com_vel"
GYRO_SENSOR = "imu_gyro"
ACCEL_SENSOR = "imu_accel"
HOME_KEY = "home"


def default_model_dir() -> Path:
    """``models/hrp2l`` of this checkout, or ``$WALKER_MODEL_DIR`` when set."""
    env = os.environ.get("WALKER_MODEL_DIR")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[1] / "models" / "hrp2l"


def default_scene_path() -> Path:
    """The scene (floor, light, robot) that simulations load."""
    return default_model_dir() / "scene.xml"


@dataclass(frozen=True)
class LegGeometry:
    """Dimensions of one leg, read from the compiled model (all in the pelvis frame).

    Attributes:
        hip_in_pelvis_m: Hip joint centre, where the three hip axes intersect, (3,).
        thigh_m: Hip to knee.
        shank_m: Knee to ankle.
        ankle_to_sole_m: Ankle joint centre to the sole, along the foot's -z.
    """

    hip_in_pelvis_m: np.ndarray
    thigh_m: float
    shank_m: float
    ankle_to_sole_m: float


def _locate_compile_error(path: Path, exc: ValueError) -> tuple[str, str]:
    """The file at fault and MuJoCo's message, in one line.

    MuJoCo reports an error inside an ``<include>``d file (a user's edited
    ``hrp2l.xml`` under ``scene.xml``) at "line 0" and without the file's name. The
    included files are then compiled alone, which gives the file and the line (an
    error MuJoCo places at a line of ``path`` itself is left as it is).

    Returns:
        ``(where, message)``: ``"<file>"``, or ``"<included> (included from <file>)"``.
    """
    message = " ".join(str(exc).split())
    line = re.search(r"line (\d+)", message)
    if line is not None and int(line.group(1)) > 0:
        return str(path), message  # the error is in this file, at that line
    try:
        includes = [e.get("file", "") for e in ET.parse(path).getroot().iter("include")]
    except (ET.ParseError, OSError):
        return str(path), message
    for name in includes:
        included = path.parent / name
        if not name or not included.is_file():
            continue
        try:
            mujoco.MjModel.from_xml_path(str(included))
        except ValueError as inner:
            return f"{included} (included from {path})", " ".join(str(inner).split())
    return str(path), message


class RobotModel:
    """A compiled model with the addresses walker needs, looked up by name once.

    Args:
        path: MJCF scene file; defaults to :func:`default_scene_path`.

    Raises:
        ModelError: The file is missing, fails to compile (MuJoCo's message is kept),
            or lacks a joint, site, sensor or keyframe that walker needs.
    """

    def __init__(self, path: str | os.PathLike[str] | None = None) -> None:
        self.path = Path(path) if path is not None else default_scene_path()
        if self.path.is_dir():
            raise ModelError(f"{self.path}: is a directory; expected an MJCF .xml file")
        if not self.path.is_file():
            raise ModelError(f"{self.path}: model file not found")
        try:
            self.model = mujoco.MjModel.from_xml_path(str(self.path))
        except ValueError as exc:
            where, message = _locate_compile_error(self.path, exc)
            raise ModelError(f"{where}: MuJoCo could not compile the model: {message}") from exc
        m = self.model
        try:
            self.root_qpos = int(m.jnt_qposadr[m.joint(ROOT_JOINT).id])
            self.root_dof = int(m.jnt_dofadr[m.joint(ROOT_JOINT).id])
            self.joint_qpos = np.array([m.jnt_qposadr[m.joint(n).id] for n in JOINT_NAMES])
            self.joint_dof = np.array([m.jnt_dofadr[m.joint(n).id] for n in JOINT_NAMES])
            self.actuator = np.array([m.actuator(n).id for n in JOINT_NAMES])
            self.pelvis_body = m.body(PELVIS_BODY).id
            self.foot_body = {s: m.body(FOOT_BODY[s]).id for s in SIDES}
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
                )
            }
            self.home_key = m.key(HOME_KEY).id
            self.leg = {side: self._leg_geometry(side) for side in SIDES}
        except KeyError as exc:
            raise ModelError(f"{self.path}: the model lacks a required element: {exc}") from exc
        self.total_mass_kg = float(m.body_subtreemass[self.pelvis_body])
        home = mujoco.MjData(m)
        self.reset_home(home)
        # The default cart height z_c: the CoM height at the ``home`` keyframe, m.
        self.home_com_height_m = float(home.subtree_com[self.pelvis_body][2])
        self.sha256 = hashlib.sha256(self._model_text()).hexdigest()
        geom = m.geom(self.sole_geom["left"])
        self.sole_size_m = (2.0 * float(geom.size[0]), 2.0 * float(geom.size[1]))
        self.body_names = tuple(m.body(i).name for i in range(m.nbody))
        self.joint_range = np.array([m.jnt_range[m.joint(n).id] for n in JOINT_NAMES])

    def _model_text(self) -> bytes:
        texts = [self.path.read_bytes()]
        robot = self.path.parent / "hrp2l.xml"
        if robot.is_file() and robot != self.path:
            texts.append(robot.read_bytes())
        return b"".join(texts)

    def _leg_geometry(self, side: Side) -> LegGeometry:
        m = self.model
        hip = m.body(f"{side}_hip_yaw_link").pos.copy()
        for name in (f"{side}_hip_roll_link", f"{side}_thigh"):
            hip = hip + m.body(name).pos
        thigh = float(np.linalg.norm(m.body(f"{side}_shank").pos))
        shank = float(np.linalg.norm(m.body(f"{side}_ankle_pitch_link").pos))
        sole = m.site(SOLE_SITE[side]).pos
        return LegGeometry(hip, thigh, shank, float(-sole[2]))

    def sensor_data(self, data: mujoco.MjData, name: str) -> np.ndarray:
        """A copy of one sensor's output."""
        adr, dim = self.sensor[name]
        return data.sensordata[adr : adr + dim].copy()

    def reset_home(self, data: mujoco.MjData) -> None:
        """Reset ``data`` to the ``home`` keyframe and run forward kinematics."""
        mujoco.mj_resetDataKeyframe(self.model, data, self.home_key)
        mujoco.mj_forward(self.model, data)

    def joint_positions(self, data: mujoco.MjData) -> np.ndarray:
        """The 12 leg joint angles in :data:`JOINT_NAMES` order."""
        return data.qpos[self.joint_qpos].copy()
