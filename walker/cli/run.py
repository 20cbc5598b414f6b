"""``walker run SCENARIO``: simulate a scenario in closed loop and check its expectations."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from walker.cli.mujoco_import import default_gl_for_video, import_mujoco
from walker.cli.output import expectation_rows, format_value, print_json, table
from walker.errors import EXIT_BY_END_REASON, EXIT_FAILED, EXIT_OK


def cmd_run(args: argparse.Namespace) -> int:
    if args.video is not None:
        default_gl_for_video()
    import_mujoco()
    from walker.frontends.outputs import check_output_path
    from walker.frontends.run import run_scenario
    from walker.frontends.video import VIDEO_FPS
    from walker.retarget import load_scenario_on
    from walker.scenario import with_components

    robot, scenario = load_scenario_on(args.scenario, args.robot, args.model)
    scenario = with_components(scenario, stabilizer=args.stabilizer, generator=args.generator)
    if args.video is not None:
        check_output_path(Path(args.video), "video")  # before the note: a bad path is one line
        frames = int(scenario.duration_s * VIDEO_FPS)
        print(f"walker: rendering {frames} frames to {args.video} (on a CPU about 0.3 s a "
              "frame)", file=sys.stderr)  # fmt: skip
    result = run_scenario(
        scenario,
        robot=robot,
        log_path=args.log,
        stabilizer=False if args.no_stabilizer else None,
        progress=sys.stderr.isatty(),
        video_path=args.video,
    )
    out = result.as_dict()
    if args.video is not None:
        out["video"] = str(args.video)
    if args.json:
        print_json(out)
    else:
        print(_run_summary(out))
    if result.end_reason in EXIT_BY_END_REASON:
        return EXIT_BY_END_REASON[result.end_reason]
    return EXIT_OK if result.passed else EXIT_FAILED


def _run_summary(result: dict[str, Any]) -> str:
    verdict = "PASSED" if result["passed"] else "FAILED"
    head = (
        f"{result['scenario']}: {verdict} (end: {result['end_reason']}, "
        f"{format_value(result['sim_time_s'])} s simulated in "
        f"{format_value(result['wall_time_s'])} s, "
        f"{result['robot']}, stabilizer {result['stabilizer_kind']})"
    )
    rows = expectation_rows(result["expectations"])
    rows.append(("fell", format_value(result["fell"]), "", "FAIL" if result["fell"] else ""))
    for name in (
        "zmp_error_rms_mm", "zmp_error_max_mm", "zmp_margin_min_mm", "ft_zmp_rms_mm",
        "distance_m", "distance_planned_m", "distance_error_ratio", "steps",
        "max_step_offset_m", "ik_error_max_mm", "regeneration_ms_median",
        "touchdowns_early", "touchdowns_late",
    ):  # fmt: skip
        rows.append((name, format_value(result[name]), "", ""))
    lines = [head, table(rows)]
    if result["warnings"]:
        warnings = ", ".join(f"{k} x{v}" for k, v in result["warnings"].items())
        lines.append(f"MuJoCo warnings: {warnings}")
    lines.append(f"log: {result['log']}")
    if "video" in result:
        lines.append(f"video: {result['video']}")
    return "\n".join(lines)
