"""MuJoCo models built from robot descriptions with ``mujoco.MjSpec``.

The source (an MJCF beside the description, or a URDF inside an installed package) is
loaded into a spec, and the builder adds what walker needs and the source lacks:

- a free joint on the pelvis (a URDF's base is fixed to the world), and a URDF gets
  the HRP-2L model's physics options (1 ms steps, ``implicitfast``, elliptic cones);
- a position servo on every joint (kp, kv, the command filter, the joint's range as
  the control range) with the description's force limits, armature and damping;
- per foot, a sole box that collides (Menagerie's ``collision`` class: group 3) with
  a sole site on its bottom face, an ankle F/T site with ``force`` and ``torque``
  sensors, and a ``contact`` sensor with ``reduce="netforce"``;
- an IMU site (gyro, accelerometer, orientation) and the CoM sensors
  (``subtreecom``, ``subtreelinvel``) on the pelvis;
- the floor, the light and the sky of the scene;
- a ``home`` keyframe: both soles flat on the floor under the hips, the upper body at
  its home angles, the pelvis placed so that the CoM is at the home height above the
  middle of the feet, the legs solved by the numeric leg IK.

A URDF's own geoms become visual only (group 2, no contacts): the sole boxes are the
only collision geometry, and they collide with the floor and with each other. An MJCF
source that already has an element (by walker's name) keeps its own.
"""

from __future__ import annotations

import copy
import importlib.metadata
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from walker.errors import DescriptionError, ModelError
from walker.robots.description import SIDES, RobotDescription
from walker.robots.leg_ik import NumericLegIk, leg_chain
from walker.robots.terrain_build import add_terrain
from walker.terrain import Terrain

ROOT_JOINT = "root"
SOLE_SITE = {"left": "left_sole", "right": "right_sole"}
SOLE_GEOM = SOLE_SITE
FT_SITE = {"left": "left_ankle_ft", "right": "right_ankle_ft"}
FORCE_SENSOR = {"left": "left_ankle_force", "right": "right_ankle_force"}
TORQUE_SENSOR = {"left": "left_ankle_torque", "right": "right_ankle_torque"}
CONTACT_SENSOR = {"left": "left_foot_contact", "right": "right_foot_contact"}
IMU_SITE = "imu"
COM_SENSOR = "com"
COM_VEL_SENSOR = "com_vel"
GYRO_SENSOR = "imu_gyro"
ACCEL_SENSOR = "imu_accel"
QUAT_SENSOR = "imu_quat"
FEET_CONTACT_SENSOR = "feet_contact"
"""Whether the two soles touch each other: a ``contact`` sensor between them."""
HOME_KEY = "home"
FLOOR_GEOM = "floor"
ROBOTS_EXTRA = "pip install 'walker[robots]'"

SOLE_THICKNESS_M = 0.02
"""Height of the sole collision box (its bottom face is the sole)."""
SOLE_CONTACT = {
    "friction": [1.0, 0.02, 0.001],
    "solref": [0.01, 2.0],
    "solimp": [0.3, 0.99, 0.0012, 0.5, 2.0],
    "condim": 6,
    "priority": 1,
}
"""The soles' contact parameters: those of the HRP-2L model (models/hrp2l/README.md)."""
SOLE_RGBA = {"left": [0.25, 0.45, 0.85, 1.0], "right": [0.85, 0.35, 0.25, 1.0]}
VISUAL_GROUP, COLLISION_GROUP = 2, 3

# Contact sensor encoding (MuJoCo's mjtConDataField bits and mjtConReduce).
_CONTACT_DATA = 1 | 2 | 4 | 16  # found, force, torque, pos
_CONTACT_FOUND = 1
_REDUCE_NETFORCE = 3


def package_root(description: RobotDescription) -> Path:
    """The data folder of the package that ships a URDF robot.

    Raises:
        ModelError: The package is not installed (the message names the extra).
    """
    source = description.source
    assert source.package is not None
    try:
        dist = importlib.metadata.distribution(source.package)
    except importlib.metadata.PackageNotFoundError:
        raise ModelError(
            f"robot {description.name!r} needs the package {source.package!r}, which is not "
            f"installed; install the robots extra: {ROBOTS_EXTRA}"
        ) from None
    root = Path(str(dist.locate_file(source.package_dir)))
    if not root.is_dir():
        raise ModelError(f"{source.package}: no folder {source.package_dir!r} in the package")
    return root


def locate_compile_error(path: Path, exc: ValueError) -> tuple[str, str]:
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


def load_spec(description: RobotDescription) -> mujoco.MjSpec:
    """The source model as a spec, before walker's additions.

    Raises:
        ModelError: The file is missing or MuJoCo cannot parse it.
    """
    source = description.source
    try:
        if source.mjcf is not None:
            if not source.mjcf.is_file():
                raise ModelError(f"{description.path}: model.mjcf: no such file {source.mjcf}")
            return mujoco.MjSpec.from_file(str(source.mjcf))
        root = package_root(description)
        assert source.urdf is not None
        urdf = root / source.urdf
        if not urdf.is_file():
            raise ModelError(f"{description.path}: model.urdf: no file {source.urdf} in {root}")
        # package:// URIs name the package's folders; MuJoCo reads plain paths. The
        # parser would fuse the base link (fixed to the world) away before the builder
        # gives it its free joint: fusing waits for the compile.
        text = urdf.read_text(encoding="utf-8").replace("package://", f"{root}/")
        # The visual meshes are kept (MuJoCo's URDF default drops them) and the URDF's
        # collision geoms go: the sole boxes are the robot's only contacts.
        mujoco_block = '<mujoco><compiler fusestatic="false" discardvisual="false"/></mujoco>'
        text = re.sub(r"(<robot\b[^>]*>)", r"\1" + mujoco_block, text, count=1)
        spec = mujoco.MjSpec.from_string(text)
        spec.compiler.fusestatic = True
        for geom in list(spec.geoms):
            if geom.contype or geom.conaffinity:  # a URDF <collision>
                spec.delete(geom)
        return spec
    except ValueError as exc:
        if source.mjcf is not None:
            where, message = locate_compile_error(source.mjcf, exc)
        else:
            where, message = str(description.path), " ".join(str(exc).split())
        raise ModelError(f"{where}: MuJoCo could not compile the model: {message}") from exc


def _check_names(description: RobotDescription, spec: mujoco.MjSpec) -> None:
    """Every joint and body the description names exists: else one line listing them."""
    joints = [j.name for j in spec.joints]
    for side in SIDES:
        for name in description.leg_joints[side]:
            if spec.joint(name) is None:
                raise ModelError(
                    f"{description.path}: legs.{side}: no joint {name!r} in the model; "
                    f"its joints: {', '.join(joints)}"
                )
    for name in description.upper_body_home_rad:
        if spec.joint(name) is None:
            raise ModelError(
                f"{description.path}: upper_body.home_deg: no joint {name!r} in the model; "
                f"its joints: {', '.join(joints)}"
            )
    if spec.body(description.pelvis_body) is None:
        bodies = [b.name for b in spec.bodies if b.name]
        raise ModelError(
            f"{description.path}: legs.pelvis: no body {description.pelvis_body!r} in the "
            f"model; its bodies: {', '.join(bodies)}"
        )


def _add_scene(spec: mujoco.MjSpec) -> None:
    """The floor, light and sky of ``models/hrp2l/scene.xml``, unless the source has a floor."""
    if spec.geom(FLOOR_GEOM) is not None:
        return
    spec.add_texture(
        name="skybox",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.3, 0.5, 0.7],
        rgb2=[0.0, 0.0, 0.0],
        width=512,
        height=3072,
    )
    spec.add_texture(
        name="groundplane",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        mark=mujoco.mjtMark.mjMARK_EDGE,
        rgb1=[0.2, 0.3, 0.4],
        rgb2=[0.1, 0.2, 0.3],
        markrgb=[0.8, 0.8, 0.8],
        width=300,
        height=300,
    )
    material = spec.add_material(name="groundplane", texuniform=True, texrepeat=[5, 5])
    material.reflectance = 0.2
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "groundplane"
    spec.worldbody.add_light(
        pos=[0, 0, 3], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )
    spec.worldbody.add_geom(
        name=FLOOR_GEOM,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 0.05],
        material="groundplane",
        friction=[1.0, 0.02, 0.001],
        solref=[0.01, 1.0],
        solimp=[0.95, 0.99, 0.001, 0.5, 2.0],
    )
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.visual.global_.azimuth = 140
    spec.visual.global_.elevation = -20
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720


def _add_robot_elements(description: RobotDescription, spec: mujoco.MjSpec) -> None:
    """Free joint, servos, soles, F/T and contact sensors, IMU and CoM sensors."""
    pelvis = spec.body(description.pelvis_body)
    urdf = description.source.urdf is not None
    if not any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in pelvis.joints):
        pelvis.add_freejoint(name=ROOT_JOINT)
    servo = description.servo
    if urdf:
        # The HRP-2L model's physics options: 1 ms steps, implicit damping, elliptic
        # friction cones with a high impedance ratio (no sliding under the soles).
        spec.option.timestep = 0.001
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 10.0
        for geom in spec.geoms:
            geom.contype, geom.conaffinity, geom.group = 0, 0, VISUAL_GROUP
            geom.density = 0.0
    hinge_names = [j.name for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_HINGE]
    legs = description.joint_names
    order = [*legs, *(n for n in hinge_names if n not in legs)]
    existing = {a.name for a in spec.actuators}
    for name in order:
        joint = spec.joint(name)
        if urdf:
            joint.armature = max(joint.armature, servo.armature_kgm2)
            joint.damping = np.maximum(joint.damping, servo.damping_nms_per_rad)
        if name in existing:
            continue
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(
            kp=servo.kp_nm_per_rad,
            kv=servo.kv_nms_per_rad,
            timeconst=servo.timeconst_s if servo.timeconst_s > 0 else -1,
            inheritrange=True,
        )
        limit = (
            servo.leg_force_limit_nm[legs.index(name) % 6]
            if name in legs
            else servo.upper_force_limit_nm
        )
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-limit, limit]
    sole = description.sole
    for side in SIDES:
        foot = spec.joint(description.leg_joints[side][-1]).parent
        center = np.array(sole.center_in_foot_m)
        if spec.geom(SOLE_GEOM[side]) is None:
            box = [0.5 * sole.length_m, 0.5 * sole.width_m, 0.5 * SOLE_THICKNESS_M]
            pos = (center + [0.0, 0.0, 0.5 * SOLE_THICKNESS_M]).tolist()
            foot.add_geom(
                name=SOLE_GEOM[side],
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=box,
                pos=pos,
                group=COLLISION_GROUP,
                rgba=SOLE_RGBA[side],
                density=0.0,
                **SOLE_CONTACT,
            )
            foot.add_geom(
                name=f"{side}_sole_visual",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=box,
                pos=pos,
                group=VISUAL_GROUP,
                contype=0,
                conaffinity=0,
                rgba=SOLE_RGBA[side],
                density=0.0,
            )
        if spec.site(SOLE_SITE[side]) is None:
            foot.add_site(name=SOLE_SITE[side], pos=center.tolist(), size=[0.01, 0.01, 0.01])
        if spec.site(FT_SITE[side]) is None:
            ankle = spec.joint(description.leg_joints[side][-1]).pos
            ft = sole.ft_in_foot_m if sole.ft_in_foot_m is not None else tuple(ankle)
            foot.add_site(name=FT_SITE[side], pos=list(ft), size=[0.015, 0.015, 0.015])
    if spec.site(IMU_SITE) is None:
        pelvis.add_site(name=IMU_SITE, pos=[0, 0, 0], size=[0.01, 0.01, 0.01])
    sensors = {s.name for s in spec.sensors}
    site, geom, body = mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_BODY
    wanted: list[tuple[str, mujoco.mjtSensor, mujoco.mjtObj, str]] = []
    for side in SIDES:
        wanted.append((FORCE_SENSOR[side], mujoco.mjtSensor.mjSENS_FORCE, site, FT_SITE[side]))
        wanted.append((TORQUE_SENSOR[side], mujoco.mjtSensor.mjSENS_TORQUE, site, FT_SITE[side]))
    for side in SIDES:
        wanted.append(
            (CONTACT_SENSOR[side], mujoco.mjtSensor.mjSENS_CONTACT, geom, SOLE_GEOM[side])
        )
    wanted += [
        (GYRO_SENSOR, mujoco.mjtSensor.mjSENS_GYRO, site, IMU_SITE),
        (ACCEL_SENSOR, mujoco.mjtSensor.mjSENS_ACCELEROMETER, site, IMU_SITE),
        (QUAT_SENSOR, mujoco.mjtSensor.mjSENS_FRAMEQUAT, site, IMU_SITE),
        (COM_SENSOR, mujoco.mjtSensor.mjSENS_SUBTREECOM, body, description.pelvis_body),
        (COM_VEL_SENSOR, mujoco.mjtSensor.mjSENS_SUBTREELINVEL, body, description.pelvis_body),
    ]
    for name, kind, objtype, objname in wanted:
        if name in sensors:
            continue
        sensor = spec.add_sensor(name=name, type=kind, objtype=objtype, objname=objname)
        if kind == mujoco.mjtSensor.mjSENS_CONTACT:
            sensor.intprm = [_CONTACT_DATA, _REDUCE_NETFORCE, 1]
    if FEET_CONTACT_SENSOR not in sensors:
        sensor = spec.add_sensor(
            name=FEET_CONTACT_SENSOR,
            type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=geom,
            objname=SOLE_GEOM["left"],
            reftype=geom,
            refname=SOLE_GEOM["right"],
        )
        sensor.intprm = [_CONTACT_FOUND, 0, 1]


def _home_keyframe(description: RobotDescription, model: mujoco.MjModel) -> np.ndarray:
    """The home configuration: soles flat under the hips, CoM at the home height.

    The legs come from the numeric leg IK (:class:`walker.robots.leg_ik.NumericLegIk`);
    the pelvis is moved until the CoM is at ``home_com_height_m`` above the middle of
    the soles (a fixed-point iteration: the CoM moves with the pelvis nearly 1:1).
    """
    data = mujoco.MjData(model)
    free = next(
        j
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
        and model.body(int(model.jnt_bodyid[j])).name == description.pelvis_body
    )
    adr = int(model.jnt_qposadr[free])
    qpos = model.qpos0.copy()
    qpos[adr : adr + 7] = [0, 0, 0, 1, 0, 0, 0]
    for name, angle in description.upper_body_home_rad.items():
        qpos[model.jnt_qposadr[model.joint(name).id]] = angle
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    chains = {
        side: leg_chain(
            model, description.pelvis_body, description.leg_joints[side], SOLE_SITE[side]
        )
        for side in SIDES
    }
    # Soles flat on the floor at x = 0 (where the planner's stance starts), as far apart
    # as in the zero pose.
    sole_xy = {
        side: np.array([0.0, data.site_xpos[model.site(SOLE_SITE[side]).id][1]]) for side in SIDES
    }
    ik = {side: NumericLegIk(chains[side]) for side in SIDES}
    pelvis = np.array(
        [0.0, 0.0, -min(data.site_xpos[model.site(SOLE_SITE[s]).id][2] for s in SIDES)]
    )
    pelvis[2] -= 0.05  # start with the knees bent
    target = description.home_com_height_m
    assert target is not None
    pelvis_body = model.body(description.pelvis_body).id
    for _ in range(30):
        for side in SIDES:
            sole = np.array([[sole_xy[side][0], sole_xy[side][1], 0.0]])
            q = ik[side].solve(pelvis[None], np.eye(3)[None], sole, np.eye(3)[None])
            for k, name in enumerate(description.leg_joints[side]):
                qpos[model.jnt_qposadr[model.joint(name).id]] = q[0, k]
        qpos[adr : adr + 3] = pelvis
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        com = data.subtree_com[pelvis_body]
        step = np.array([-com[0], 0.0, target - com[2]])  # the CoM over x = 0
        pelvis += step
        if np.max(np.abs(step)) < 1e-9:
            break
    return qpos


_CACHE: dict[str, mujoco.MjModel] = {}
_TERRAIN_CACHE: dict[tuple[str, Terrain], mujoco.MjModel] = {}


def _cache_key(description: RobotDescription) -> str:
    """The description and its source files' states: an edited one builds anew."""
    stamps = []
    source = description.source
    if source.mjcf is not None and source.mjcf.is_file():
        files = [source.mjcf]
        try:
            root = ET.parse(source.mjcf).getroot()
            files += [source.mjcf.parent / e.get("file", "") for e in root.iter("include")]
        except (ET.ParseError, OSError):
            pass
        stamps = [(str(f), f.stat().st_mtime_ns, f.stat().st_size) for f in files if f.is_file()]
    return repr((description, stamps))


def _built(description: RobotDescription) -> mujoco.MjModel:
    key = _cache_key(description)
    if key not in _CACHE:
        _CACHE[key] = _compile(description)
    return _CACHE[key]


def model_file(description: RobotDescription) -> str:
    """The MJCF or URDF file a description's model comes from, for messages."""
    source = description.source
    if source.mjcf is not None:
        return str(source.mjcf)
    return f"{source.package}:{source.urdf}"


def check_compiled(description: RobotDescription, model: mujoco.MjModel) -> None:
    """What the loop needs of the compiled model and MuJoCo does not check: a positive
    time step, finite masses, and each leg's six joints a chain from the pelvis down, on
    its own side.

    Raises:
        ModelError: A problem of the model file, naming it.
        DescriptionError: ``[legs]`` lists joints that are not such a chain.
    """
    source = model_file(description)
    step = float(model.opt.timestep)
    if not math.isfinite(step) or step <= 0:
        raise ModelError(f"{source}: option timestep must be positive, got {step:g}")
    bad = [
        model.body(b).name for b in range(1, model.nbody) if not math.isfinite(model.body_mass[b])
    ]
    if bad:
        raise ModelError(f"{source}: body {bad[0]!r} has a mass that is not finite")
    where = str(description.path)
    pelvis = model.body(description.pelvis_body).id
    side_y = {}
    for side in SIDES:
        parent = pelvis
        for name in description.leg_joints[side]:
            body = int(model.jnt_bodyid[model.joint(name).id])
            ancestor = int(model.body_parentid[body])
            while ancestor not in (parent, 0):
                ancestor = int(model.body_parentid[ancestor])
            if ancestor != parent or body == parent:
                raise DescriptionError(
                    where, f"legs.{side}",
                    f"joint {name!r} is not below {model.body(parent).name!r}: list the six "
                    "joints hip to ankle, each on a body below the one before",
                )  # fmt: skip
            parent = body
        side_y[side] = _rest_y(model, pelvis, parent)
    if not side_y["left"] > side_y["right"]:
        raise DescriptionError(
            where, "legs",
            "the left leg's joints are on the right of the pelvis (y < the right's): "
            "legs.left and legs.right are swapped",
        )  # fmt: skip


def _rest_y(model: mujoco.MjModel, pelvis: int, body: int) -> float:
    """``body``'s lateral offset from the pelvis at the model's zero pose, m."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    R = data.xmat[pelvis].reshape(3, 3)
    return float((R.T @ (data.xpos[body] - data.xpos[pelvis]))[1])


def _compile(description: RobotDescription, terrain: Terrain | None = None) -> mujoco.MjModel:
    spec = load_spec(description)
    _check_names(description, spec)
    _add_robot_elements(description, spec)
    _add_scene(spec)
    if terrain is not None:
        add_terrain(spec, terrain, SOLE_CONTACT, FLOOR_GEOM)
    try:
        model = spec.compile()
    except ValueError as exc:
        message = " ".join(str(exc).split())
        raise ModelError(
            f"{model_file(description)} (the model of {description.path}): MuJoCo could not "
            f"compile it: {message}"
        ) from exc
    check_compiled(description, model)
    if spec.key(HOME_KEY) is None:
        if description.home_com_height_m is None:
            raise ModelError(
                f"{description.path}: the model has no 'home' keyframe; give "
                "walk.home_com_height_m and the builder solves one"
            )
        qpos = _home_keyframe(description, model)
        ctrl = np.zeros(model.nu)
        for i in range(model.nu):
            ctrl[i] = qpos[model.jnt_qposadr[model.actuator_trnid[i, 0]]]
        act = ctrl.tolist() if model.na == model.nu else []  # the command filters' state
        spec.add_key(name=HOME_KEY, qpos=qpos.tolist(), ctrl=ctrl.tolist(), act=act)
        model = spec.compile()
    return model


def _weld_upper_body(description: RobotDescription, spec: mujoco.MjSpec) -> None:
    """Fix every joint outside the legs at its home angle (and drop its servo).

    A hinge of axis a through anchor o (in its body's frame) turned by its home angle
    moves the body to :math:`(p + R(o - R_a o),\\ q \\otimes q_a)`; the joint goes.
    """
    legs = set(description.joint_names)
    for joint in list(spec.joints):
        if joint.type != mujoco.mjtJoint.mjJNT_HINGE or joint.name in legs:
            continue
        angle = description.upper_body_home_rad.get(joint.name, 0.0)
        body = joint.parent
        axis = np.asarray(joint.axis, dtype=float)
        axis /= np.linalg.norm(axis)
        quat_joint = np.zeros(4)
        mujoco.mju_axisAngle2Quat(quat_joint, axis, angle)
        R_joint = np.zeros(9)
        mujoco.mju_quat2Mat(R_joint, quat_joint)
        anchor = np.asarray(joint.pos, dtype=float)
        R_body = np.zeros(9)
        mujoco.mju_quat2Mat(R_body, np.asarray(body.quat, dtype=float))
        body.pos = np.asarray(body.pos) + R_body.reshape(3, 3) @ (
            anchor - R_joint.reshape(3, 3) @ anchor
        )
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, np.asarray(body.quat, dtype=float), quat_joint)
        body.quat = quat
        for act in list(spec.actuators):
            if act.target == joint.name:
                spec.delete(act)
        spec.delete(joint)


_LEGS_CACHE: dict[str, mujoco.MjModel] = {}


def build_legs_model(description: RobotDescription) -> mujoco.MjModel:
    """The model with the upper body welded at its home angles: the free joint and the
    twelve leg joints only (the same masses and inertias; a held upper body does not
    move), with walker's sites and sensors and the full model's ``home`` keyframe. The
    horizon's inverse dynamics, the loop's IK and its torque feedforward run on it. A
    fresh copy each call.
    """
    key = _cache_key(description)
    if key not in _LEGS_CACHE:
        full = _built(description)
        spec = load_spec(description)
        _check_names(description, spec)
        _add_robot_elements(description, spec)
        _add_scene(spec)
        _weld_upper_body(description, spec)
        for key_ in list(spec.keys):
            spec.delete(key_)
        try:
            legs = spec.compile()
            home = full.key(HOME_KEY)
            qpos = legs.qpos0.copy()
            for j in range(legs.njnt):
                joint = full.joint(legs.joint(j).name)
                width = 7 if legs.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE else 1
                start, source = int(legs.jnt_qposadr[j]), int(full.jnt_qposadr[joint.id])
                qpos[start : start + width] = home.qpos[source : source + width]
            ctrl = [qpos[legs.jnt_qposadr[legs.actuator_trnid[i, 0]]] for i in range(legs.nu)]
            act = ctrl if legs.na == legs.nu else []
            spec.add_key(name=HOME_KEY, qpos=qpos.tolist(), ctrl=ctrl, act=act)
            _LEGS_CACHE[key] = spec.compile()
        except ValueError as exc:
            message = " ".join(str(exc).split())
            raise ModelError(f"{description.path}: the legs-only model: {message}") from exc
    return copy.deepcopy(_LEGS_CACHE[key])


def build_model(description: RobotDescription, terrain: Terrain | None = None) -> mujoco.MjModel:
    """The compiled model of a description (built once a process; a fresh copy each call).

    Args:
        description: The robot.
        terrain: Ground features to lay on the floor (:mod:`walker.robots.terrain_build`);
            ``None`` or a flat terrain: the robot's own model, unchanged.

    Raises:
        ModelError: The source is missing or does not compile, the package is not
            installed, or a named joint or body is not in the model.
    """
    if terrain is None or terrain.flat:
        return copy.deepcopy(_built(description))
    key = (_cache_key(description), terrain)
    if key not in _TERRAIN_CACHE:
        _TERRAIN_CACHE[key] = _compile(description, terrain)
    return copy.deepcopy(_TERRAIN_CACHE[key])
