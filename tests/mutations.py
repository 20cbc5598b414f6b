"""``python -m tests.mutations [NAME ...]`` (``make mutate``): do the tests catch real bugs?

Each :class:`Mutation` is one single-line slip a person could make in the controller
(a sign, a unit, a gain, a switch). For each, the tree is copied to a temporary folder
(never mutated in place), the one line is changed there, and a focused test selection
(:data:`SELECTION`: the unit tests and a few short simulations, well under a minute) runs
on the copy. A failing selection *kills* the mutant; a passing one lets it *survive*,
which names a regression the suite would miss. The kill ratio is printed at the end.

Not part of CI: it takes a few minutes. Add a mutation when a bug slipped past the tests;
the fragment must occur exactly once in its file.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT_S = 180.0
MUTATION_LIST_TEST = "tests/unit/test_mutation_list.py"

SELECTION = (
    "tests/unit",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[forward-on]",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[forward-off]",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[push_lateral-on]",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[push_forward-on]",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[turn-on]",
    "tests/sim/test_scenarios.py::test_closed_loop_beats_open_loop_by_a_margin[forward]",
    "tests/sim/test_scenarios.py::test_a_tip_over_is_caught_by_the_tilt_check",
    "tests/sim/test_scenarios.py::test_push_recovery_moves_the_landing_towards_the_push",
    "tests/sim/test_scenarios.py::test_the_stabilizer_survives_a_push_the_open_loop_does_not",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[stop_and_go-on]",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[low_walk-on]",
    "tests/sim/test_foot_contact.py",
    "tests/sim/test_loop_ik.py",
    "tests/sim/test_step_timing.py",
    "tests/sim/test_leg_stretch.py",
    "tests/sim/test_campaign.py::test_the_worst_seeds_found_walk_their_whole_run[72]",
    "tests/sim/test_baselines.py::test_run_stays_within_its_baseline[push_swing_side-on]",
    "tests/sim/test_terrain_walks.py::test_stairs_commanded_off_the_treads_are_walked_on_fitted_landings",
    "tests/sim/test_terrain_walks.py::test_stairs_of_014_m_need_the_correction_on_the_lifted_horizon",
    "tests/sim/test_terrain_walks.py::test_known_stairs_are_climbed_and_descended_tread_by_tread",
    "tests/sim/test_terrain_walks.py::test_a_hidden_40_mm_step_up_needs_the_pelvis_lift_to_lag",
    "tests/sim/test_terrain_walks.py::test_vertical_ends_walk_a_hidden_40_mm_platform_up_and_down",
    "tests/sim/test_terrain_walks.py::test_the_other_foot_is_sent_onto_the_ground_the_first_found",
    "tests/sim/test_terrain_walks.py::test_a_jolt_on_rough_ground_is_not_taken_for_a_touchdown",
    "tests/sim/test_terrain_walks.py::test_the_stance_refines_the_height_of_a_hidden_step",
    "tests/sim/test_push_sweep.py::test_a_push_raises_the_dcm_gain",
    "tests/sim/test_early_contact_hold.py",
    "tests/sim/test_late_touchdown_wait.py",
)


@dataclass(frozen=True)
class Mutation:
    """One single-line mutation: in ``path``, ``original`` becomes ``replacement``."""

    name: str
    path: str
    original: str
    replacement: str
    description: str


STAB = "walker/control/stabilizer.py"
SIM = "walker/control/simulation.py"
MUTATIONS = (
    Mutation(
        "dcm_feedback_sign", STAB,
        "p_cmd = zmp_planned + k * dcm_error",
        "p_cmd = zmp_planned - k * dcm_error",
        "DCM feedback pushes the ZMP command away from the DCM error",
    ),
    Mutation(
        "dcm_error_velocity_units", STAB,
        "(float(vel_meas[0]) - float(vel_ref[0])) / w,",
        "(float(vel_meas[0]) - float(vel_ref[0])) * w,",
        "DCM error (x) multiplies the velocity error by omega instead of dividing",
    ),
    Mutation(
        "ankle_damping_sign", STAB,
        "r0 = r0 + (fz * err_x) / D",
        "r0 = r0 - (fz * err_x) / D",
        "ankle damping drives the pitch offset the wrong way",
    ),
    Mutation(
        "ankle_roll_sign", STAB,
        "r1 = r1 + (-fz * err_y) / D",
        "r1 = r1 + (fz * err_y) / D",
        "ankle damping: roll only has the wrong sign",
    ),
    Mutation(
        "force_difference_sign", STAB,
        "dz_rate += (measured - desired) / g.force_damping_ns_m",
        "dz_rate -= (measured - desired) / g.force_damping_ns_m",
        "foot force difference raises the foot that carries less than planned",
    ),
    Mutation(
        "step_offset_sign", STAB,
        "return dcm_error / norm * min(excess, g.max_step_offset_m)",
        "return -dcm_error / norm * min(excess, g.max_step_offset_m)",
        "capture-point step adjustment steps against the DCM error",
    ),
    Mutation(
        "fall_tilt_units", SIM,
        "fall_tilt_rad: float = math.radians(40.0)",
        "fall_tilt_rad: float = 40.0",
        "fall tilt threshold in degrees where radians are meant (never trips)",
    ),
    Mutation(
        "reference_lead", SIM,
        "reference_lead_samples: int = 4",
        "reference_lead_samples: int = 1",
        "servo references lead the pattern by 1 sample instead of 4",
    ),
    Mutation(
        "multibody_correction_off", SIM,
        "corrector=self.multibody.correct_fast,",
        "corrector=None,",
        "the planner no longer corrects the pattern with the multi-body ZMP",
    ),
    Mutation(
        "swing_sole_sign", "walker/control/targets.py",
        "float(target[2]) - pz,",
        "pz - float(target[2]),",
        "swing-sole correction integrates the measured-minus-target height error",
    ),
    Mutation(
        "zmp_combination_unweighted", "walker/control/measurement.py",
        "            sx += w_k * float(p_k[0])",
        "            sx += w * float(p_k[0])",
        "total ZMP (x) weighs the second foot's CoP by the first foot's force",
    ),
    Mutation(
        "ft_zmp_torque_sign", "walker/control/measurement.py",
        "px = ax + (-torque_y - fx * d) / fz",
        "px = ax + (torque_y - fx * d) / fz",
        "F/T ZMP x takes the ankle pitch torque with the wrong sign",
    ),
    Mutation(
        "in_step_offset_sign", "walker/control/step_adjustment.py",
        "clipped = offset_footstep(inputs.support_foot, step.step, offset, inputs.limits)",
        "clipped = offset_footstep(inputs.support_foot, step.step, -offset, inputs.limits)",
        "push recovery moves the swing foot's landing against the DCM error",
    ),
    Mutation(
        "in_step_adjustment_off", SIM,
        "self.push_recovery.update(",
        "(lambda inputs: None)(",
        "push recovery inside the step never runs",
    ),
    Mutation(
        "restart_after_stop_step", "walker/planning/online.py",
        "landed = self.landed if steps and not self.stopped else None",
        "landed = self.landed if steps else None",
        "setting off right after a stop step gets one step's double support",
    ),
    Mutation(
        "height_transition_off", "walker/control/targets.py",
        "if change_m == 0.0 or t_s >= duration_s:",
        "if True:",
        "a new CoM height is a step in the pelvis target at the start",
    ),
    Mutation(
        "cart_table_row", "walker/planning/cart_table.py",
        "return a, 1.0 - 2.0 * a",
        "return a, 1.0 - a",
        "cart-table matrix diagonal loses one of its two -a terms",
    ),
    Mutation(
        "swing_bulge_inward", "walker/planning/swing.py",
        'outward = 1.0 if start.side == "left" else -1.0',
        'outward = -1.0 if start.side == "left" else 1.0',
        "the swing bulges towards the support sole instead of away from it",
    ),
    Mutation(
        "swing_bulge_never_grows", "walker/planning/swing.py",
        "amplitude, peak = 1.5 * (clearance - gap) + 1e-5, float(u_grid[1 + at])",
        "amplitude, peak = 0.0, float(u_grid[1 + at])",
        "the swing keeps the blend that cuts a turn's corner",
    ),
    Mutation(
        "feet_touching_never", SIM,
        "feet_touching=bool(d.sensordata[self._feet_contact_adr] > 0.0),",
        "feet_touching=False,",
        "a touch of the soles is never recorded, counted or logged",
    ),
    Mutation(
        "ik_no_retry", "walker/control/ik.py",
        "while error > self.retry_error_m and extra < self.max_extra_iterations:",
        "while False:",
        "the IK never iterates again, however far off one iteration leaves it",
    ),
    Mutation(
        "timing_ignores_the_reference_dcm", "walker/control/step_adjustment.py",
        "if t_land_s < step.t_touchdown_s - 0.5 * self.dt_s:",
        "if False:",
        "an earlier landing is aimed as if the reference DCM had gone as far as at the "
        "planned touchdown",
    ),
    Mutation(
        "timing_never_lands_early", SIM,
        "landing_early = early is not None and t >= early[0] - 0.25 * self.walk.dt_s",
        "landing_early = False",
        "a retimed step is never landed early: the plan waits for the old touchdown",
    ),
    Mutation(
        "swing_arrives_at_touchdown", "walker/control/step_adjustment.py",
        "ARRIVAL_FRACTION = 0.7",
        "ARRIVAL_FRACTION = 1.0",
        "the moved swing reaches its landing only at touchdown, so a foot the tilt lowers "
        "early lands short",
    ),
    Mutation(
        "terrain_fit_ignored", "walker/planning/online.py",
        "clipped = fit_footstep(self.terrain, support, clipped, self.limits)",
        "clipped = clipped",
        "the planner lands every step where the command puts it, across a riser or not",
    ),
    Mutation(
        "pelvis_lift_at_once", "walker/control/ground_adaptation.py",
        "PELVIS_LIFT_TAU_S = 0.2",
        "PELVIS_LIFT_TAU_S = 0.0",
        "the ground adaptation lifts the pelvis at once, not by its lag",
    ),
    Mutation(
        "touchdown_unconfirmed", "walker/control/touchdown.py",
        "TOUCHDOWN_CONFIRM_PERIODS = 5",
        "TOUCHDOWN_CONFIRM_PERIODS = 1",
        "a touchdown is the first period over the F/T threshold, a jolt included",
    ),
    Mutation(
        "dcm_gain_not_raised_by_a_push", "walker/components/settings.py",
        "    dcm_gain_pushed: float = 2.0",
        "    dcm_gain_pushed: float = 1.2",
        "the DCM gain stays at its tracking value under a push",
    ),
    Mutation(
        "ground_unrefined", "walker/control/ground_adaptation.py",
        "        refine: bool = True,",
        "        refine: bool = False,",
        "a hidden ground keeps the height its touchdown read, a millimetre low",
    ),
    Mutation(
        "swing_lands_on_its_own_ground", "walker/control/ground_adaptation.py",
        "        landing_on_support_ground: bool = True,",
        "        landing_on_support_ground: bool = False,",
        "a swing is sent onto the ground it lifts off from, not the support foot's",
    ),
    Mutation(
        "search_while_confirming", "walker/control/ground_adaptation.py",
        "                searching = not self.detector.confirming(side)",
        "                searching = True",
        "a late sole keeps searching down while its load is being confirmed",
    ),
    Mutation(
        "contact_hold_never_holds", "walker/control/contact_hold.py",
        "            return max(z_target_m, hold.z_m)",
        "            return z_target_m",
        "a moved swing that touched down early goes on descending into the floor",
    ),
    Mutation(
        "contact_hold_across_the_heading", "walker/control/contact_hold.py",
        "    return abs(c * ex + s * ey) > abs(-s * ex + c * ey)",
        "    return abs(c * ex + s * ey) < abs(-s * ex + c * ey)",
        "the contact hold holds sideways pushes and leaves sagittal ones",
    ),
    Mutation(
        "late_touchdown_never_waits", "walker/planning/online.py",
        "        lead_in = lead_in_s if new_steps else None",
        "        lead_in = None",
        "the weight moves onto a foot still in the air at its touchdown",
    ),
    Mutation(
        "late_touchdown_waits_towards_the_fall", SIM,
        "    return height if away > away_m else None",
        "    return height if -away > away_m else None",
        "the weight waits for a late foot the body falls towards, not one it moves away from",
    ),
    Mutation(
        "vertical_ends_travel_the_whole_swing", "walker/planning/swing.py",
        "        h = quintic_blend(ends.travel_phase(s))",
        "        h = quintic_blend(s)",
        "with vertical ends the sole still travels while it rises and lands",
    ),
    Mutation(
        "swing_orientation_as_stiff_as_support", "walker/control/ik.py",
        "SWING_ORIENTATION_COST = 0.1",
        "SWING_ORIENTATION_COST = 1.0",
        "the IK weighs the swing sole's orientation as the pelvis and the support",
    ),
    Mutation(
        "terrain_correction_on_the_flat_plan", SIM,
        "            self.multibody.terrain = self.known_terrain",
        "            self.multibody.terrain = None",
        "the multi-body correction on known terrain works on the flat plan, not the lifted one",
    ),
    Mutation(
        "stretch_drop_ignored_by_the_loop", "walker/control/targets.py",
        "pelvis[2] -= pattern.pelvis_drop_m[k]",
        "pelvis[2] -= 0.0",
        "the horizon lowers the pelvis for a stretched leg but the loop's IK never does",
    ),
    Mutation(
        "stretch_ratio_of_the_straight_leg", "walker/control/leg_stretch.py",
        "    stretch_ratio: float = 0.98",
        "    stretch_ratio: float = 1.0",
        "the pelvis comes down only once the leg is already straight",
    ),
)  # fmt: skip


def _ignore(folder: str, names: list[str]) -> set[str]:
    """Leave out the run outputs, caches and VCS data (``logs/`` keeps its docs and the
    Foxglove layout, which the tests read)."""
    top = {".git", ".venv", "build"} if Path(folder) == ROOT else set()
    outputs = {"sweeps"} if Path(folder) == ROOT / "logs" else set()
    return {
        n
        for n in names
        if n in top or n in outputs or n == "__pycache__" or n.endswith((".mcap", ".mp4", ".png"))
    }


def _copy_tree(dest: Path) -> None:
    shutil.copytree(ROOT, dest, ignore=_ignore, dirs_exist_ok=True)


def _apply(tree: Path, mutation: Mutation) -> None:
    path = tree / mutation.path
    text = path.read_text()
    count = text.count(mutation.original)
    if count != 1:
        raise SystemExit(f"{mutation.name}: fragment found {count} times in {mutation.path}")
    path.write_text(text.replace(mutation.original, mutation.replacement))


def _run_selection(tree: Path, selection: tuple[str, ...]) -> tuple[bool, float, str]:
    """Run a test selection on a tree; (passed, wall seconds, the first failure)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    check = subprocess.run(
        [sys.executable, "-c", "import walker; print(walker.__file__)"],
        cwd=tree, env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    if not check.stdout.strip().startswith(str(tree)):
        raise SystemExit(f"walker imports from {check.stdout.strip()}, not from {tree}")
    # The mutation list's own check reads the tree: in a mutated one the mutation's
    # fragment is gone, so that test would kill every mutant. It runs in the suite.
    cmd = [
        sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
        f"--ignore={MUTATION_LIST_TEST}", *selection,
    ]  # fmt: skip
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            cmd, cwd=tree, env=env, capture_output=True, text=True, timeout=TIMEOUT_S
        )
    except subprocess.TimeoutExpired:
        return False, time.perf_counter() - start, f"timeout after {TIMEOUT_S:.0f} s"
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip()]
    failed = [ln for ln in lines if ln.startswith("FAILED") or ln.startswith("ERROR")]
    summary = (failed[0] if failed else "") + " | " + (lines[-1] if lines else proc.stderr[-200:])
    return proc.returncode == 0, time.perf_counter() - start, summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.mutations")
    parser.add_argument("names", nargs="*", help="mutations to run (default: all)")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--no-control", action="store_true", help="skip the unmutated run")
    parser.add_argument(
        "--sim-only", action="store_true",
        help="leave out tests/unit: which mutants do the simulations alone catch?",
    )  # fmt: skip
    args = parser.parse_args(argv)
    selection = tuple(t for t in SELECTION if not (args.sim_only and t == "tests/unit"))
    chosen = [m for m in MUTATIONS if not args.names or m.name in args.names]
    if args.list or not chosen:
        for m in MUTATIONS:
            print(f"{m.name:28s} {m.path}: {m.description}")
        return 0
    with tempfile.TemporaryDirectory(prefix="walker-mutate-") as tmp:
        pristine = Path(tmp) / "pristine"
        _copy_tree(pristine)
        if not args.no_control:
            ok, wall, summary = _run_selection(pristine, selection)
            print(f"{'(unmutated)':28s} {'passes' if ok else 'FAILS'} {wall:5.1f} s {summary}")
            if not ok:
                print("the selection fails without a mutation: fix that first")
                return 2
        killed = []
        for i, mutation in enumerate(chosen):
            tree = Path(tmp) / f"m{i}"
            shutil.copytree(pristine, tree)
            _apply(tree, mutation)
            ok, wall, summary = _run_selection(tree, selection)
            shutil.rmtree(tree)
            status = "SURVIVED" if ok else "killed"
            killed.append(not ok)
            print(f"{mutation.name:28s} {status:8s} {wall:5.1f} s {summary}", flush=True)
    n = sum(killed)
    print(f"kill ratio: {n}/{len(killed)} = {n / len(killed):.0%}")
    survivors = [m.name for m, k in zip(chosen, killed, strict=True) if not k]
    if survivors:
        print("survived: " + ", ".join(survivors))
    return 0


if __name__ == "__main__":
    sys.exit(main())
