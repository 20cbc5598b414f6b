"""Draw the pictures of the README and the docs: ``make figures`` (MUJOCO_GL=egl).

* ``robots.png``: the three shipped robots at their home keyframes, each labelled with
  its name, its leg and total joints and its mass, read off the built model;
* ``report_pass.png`` and ``report_fail.png``: ``walker report --plot`` of the
  ``push_swing_side`` scenario, closed loop (the push recovery moves the landing; it
  stands) and open loop (it falls).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from walker.cli.main import main as walker  # noqa: E402
from walker.model import RobotModel  # noqa: E402

HERE = Path(__file__).resolve().parent
TITLES = {"hrp2l": "HRP-2L-like biped", "talos": "PAL Robotics Talos", "g1": "Unitree G1"}


def render(name: str, size: tuple[int, int] = (480, 400)) -> np.ndarray:
    """One robot at its home keyframe, seen from the front left."""
    robot = RobotModel(robot=name)
    model = robot.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = data.subtree_com[robot.pelvis_body] * [1, 1, 0.85]
    height = float(data.subtree_com[robot.pelvis_body][2])
    camera.distance, camera.azimuth, camera.elevation = 3.4 * height, 150.0, -12.0
    with mujoco.Renderer(model, size[0], size[1]) as renderer:
        renderer.update_scene(data, camera)
        return renderer.render()


def robots_picture(path: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(12, 5.2))
    for ax, name in zip(axes, TITLES, strict=True):
        robot = RobotModel(robot=name)
        hinges = sum(robot.model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
        ax.imshow(render(name))
        ax.set_axis_off()
        ax.set_title(
            f"{TITLES[name]}  (--robot {name})\n{len(robot.joint_names)} leg joints of "
            f"{hinges}, {robot.total_mass_kg:.1f} kg",
            fontsize=11,
        )
    fig.tight_layout()
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)


def report_pictures(pass_path: Path, fail_path: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for options, path in (([], pass_path), (["--no-stabilizer"], fail_path)):
            log = str(Path(tmp) / "run.mcap")
            walker(["run", "push_swing_side", *options, "--log", log])
            walker(["report", log, "--plot", str(path)])


def main() -> int:
    robots_picture(HERE / "robots.png")
    report_pictures(HERE / "report_pass.png", HERE / "report_fail.png")
    print(f"wrote robots.png, report_pass.png, report_fail.png in {HERE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
