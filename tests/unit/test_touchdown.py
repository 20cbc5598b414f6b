"""Touchdown detection and the ground adaptation on synthetic swings (no MuJoCo)."""

from __future__ import annotations

import math
from typing import Any

import pytest

from walker.control.ground_adaptation import SAME_GROUND_M, SEARCH_SPEED_M_S, GroundAdaptation
from walker.control.touchdown import (
    TOUCHDOWN_CONFIRM_PERIODS,
    TOUCHDOWN_FORCE_N,
    TOUCHDOWN_IMPACT_N,
    TOUCHDOWN_TOLERANCE_S,
    Timing,
    TouchdownDetector,
)
from walker.planning.support import SupportPhase

DT_S = 0.005
WEIGHT_N = 550.0
SWING = (1.0, 1.7)  # the left foot's planned swing: lift-off and touchdown, s


def _support(t: float) -> SupportPhase:
    return SupportPhase.RIGHT if SWING[0] <= t < SWING[1] else SupportPhase.DOUBLE


def _walk(touchdown_s: float, detector: TouchdownDetector, ground: GroundAdaptation | None = None):
    """The left foot swings over SWING and is loaded again at ``touchdown_s``."""
    events = []
    t = 0.5
    while t < 2.5:
        loaded = not (SWING[0] + 0.02 <= t < touchdown_s)
        forces = {"left": WEIGHT_N if loaded else 0.0, "right": WEIGHT_N}
        upcoming = {"left": SWING[1] if t <= SWING[1] else None, "right": None}
        event = detector.update(t, _support(t), forces, upcoming)
        if ground is not None:
            ground.update(t, DT_S, _support(t), event, {"left": 0.02, "right": 0.0})
        if event is not None:
            events.append(event)
        t = round(t + DT_S, 9)
    return events


def test_on_time_touchdowns_report_nothing() -> None:
    detector = TouchdownDetector()
    assert _walk(SWING[1] + 0.5 * TOUCHDOWN_TOLERANCE_S, detector) == []
    assert (detector.early, detector.late) == (0, 0)


@pytest.mark.parametrize(("offset_s", "timing"), [(-0.15, Timing.EARLY), (0.08, Timing.LATE)])
def test_off_plan_touchdowns_are_reported_once(offset_s: float, timing: Timing) -> None:
    detector = TouchdownDetector()
    events = _walk(SWING[1] + offset_s, detector)
    assert len(events) == 1
    (event,) = events
    assert event.side == "left" and event.timing is timing
    assert event.dt_s == pytest.approx(offset_s, abs=DT_S)
    assert event.t_planned_s == SWING[1]
    assert f"left {timing.value} by" in event.describe()


def test_a_scuff_at_lift_off_is_not_a_touchdown() -> None:
    """Loaded again in the swing's first half (a sole dragging as it lifts): no event."""
    detector = TouchdownDetector()
    assert _walk(SWING[0] + 0.2, detector) == []


def test_a_jolt_shorter_than_the_confirmation_is_not_a_touchdown() -> None:
    """An airborne foot's F/T sensor reads its inertia when the body jolts (a support
    sole rocking onto other bumps): two loaded periods in the swing's second half are
    not a touchdown, and the real one, on time, still is not an event."""
    detector = TouchdownDetector()
    events = []
    t = SWING[0]
    while t < SWING[1] + 0.2:
        jolt = SWING[0] + 0.45 <= t < SWING[0] + 0.45 + (TOUCHDOWN_CONFIRM_PERIODS - 1) * DT_S
        loaded = jolt or t >= SWING[1] or t < SWING[0] + 0.02
        forces = {"left": 70.0 if jolt else (WEIGHT_N if loaded else 0.0), "right": WEIGHT_N}
        upcoming = {"left": SWING[1] if t <= SWING[1] else None, "right": None}
        event = detector.update(t, _support(t), forces, upcoming)
        if event is not None:
            events.append(event)
        t = round(t + DT_S, 9)
    assert events == []
    # One period longer and the jolt is an early touchdown, timed at its first period.
    detector = TouchdownDetector(confirm_periods=TOUCHDOWN_CONFIRM_PERIODS - 1)
    t, events = SWING[0], []
    while t < SWING[1]:
        jolt = SWING[0] + 0.45 <= t < SWING[0] + 0.45 + (TOUCHDOWN_CONFIRM_PERIODS - 1) * DT_S
        forces = {"left": 70.0 if jolt else 0.0, "right": WEIGHT_N}
        event = detector.update(t, _support(t), forces, {"left": SWING[1], "right": None})
        if event is not None:
            events.append(event)
        t = round(t + DT_S, 9)
    assert [e.timing for e in events] == [Timing.EARLY]
    assert events[0].t_s == pytest.approx(SWING[0] + 0.45)


@pytest.mark.parametrize(
    ("forces_n", "confirmed_at"),
    [
        # A lasting load between the thresholds: after TOUCHDOWN_CONFIRM_PERIODS.
        ([0.5 * (TOUCHDOWN_FORCE_N + TOUCHDOWN_IMPACT_N)] * 5, TOUCHDOWN_CONFIRM_PERIODS - 1),
        # An impact, even one that bounces off after: at once.
        ([WEIGHT_N, 48.0, -8.0, 6.0, 0.0], 0),
        # A light last step: over the threshold once, then held above TOUCHDOWN_HOLD_N.
        ([54.0, 24.0, 23.0, 21.0, 23.0], TOUCHDOWN_CONFIRM_PERIODS - 1),
    ],
)
def test_a_touchdown_is_confirmed_by_a_lasting_load_or_an_impact(
    forces_n: list[float], confirmed_at: int
) -> None:
    """Either way the touchdown is timed at the first period above TOUCHDOWN_FORCE_N."""
    detector = TouchdownDetector()
    t = SWING[0]
    while t < SWING[1] - 0.1:
        detector.update(
            t, _support(t), {"left": 0.0, "right": WEIGHT_N}, {"left": SWING[1], "right": None}
        )
        t = round(t + DT_S, 9)
    first, seen = t, []
    for force in forces_n:
        event = detector.update(
            t, _support(t), {"left": force, "right": WEIGHT_N}, {"left": SWING[1], "right": None}
        )
        seen.append(event)
        t = round(t + DT_S, 9)
    assert [i for i, e in enumerate(seen) if e is not None] == [confirmed_at]
    event = seen[confirmed_at]
    assert event is not None and event.timing is Timing.EARLY
    assert event.t_s == pytest.approx(first)


def test_an_early_sole_stops_where_it_met_the_ground() -> None:
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector)
    _walk(SWING[1] - 0.15, detector, ground)
    assert ground.ground_error_m["left"] == 0.02
    # Later swings run 20 mm higher; so does the pelvis over the left foot.
    assert ground.sole_offset_m("left", 0.0, True) == pytest.approx(0.02)
    assert ground.pelvis_offset_m({"left": 1.0, "right": 0.0}) == pytest.approx(0.02)
    assert ground.pelvis_offset_m({"left": 0.0, "right": 1.0}) == 0.0


def test_the_early_sole_holds_its_height_until_the_plan_catches_up() -> None:
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector)
    t = SWING[0]
    while t < SWING[1] - 0.1:  # airborne, then loaded 0.1 s early
        detector.update(
            t, _support(t), {"left": 0.0, "right": WEIGHT_N}, {"left": SWING[1], "right": None}
        )
        ground.update(t, DT_S, _support(t), None, {"left": 0.05, "right": 0.0})
        t = round(t + DT_S, 9)
    event = detector.update(
        t, _support(t), {"left": WEIGHT_N, "right": WEIGHT_N}, {"left": SWING[1], "right": None}
    )
    assert event is not None and event.timing is Timing.EARLY
    ground.update(t, DT_S, _support(t), event, {"left": 0.03, "right": 0.0})
    # The plan still descends (10 mm left): the target stays at the 30 mm contact.
    assert 0.01 + ground.sole_offset_m("left", 0.01, False) == pytest.approx(0.03)
    assert ground.sole_offset_m("left", 0.0, True) == pytest.approx(0.03)


def test_a_late_sole_searches_down_at_the_search_speed() -> None:
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector)
    t = SWING[0]
    while t < SWING[1] + TOUCHDOWN_TOLERANCE_S + 0.1:
        detector.update(
            t,
            _support(t),
            {"left": 0.0, "right": WEIGHT_N},
            {"left": SWING[1] if t <= SWING[1] else None, "right": None},
        )
        ground.update(t, DT_S, _support(t), None, {"left": 0.0, "right": 0.0})
        t = round(t + DT_S, 9)
    assert ground.sole_offset_m("left", 0.0, True) == pytest.approx(
        -SEARCH_SPEED_M_S * 0.1, abs=2 * SEARCH_SPEED_M_S * DT_S
    )


def test_a_late_sole_stops_searching_once_its_load_is_being_confirmed() -> None:
    """The sole finds the ground 50 ms after the tolerance: from its first loaded period
    it is confirming, and its target no longer moves down while it is confirmed."""
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector)
    t, found = SWING[0], SWING[1] + TOUCHDOWN_TOLERANCE_S + 0.05
    offsets = []
    while t < found + (TOUCHDOWN_CONFIRM_PERIODS + 2) * DT_S:
        loaded = t >= found
        event = detector.update(
            t,
            _support(t),
            {"left": 120.0 if loaded else 0.0, "right": WEIGHT_N},  # below the impact
            {"left": SWING[1] if t <= SWING[1] else None, "right": None},
        )
        confirming = detector.confirming("left")
        assert confirming == (loaded and event is None and detector.late == 0)
        ground.update(t, DT_S, _support(t), event, {"left": -0.0075, "right": 0.0})
        offsets.append((confirming, ground.sole_offset_m("left", 0.0, True)))
        t = round(t + DT_S, 9)
    first = next(i for i, (confirming, _) in enumerate(offsets) if confirming)
    searched = offsets[first - 1][1]  # the last period searching
    held = [o for confirming, o in offsets if confirming]
    assert searched < 0.0 and len(held) == TOUCHDOWN_CONFIRM_PERIODS - 1
    assert all(o == searched for o in held)
    assert detector.late == 1 and offsets[-1][1] == -0.0075  # stands where it found it


def test_flat_ground_leaves_every_offset_exactly_zero() -> None:
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector)
    _walk(SWING[1], detector, ground)
    assert ground.sole_offset_m("left", 0.03, False) == 0.0
    assert ground.pelvis_offset_m({"left": 0.5, "right": 0.5}) == 0.0


def test_the_pelvis_lift_follows_its_target_with_a_first_order_lag() -> None:
    """l_n = l* (1 - (1 - a)^n), a = dt / (tau + dt): 63 % after about tau, and exactly
    0 while the target is 0 (a walk on the plan's ground is unchanged to the bit)."""
    from walker.control.ground_adaptation import PELVIS_LIFT_TAU_S, PelvisLift

    dt = 0.005
    lift = PelvisLift(dt)
    assert [lift.update(0.0) for _ in range(10)] == [0.0] * 10
    a = dt / (PELVIS_LIFT_TAU_S + dt)
    values = [lift.update(0.03) for _ in range(200)]
    for n, value in enumerate(values, start=1):
        assert value == pytest.approx(0.03 * (1.0 - (1.0 - a) ** n), rel=1e-9)
    n_tau = int(round(PELVIS_LIFT_TAU_S / dt))
    assert values[n_tau - 1] == pytest.approx(0.03 * (1.0 - math.exp(-1.0)), rel=0.02)
    lift.reset()
    assert lift.lift_m == 0.0


EARLY_LANDINGS = {("left", 1.5): 1.35}
"""(side, planned touchdown): when the foot lands instead; the left meets a hidden step
0.15 s early."""


def _gait(detector: TouchdownDetector, ground: GroundAdaptation, timeline):
    """Run phases ``(t_end, support, {airborne side: planned touchdown}, sole heights)``,
    yielding each period's time. A swinging foot is unloaded from 20 ms into its phase
    until it lands (:data:`EARLY_LANDINGS`, else its planned touchdown); the sole heights
    ``(left, right)`` apply while loaded."""
    t, start = 0.0, 0.0
    for t_end, support, planned, heights in timeline:
        while t < t_end - 1e-9:
            forces, z, upcoming = {}, {}, {}
            for i, side in enumerate(("left", "right")):
                td = planned.get(side)
                lands = EARLY_LANDINGS.get((side, td), td) if td is not None else None
                airborne = lands is not None and start + 0.02 <= t < lands
                forces[side] = 0.0 if airborne else WEIGHT_N
                z[side] = 0.05 if airborne else heights[i]
                upcoming[side] = td if td is not None and t <= td else None
            event = detector.update(t, support, forces, upcoming)
            ground.update(t, DT_S, support, event, z)
            yield t
            t = round(t + DT_S, 9)
        start = t_end


def test_the_stance_refines_the_ground_the_touchdown_measured() -> None:
    """The left sole meets a hidden 20 mm step 0.15 s early and reads 18.9 mm, still
    settling; standing on it, loaded, it reads 19.1 mm, and loaded on the plan's ground
    it read -0.9 mm: the ground is 20.0 mm up. The error approaches that in its next
    swing, without a jump; the right foot, always on the plan's ground (and not sent
    onto the left's), stays at 0."""
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector, landing_on_support_ground=False)
    timeline = [
        (0.7, SupportPhase.LEFT, {"right": 0.7}, (-0.0009, -0.0005)),
        (0.8, SupportPhase.DOUBLE, {}, (-0.0005, -0.0005)),
        (1.5, SupportPhase.RIGHT, {"left": 1.5}, (0.0189, -0.0009)),
        (1.6, SupportPhase.DOUBLE, {}, (0.0189, -0.0005)),
        (2.3, SupportPhase.LEFT, {"right": 2.3}, (0.0191, -0.0005)),
        (2.4, SupportPhase.DOUBLE, {}, (0.0191, -0.0005)),
        (3.1, SupportPhase.RIGHT, {"left": 3.1}, (0.0191, -0.0009)),
    ]
    seen = {round(t, 3): ground.ground_error_m["left"] for t in _gait(detector, ground, timeline)}
    assert detector.early == 1 and detector.late == 0
    assert seen[2.3] == pytest.approx(0.0189)  # standing on it: the touchdown's height
    lift_off = min(t for t in seen if t > 2.4 and seen[t] != seen[2.3])
    steps = [seen[round(lift_off + k * DT_S, 3)] for k in range(3)]
    assert 0.0189 < steps[0] < steps[1] < steps[2] < 0.0189 + 0.0005  # no jump
    assert seen[3.0] == pytest.approx(0.0200, abs=1e-5)
    assert ground.ground_error_m["right"] == 0.0


def _onto_a_step(rise_m: float, right_lands_on_it: bool) -> list[Any]:
    """The phases of :func:`_gait` for a walk onto a step ``rise_m`` high: the right
    foot swings on the floor, the left lands on the step 0.15 s early
    (:data:`EARLY_LANDINGS`), then the right swings, onto the step if
    ``right_lands_on_it``."""
    right = rise_m if right_lands_on_it else 0.0
    return [
        (0.7, SupportPhase.LEFT, {"right": 0.7}, (0.0, 0.0)),
        (0.8, SupportPhase.DOUBLE, {}, (0.0, 0.0)),
        (1.5, SupportPhase.RIGHT, {"left": 1.5}, (rise_m, 0.0)),
        (1.6, SupportPhase.DOUBLE, {}, (rise_m, 0.0)),
        (2.3, SupportPhase.LEFT, {"right": 2.3}, (rise_m, right)),
        (2.4, SupportPhase.DOUBLE, {}, (rise_m, right)),
    ]


@pytest.mark.parametrize("sent", [True, False])
def test_a_swing_is_sent_onto_the_ground_the_support_foot_found(sent: bool) -> None:
    """The left sole meets a hidden 20 mm step 0.15 s early; the right foot's next swing
    lifts off the floor and is sent down onto the left's ground along the quintic blend
    of its phase, h(1/2) = 1/2 at mid-swing; it lands on time on the platform and stands
    there. Not sent, it stays on its own ground (and would land early)."""
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector, landing_on_support_ground=sent)
    offsets: dict[float, tuple[float, float]] = {}
    for t in _gait(detector, ground, _onto_a_step(0.02, right_lands_on_it=True)):
        if round(t, 3) in (1.55, 1.95, 2.35):
            swing = round(t, 3) == 1.95
            offsets[round(t, 3)] = (
                ground.sole_offset_m("right", 0.0, not swing, 0.5 if swing else None),
                ground.sole_offset_m("right", 0.0, not swing, 1.0 if swing else None),
            )
    assert detector.early == 1 and ground.ground_error_m["left"] == 0.02
    assert offsets[1.55] == (0.0, 0.0)  # standing on the floor
    if sent:
        assert offsets[1.95] == pytest.approx((0.01, 0.02))  # mid-swing, at touchdown
        assert ground.ground_error_m["right"] == pytest.approx(0.02)
        assert offsets[2.35] == pytest.approx((0.02, 0.02))
    else:
        assert offsets[1.95] == (0.0, 0.0)
        assert ground.ground_error_m["right"] == 0.0


def test_grounds_within_the_tolerance_are_one_level() -> None:
    """A left sole that lands 3 mm up (a bump, within :data:`SAME_GROUND_M`) does not
    send the right foot's swing up with it."""
    assert SAME_GROUND_M > 0.003
    detector = TouchdownDetector()
    ground = GroundAdaptation(detector)
    mid = []
    for t in _gait(detector, ground, _onto_a_step(0.003, right_lands_on_it=False)):
        if round(t, 3) == 1.95:
            mid.append(ground.sole_offset_m("right", 0.0, False, 0.5))
    assert ground.ground_error_m["left"] == 0.003 and mid == [0.0]
    assert ground.ground_error_m["right"] == 0.0
