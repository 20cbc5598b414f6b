"""What the drive's viewer writes over the scene: the status and the help, as text.

Pure functions of the session and the pacing figures, so the tests read the same
text the viewer shows. The viewer puts :func:`status_text` in the top-left corner
and :func:`help_text` in the bottom-left (``handle.set_texts``: a left column of
names and a right column of values).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from walker.frontends.drive.bindings import help_rows
from walker.frontends.drive.session import DriveSession


@dataclass(frozen=True)
class Pacing:
    """How the loop keeps up with the wall clock.

    Attributes:
        real_time_factor: Simulated over wall-clock time in the last second (1.0 on
            pace; less when the loop falls behind).
        loop_factor: How much faster than real time the loop alone runs (the control
            period over its compute time per period).
        behind: The loop fell behind the wall clock in the last second.
    """

    real_time_factor: float = math.nan
    loop_factor: float = math.nan
    behind: bool = False


def _mm(value: float | None) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{1e3 * value:.1f} mm"


def status_text(session: DriveSession, pacing: Pacing) -> tuple[str, str]:
    """The status: take, command, ZMP error, support phase and the real-time factor.

    Returns:
        The left (names) and right (values) columns, one line each.
    """
    controls = session.controls
    planner = session.sim.planner
    limit = planner.max_steps
    if not controls.started:
        walk = "standing (Enter walks)"
    elif not controls.walking:
        walk = "stop: closing the feet, standing"
    elif limit is not None and planner.steps_taken >= limit:
        walk = f"standing: the scenario's max_steps ({limit}) are taken"
    else:
        walk = "walking" if limit is None else f"walking (step {planner.steps_taken} of {limit})"
    command = (
        f"sx {controls.sx_m:+.2f} m  sy {controls.sy_m:.2f} m  "
        f"stheta {controls.stheta_deg:+.0f} deg"
    )
    record = session.last_record
    t_s = session.sim.time_s
    zmp_error = support = "n/a"
    if record is not None:
        support = record.support.label
        measured = record.zmp_measured_xy
        if measured is not None:
            zmp_error = _mm(math.dist(measured[:2], record.zmp_planned_xy[:2]))
    if session.paused:
        rtf = "paused (Space resumes)"
    elif session.ended is not None:
        rtf = "stopped"
    else:
        rtf = f"{pacing.real_time_factor:.2f}  (loop alone {pacing.loop_factor:.1f}x)"
        if pacing.behind:
            rtf += "  BEHIND REAL TIME"
    rows = [
        ("take", f"{session.take}   t = {t_s:.2f} s"),
        ("state", walk),
        ("command", command),
        ("ZMP error", zmp_error),
        ("support", support),
        ("real time", rtf),
    ]
    end = session.ended
    if end is not None:
        rows.append((end.reason.value.upper(), f"{end.detail}; Home resets"))
    return "\n".join(r[0] for r in rows), "\n".join(r[1] for r in rows)


def help_text(gamepad: bool) -> tuple[str, str]:
    """The controls, as the left (control) and right (what it does) columns."""
    rows = help_rows(gamepad)
    return "\n".join(r[0] for r in rows), "\n".join(r[1] for r in rows)
