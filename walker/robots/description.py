"""Robot descriptions: one ``models/<name>/robot.toml`` per robot, read into a typed record.

A description names everything walker needs to know about a biped and never assumes
another robot's names (mc_rtc's ``RobotModule`` as data, Menagerie's one folder a robot):

- the model source: an MJCF file beside the description, or a URDF inside an installed
  Python package (found through the package's metadata, never copied);
- the pelvis (the floating base) and the six leg joints of each side, hip to ankle;
- the sole rectangle and where it sits in the foot (the body of the last leg joint);
- the upper-body joints' home angles (they are held there by their servos);
- the servo gains and force limits;
- the CoM heights (home and the band a walk may use), the fall height, the step reach
  and any stabilizer gains that must differ from walker's defaults.

Pure Python (``tomllib``); :mod:`walker.robots.builder` turns a description into a
MuJoCo model. Every problem raises :class:`~walker.errors.DescriptionError` naming the
file and the dotted key, in one line, like the scenario parser.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from walker.errors import DescriptionError
from walker.planning.footsteps import StepLimits
from walker.tomlfile import MAX_BYTES, load_toml

SIDES = ("left", "right")
LEG_ROLES = ("hip_1", "hip_2", "hip_3", "knee", "ankle_pitch", "ankle_roll")
"""The six leg joints, hip to ankle. Only the knee (4th) and the two ankle joints (5th
pitch, 6th roll) have fixed roles: the stabilizer's ankle offsets go to them. The three
hip joints may come in any order (HRP-2 and Talos: yaw, roll, pitch; G1: pitch, roll,
yaw)."""


@dataclass(frozen=True)
class ModelSource:
    """Where the robot's kinematics, inertias and meshes come from.

    Attributes:
        mjcf: An MJCF file, absolute (resolved against the description's folder).
        urdf: A URDF path inside ``package``'s data folder.
        package: The installed distribution that ships the URDF (PyPI name).
        package_dir: The data folder inside that distribution, relative to its
            install prefix; ``package://`` URIs in the URDF resolve against it.
    """

    mjcf: Path | None = None
    urdf: str | None = None
    package: str | None = None
    package_dir: str = ""


@dataclass(frozen=True)
class SoleDescription:
    """The sole: a rectangle in the foot's frame, flat when the leg's joints are zero.

    Attributes:
        length_m: Along the foot's x axis.
        width_m: Along the foot's y axis.
        center_in_foot_m: The sole centre (on the sole's bottom face) in the frame of
            the foot body (the body of the last leg joint), (x, y, z).
        ft_in_foot_m: The ankle F/T sensor's point in the foot frame; default the
            last leg joint's anchor.
    """

    length_m: float
    width_m: float
    center_in_foot_m: tuple[float, float, float]
    ft_in_foot_m: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class ServoDescription:
    """Position servos on every joint (MuJoCo ``<position>`` actuators).

    Attributes:
        kp_nm_per_rad: Stiffness.
        kv_nms_per_rad: Velocity damping.
        timeconst_s: First-order filter of the command (0: none).
        armature_kgm2: Reflected rotor inertia added to every joint.
        damping_nms_per_rad: Joint viscous damping.
        leg_force_limit_nm: Torque limit of the six leg joints, hip to ankle.
        upper_force_limit_nm: Torque limit of every other joint.
    """

    kp_nm_per_rad: float = 20000.0
    kv_nms_per_rad: float = 1200.0
    timeconst_s: float = 0.005
    armature_kgm2: float = 0.1
    damping_nms_per_rad: float = 2.0
    leg_force_limit_nm: tuple[float, ...] = (150.0, 300.0, 300.0, 400.0, 300.0, 200.0)
    upper_force_limit_nm: float = 200.0


@dataclass(frozen=True)
class RobotDescription:
    """Everything walker knows about one robot.

    Attributes:
        name: Short name (the folder's name), used by ``--robot``.
        summary: One line: what the robot is.
        path: The description file.
        source: The model source.
        pelvis_body: The floating base body.
        leg_joints: Per side, the six leg joint names, hip to ankle.
        sole: The sole rectangle.
        upper_body_home_rad: Home angles of joints outside the legs (others: 0), rad.
        servo: The servos.
        home_com_height_m: CoM height of the home keyframe the builder solves; ``None``
            keeps an MJCF's own ``home`` keyframe.
        com_height_band_m: Cart heights a scenario may ask for, (low, high), m.
        fall_height_m: Pelvis height below which the robot has fallen, m.
        reach: Step reach, :class:`~walker.planning.footsteps.StepLimits` fields
            (``sx_min_m``, ``sx_max_m``, ``sy_min_m``, ``sy_max_m``,
            ``stheta_max_rad``, ``reach_inward_m``).
        stabilizer: :class:`~walker.control.stabilizer.StabilizerGains` fields that
            differ from walker's defaults for this robot.
        licence: The licence of the model files (they keep their own).
    """

    name: str
    summary: str
    path: Path
    source: ModelSource
    pelvis_body: str
    leg_joints: Mapping[str, tuple[str, ...]]
    sole: SoleDescription
    upper_body_home_rad: Mapping[str, float] = field(default_factory=dict)
    servo: ServoDescription = ServoDescription()
    home_com_height_m: float | None = None
    com_height_band_m: tuple[float, float] = (0.60, 0.76)
    fall_height_m: float = 0.45
    reach: Mapping[str, float] = field(default_factory=dict)
    stabilizer: Mapping[str, Any] = field(default_factory=dict)
    licence: str = ""

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The twelve leg joints: the left leg's six, then the right's."""
        return (*self.leg_joints["left"], *self.leg_joints["right"])

    @property
    def folder(self) -> Path:
        """The robot's folder (``models/<name>``)."""
        return self.path.parent


# --------------------------------------------------------------------------- parsing

_TOP = ("name", "summary", "licence", "model", "legs", "sole", "upper_body", "servo", "walk")
_MODEL = ("mjcf", "urdf", "package", "package_dir")
_LEGS = ("pelvis", "left", "right")
_SOLE = ("length_m", "width_m", "center_in_foot_m", "ft_in_foot_m")
_UPPER = ("home_deg",)
_SERVO = tuple(f.name for f in dataclasses.fields(ServoDescription))
_WALK = ("home_com_height_m", "com_height_band_m", "fall_height_m", "reach", "stabilizer")
_REACH = ("sx_min_m", "sx_max_m", "sy_min_m", "sy_max_m", "stheta_max_deg", "reach_inward_m")


class _Reader:
    """One table of the description: its dotted prefix, its allowed keys, typed reads."""

    def __init__(self, path: str, prefix: str, data: object, allowed: Collection[str]) -> None:
        self.path, self.prefix = path, prefix
        if not isinstance(data, dict):
            raise self.error("", f"must be a table, got {type(data).__name__}")
        self.data: dict[str, object] = data
        for key in data:
            if key not in allowed:
                close = difflib.get_close_matches(key, list(allowed), n=1)
                hint = f"did you mean '{close[0]}'? " if close else ""
                raise self.error(key, f"unknown key; {hint}allowed: {', '.join(allowed)}")

    def error(self, key: str, message: str) -> DescriptionError:
        dotted = ".".join(p for p in (self.prefix, key) if p)
        return DescriptionError(self.path, dotted or None, message)

    def table(self, key: str, allowed: Collection[str]) -> _Reader:
        prefix = ".".join(p for p in (self.prefix, key) if p)
        return _Reader(self.path, prefix, self.data.get(key, {}), allowed)

    def string(self, key: str, default: str | None = None) -> str:
        value = self.data.get(key, default)
        if value is None:
            raise self.error(key, "missing required key; expected a string")
        if not isinstance(value, str) or (key in self.data and not value.strip()):
            raise self.error(key, f"must be a non-empty string, got {value!r}")
        return value

    def number(self, key: str, default: float | None = None, positive: bool = False) -> float:
        value = self.data.get(key, default)
        if value is None:
            raise self.error(key, "missing required key; expected a number")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"must be a number, got {value!r}")
        if not math.isfinite(value) or (positive and value <= 0):
            kind = "a positive finite" if positive else "a finite"
            raise self.error(key, f"got {value!r}; must be {kind} number")
        return float(value)

    def numbers(self, key: str, count: int, default: tuple[float, ...] | None = None) -> tuple:
        value = self.data.get(key, default)
        if value is None:
            raise self.error(key, f"missing required key; expected {count} numbers")
        if (
            not isinstance(value, (list, tuple))
            or len(value) != count
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
            or not all(math.isfinite(v) for v in value)
        ):
            raise self.error(key, f"must be {count} finite numbers, got {value!r}")
        return tuple(float(v) for v in value)


def parse_description(text: str, path: str | os.PathLike[str]) -> RobotDescription:
    """Parse a robot description from TOML text.

    Args:
        text: The TOML document.
        path: The file it came from: the folder that relative paths resolve against,
            and the name in messages.

    Returns:
        The validated description.

    Raises:
        DescriptionError: Invalid TOML, an unknown or missing key, a wrong type or an
            out-of-range value, in one line naming the file and the key.
    """
    path = Path(path)
    where = str(path)
    data = load_toml(text, where, DescriptionError)
    top = _Reader(where, "", data, _TOP)

    model = top.table("model", _MODEL)
    has_mjcf, has_urdf = "mjcf" in model.data, "urdf" in model.data
    if has_mjcf == has_urdf:
        raise model.error("", "give exactly one of 'mjcf' (a file beside this one) or 'urdf'")
    if has_mjcf:
        source = ModelSource(mjcf=(path.parent / model.string("mjcf")).resolve())
    else:
        if "package" not in model.data:
            raise model.error("package", "a URDF comes from an installed package; name it")
        source = ModelSource(
            urdf=model.string("urdf"),
            package=model.string("package"),
            package_dir=model.string("package_dir", ""),
        )

    legs = top.table("legs", _LEGS)
    leg_joints: dict[str, tuple[str, ...]] = {}
    for side in SIDES:
        names = legs.data.get(side)
        if (
            not isinstance(names, list)
            or len(names) != 6
            or not all(isinstance(n, str) and n for n in names)
        ):
            raise legs.error(side, f"must be the 6 leg joint names, hip to ankle; got {names!r}")
        leg_joints[side] = tuple(names)
    if set(leg_joints["left"]) & set(leg_joints["right"]):
        raise legs.error("right", "shares joints with the left leg")

    sole = top.table("sole", _SOLE)
    ft = sole.numbers("ft_in_foot_m", 3) if "ft_in_foot_m" in sole.data else None
    sole_description = SoleDescription(
        length_m=sole.number("length_m", positive=True),
        width_m=sole.number("width_m", positive=True),
        center_in_foot_m=sole.numbers("center_in_foot_m", 3),  # type: ignore[arg-type]
        ft_in_foot_m=ft,  # type: ignore[arg-type]
    )

    upper = top.table("upper_body", _UPPER)
    home = upper.data.get("home_deg", {})
    if not isinstance(home, dict):
        raise upper.error("home_deg", "must be a table of joint = angle in degrees")
    home_reader = _Reader(where, "upper_body.home_deg", home, list(home))
    upper_home = {name: math.radians(home_reader.number(name)) for name in home}
    for name in upper_home:
        if name in leg_joints["left"] or name in leg_joints["right"]:
            raise home_reader.error(name, "is a leg joint; the IK sets those")

    servo_reader = top.table("servo", _SERVO)
    defaults = ServoDescription()
    servo_kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(ServoDescription):
        if f.name not in servo_reader.data:
            continue
        if f.name == "leg_force_limit_nm":
            servo_kwargs[f.name] = servo_reader.numbers(f.name, 6)
            if min(servo_kwargs[f.name]) <= 0:
                raise servo_reader.error(f.name, "torque limits must be positive")
        else:
            positive = f.name not in ("timeconst_s", "armature_kgm2", "damping_nms_per_rad")
            servo_kwargs[f.name] = servo_reader.number(f.name, positive=positive)
            if servo_kwargs[f.name] < 0:
                raise servo_reader.error(f.name, "must be >= 0")
    servo = dataclasses.replace(defaults, **servo_kwargs)

    walk = top.table("walk", _WALK)
    home_height = (
        walk.number("home_com_height_m", positive=True)
        if "home_com_height_m" in walk.data
        else None
    )
    if home_height is None and source.urdf is not None:
        raise walk.error("home_com_height_m", "a URDF robot needs the home CoM height, m")
    band = walk.numbers("com_height_band_m", 2, (0.60, 0.76))
    if not 0 < band[0] < band[1]:
        raise walk.error("com_height_band_m", f"got {list(band)}; needs 0 < low < high")
    if home_height is not None and not band[0] <= home_height <= band[1]:
        raise walk.error("home_com_height_m", f"{home_height} m is outside the band {list(band)}")
    reach_reader = walk.table("reach", _REACH)
    reach = {}
    for key in reach_reader.data:
        value = reach_reader.number(key)
        if key == "stheta_max_deg":
            if not 0.0 < value < 90.0:
                raise reach_reader.error(key, f"got {value:g} deg; allowed (0, 90) deg")
            reach["stheta_max_rad"] = math.radians(value)
        else:
            reach[key] = value
    d = StepLimits()
    sx = (reach.get("sx_min_m", d.sx_min_m), reach.get("sx_max_m", d.sx_max_m))
    sy = (reach.get("sy_min_m", d.sy_min_m), reach.get("sy_max_m", d.sy_max_m))
    if not sx[0] <= 0.0 <= sx[1]:
        raise reach_reader.error("sx_min_m", f"needs sx_min_m <= 0 <= sx_max_m, got {sx[0]:g}, "
                                 f"{sx[1]:g}")  # fmt: skip
    if not 0.0 < sy[0] <= sy[1]:
        raise reach_reader.error("sy_min_m", f"needs 0 < sy_min_m <= sy_max_m, got {sy[0]:g}, "
                                 f"{sy[1]:g}")  # fmt: skip
    stabilizer = walk.data.get("stabilizer", {})
    if not isinstance(stabilizer, dict):
        raise walk.error("stabilizer", "must be a table of stabilizer gains")

    name = top.string("name")
    if name != path.parent.name:
        raise top.error(
            "name", f"must be the robot's folder name, {path.parent.name!r}; got {name!r}"
        )
    return RobotDescription(
        name=name,
        summary=top.string("summary"),
        path=path.resolve(),
        source=source,
        pelvis_body=legs.string("pelvis"),
        leg_joints=leg_joints,
        sole=sole_description,
        upper_body_home_rad=upper_home,
        servo=servo,
        home_com_height_m=home_height,
        com_height_band_m=(band[0], band[1]),
        fall_height_m=walk.number("fall_height_m", 0.45, positive=True),
        reach=reach,
        stabilizer=dict(stabilizer),
        licence=top.string("licence", ""),
    )


def load_description(path: str | os.PathLike[str]) -> RobotDescription:
    """Read a ``robot.toml``.

    Raises:
        DescriptionError: The file is missing, unreadable or invalid.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "robot.toml"
    if not path.is_file():
        raise DescriptionError(str(path), None, "no such file; expected a robot.toml")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read(MAX_BYTES + 1)  # a larger file is refused, not read whole
    except (OSError, UnicodeDecodeError) as err:
        raise DescriptionError(str(path), None, f"cannot read: {err}") from None
    return parse_description(text, path)
