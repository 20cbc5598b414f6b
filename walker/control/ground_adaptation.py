"""Feet that find the ground where it is: the response to an early or late touchdown.

The planner knows the flat floor; a hidden step or a bump puts the ground
:math:`e_s` above (or below) where foot s was planned to land. The force difference
control absorbs a centimetre (``max_height_offset_m``); beyond that the leg would keep
pressing a sole that landed early down into the ground, or leave one that finds no
ground hanging above it. After Kajita et al. (2010, the HRP-4C walking paper), the
loop adapts the sole targets at each touchdown off the plan
(:class:`~walker.control.touchdown.TouchdownDetector`):

* **early**: the sole stops where it met the ground. Its height above the plan's
  ground, :math:`z_s - 0`, becomes :math:`e_s`, and until the foot lifts again its
  target is :math:`e_s` instead of the swing's remaining descent;
* **late**: once the planned touchdown has passed by the detector's tolerance with no
  load, the airborne sole keeps descending at :data:`SEARCH_SPEED_M_S` (to at most
  :data:`SEARCH_DEPTH_M` below the plan) until it is loaded; where it then stands is
  :math:`e_s`;
* **the landing's ground**: a swing lifts off from its own ground :math:`e_s` and is
  sent down onto the support foot's, :math:`e_{\\bar s}`, the nearest ground measured
  to where it lands: its path is the plan's lifted by
  :math:`e_s + (e_{\\bar s} - e_s)\\, h(\\sigma)`, with :math:`\\sigma` the swing's
  phase and :math:`h` the quintic blend, and a sole that lands on time (the ground was
  where it was sent) stands at :math:`e_{\\bar s}`. On a hidden step only the first
  foot onto it lands early: the other is sent onto the ground the first found. Where
  the two differ by less than :data:`SAME_GROUND_M` the swing lands on its own ground;
* in the swings that follow, the sole moves on the plan's path lifted by :math:`e_s`
  (it starts from the ground it stands on), and the pelvis is lifted towards the
  support weighted mean :math:`\\sum_s w_s e_s` (continuous because the weights ramp
  in double support), following it with the time constant :data:`PELVIS_LIFT_TAU_S`
  (the loop's :class:`PelvisLift`), so the legs keep their planned length over the
  ground they stand on without the trailing leg overstretching.

The touchdown's height is taken while the sole is still settling into the compliant
contact: on a hidden 20 mm step the HRP-2L's soles read 18.9 and 19.0 mm, 1 mm under the
surface, so every later landing on that ground pressed the sole 1 mm into it before its
planned touchdown (and the double support after it measured 60 mm of ZMP error, three
times that of the other foot's). The **stance refines it**: a loaded sole stands lower
than the ground by its sink, and that sink is learnt where the ground is the plan's,
from the mean sole height over each single support before the first touchdown off the
plan (:math:`\\bar z_0`, about -0.9 mm on the HRP-2L). After one, the mean sole height
of every single support on off-plan ground gives :math:`e_s = \\bar z_s - \\bar z_0`,
which the ground error approaches while that foot swings next (time constant
:data:`REFINE_TAU_S`; a step in the sole target would jolt the F/T touchdown detector).

With every touchdown on time (flat ground) all offsets stay exactly zero: the targets
are the plan's, bit for bit. The plan's ground is z = 0 (terrain the planner is told
of is not adapted to here).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from walker.control.touchdown import Timing, Touchdown, TouchdownDetector
from walker.planning.footsteps import Side, other_side
from walker.planning.support import SupportPhase
from walker.planning.swing import quintic_blend

SEARCH_SPEED_M_S = 0.15
"""Descent speed of a sole that has not found the ground at its planned touchdown, m/s."""
SEARCH_DEPTH_M = 0.06
"""Deepest a sole searches below its planned ground, m."""
GROUND_ERROR_MAX_M = 0.12
"""Bound of the ground error e_s, m."""
REFINE_TAU_S = 0.05
"""Time constant with which a swinging sole's ground error approaches the height its
last single support measured (:meth:`GroundAdaptation.update`), s."""
SAME_GROUND_M = 0.005
"""Ground errors of the two feet closer than this are one level: a swing then lands on
its own ground, refined by its stances, rather than on the support foot's; half the
centimetre the force difference control absorbs, m. The test runs live (the support
foot's late touchdown may still move its ground), so a swing's own ground, refined
while it swings, can cross it mid-swing: its target then moves by the difference
times h(sigma), under 5 mm and small early in the swing."""
PELVIS_LIFT_TAU_S = 0.2
"""Time constant with which the pelvis follows :meth:`GroundAdaptation.pelvis_offset_m`,
s. Followed at once, the lift reaches the ground found under the leading sole while the
trailing one still stands on the floor, and on a hidden 30 mm step that leg
overstretches (the IK misses by 0.4 m) and the robot falls."""


class GroundAdaptation:
    """Sole and pelvis height offsets from the touchdowns off the plan.

    Args:
        detector: The loop's touchdown detector (its airborne feet and their planned
            touchdowns).
        refine: Refine each ground error from the stances on it (the module's
            docstring); ``False`` keeps the touchdown's height.
        landing_on_support_ground: Send each swing down onto the support foot's
            ground (the module's docstring); ``False`` lands it on its own.
    """

    def __init__(
        self,
        detector: TouchdownDetector,
        refine: bool = True,
        landing_on_support_ground: bool = True,
    ) -> None:
        self.detector = detector
        self.refine = refine
        self.landing_on_support_ground = landing_on_support_ground
        self.reset()

    def reset(self) -> None:
        """Both feet on the plan's ground."""
        self.ground_error_m: dict[Side, float] = {"left": 0.0, "right": 0.0}
        self._search_m: dict[Side, float] = {"left": 0.0, "right": 0.0}
        self._landed_early: dict[Side, bool] = {"left": False, "right": False}
        # Whether the plan has the foot swinging, and whether that swing's touchdown
        # was an event (a swing under way, no event yet, is sent onto the support
        # foot's ground while that differs from its own).
        self._swinging: dict[Side, bool] = {"left": False, "right": False}
        self._landed: dict[Side, bool] = {"left": False, "right": False}
        # Mean sole height of the single support under way, and of those on the plan's
        # ground (the loaded sole's sink), as sums and counts.
        self._stance: dict[Side, list[float]] = {"left": [0.0, 0.0], "right": [0.0, 0.0]}
        self._sink = [0.0, 0.0]
        self._off_plan = False
        self._refined: dict[Side, float | None] = {"left": None, "right": None}

    def update(
        self,
        t_s: float,
        dt_s: float,
        support: SupportPhase,
        touchdown: Touchdown | None,
        z_world_sole_m: Mapping[Side, float],
    ) -> None:
        """One control period, after the detector's.

        Args:
            t_s: Time, s.
            dt_s: The control period, s.
            support: The planned support phase now.
            touchdown: The detector's event of this period, if any.
            z_world_sole_m: The measured sole heights, m.
        """
        for side in ("left", "right"):
            if self.landing_on_support_ground:
                self._follow_swing(side, support)
            planned = self.detector.planned_touchdown_s(side)
            if self.refine:
                self._refine(side, planned is not None, support, float(z_world_sole_m[side]), dt_s)
            if planned is not None:  # airborne in a swing
                self._landed_early[side] = False
                # A sole whose load is being confirmed has found the ground: it stops.
                searching = not self.detector.confirming(side)
                if t_s > planned + self.detector.tolerance_s and searching:
                    self._search_m[side] = max(
                        self._search_m[side] - SEARCH_SPEED_M_S * dt_s, -SEARCH_DEPTH_M
                    )
        if touchdown is None:
            return
        side = touchdown.side
        self._off_plan = True
        self._refined[side] = None
        e = min(max(float(z_world_sole_m[side]), -GROUND_ERROR_MAX_M), GROUND_ERROR_MAX_M)
        self.ground_error_m[side] = e
        self._search_m[side] = 0.0
        self._landed[side] = True  # its own ground now
        self._landed_early[side] = touchdown.timing is Timing.EARLY and not support.supports(side)

    def _landing_m(self, side: Side) -> float | None:
        """The ground ``side``'s swing under way is sent down onto: the support foot's,
        read as it stands now (a late touchdown of that foot may still move it), or
        ``None`` for its own."""
        if not self._swinging[side] or self._landed[side]:
            return None
        own, theirs = self.ground_error_m[side], self.ground_error_m[other_side(side)]
        return theirs if abs(theirs - own) > SAME_GROUND_M else None

    def _follow_swing(self, side: Side, support: SupportPhase) -> None:
        """Follow the plan's swings of ``side``; at the plan's touchdown, with no event,
        the sole stands on the ground it was sent onto."""
        swinging = support.supports(other_side(side)) and not support.supports(side)
        if swinging and not self._swinging[side]:
            self._landed[side] = False
        elif not swinging and self._swinging[side]:
            landing = self._landing_m(side)
            if landing is not None:
                self.ground_error_m[side] = landing
                self._refined[side] = None
        self._swinging[side] = swinging

    def _refine(
        self, side: Side, airborne: bool, support: SupportPhase, z_sole_m: float, dt_s: float
    ) -> None:
        """The stance's refinement of ``side``'s ground error (the module's docstring)."""
        stance = self._stance[side]
        if not airborne and support is not SupportPhase.DOUBLE and support.supports(side):
            stance[0] += z_sole_m
            stance[1] += 1.0
        elif airborne and stance[1] > 0.0:  # lift-off: the single support is over
            mean = stance[0] / stance[1]
            stance[:] = [0.0, 0.0]
            if not self._off_plan:
                self._sink[0] += mean
                self._sink[1] += 1.0
            elif self.ground_error_m[side] != 0.0 and self._sink[1] > 0.0:
                e = mean - self._sink[0] / self._sink[1]
                self._refined[side] = min(max(e, -GROUND_ERROR_MAX_M), GROUND_ERROR_MAX_M)
        target = self._refined[side]
        if airborne and target is not None:
            self.ground_error_m[side] += (target - self.ground_error_m[side]) * (
                dt_s / (REFINE_TAU_S + dt_s)
            )

    def sole_offset_m(
        self,
        side: Side,
        planned_height_m: float,
        supporting: bool,
        swing_phase: float | None = None,
    ) -> float:
        """What to add to the planned sole height now.

        Args:
            side: The foot.
            planned_height_m: The planned sole height above the plan's ground, m.
            supporting: The plan has the foot on the ground now.
            swing_phase: The plan's swing phase :math:`\\sigma` in [0, 1] of the target,
                where the plan has the foot swinging; ``None`` where it stands.
        """
        if self._landed_early[side] and supporting:
            self._landed_early[side] = False  # the plan has caught up
        e = self.ground_error_m[side]
        landing = self._landing_m(side) if self.landing_on_support_ground else None
        if landing is not None:  # a swing sent onto the support foot's ground
            w = 1.0 if swing_phase is None else float(quintic_blend(np.array(swing_phase)))
            e = e + (landing - e) * w
        offset = e + self._search_m[side]
        if self._landed_early[side]:
            offset -= planned_height_m
        return offset

    def pelvis_offset_m(self, weights: Mapping[str, float]) -> float:
        """The support-weighted mean ground error, :math:`\\sum_s w_s e_s`, m."""
        e = self.ground_error_m
        if e["left"] == 0.0 and e["right"] == 0.0:
            return 0.0
        return weights["left"] * e["left"] + weights["right"] * e["right"]


class PelvisLift:
    """The pelvis lift, following its target :math:`\\sum_s w_s e_s` by a first-order
    lag of :data:`PELVIS_LIFT_TAU_S`: :math:`l \\leftarrow l + \\frac{\\Delta t}{\\tau +
    \\Delta t} (l^* - l)`, once a control period. Exactly 0 while the target is.

    Args:
        dt_s: The control period, s.
        tau_s: The time constant, s.
    """

    def __init__(self, dt_s: float, tau_s: float = PELVIS_LIFT_TAU_S) -> None:
        self.gain = dt_s / (tau_s + dt_s)
        self.lift_m = 0.0

    def reset(self) -> None:
        """No lift."""
        self.lift_m = 0.0

    def update(self, target_m: float) -> float:
        """One control period towards ``target_m``; the lift now, m."""
        self.lift_m += self.gain * (target_m - self.lift_m)
        return self.lift_m
