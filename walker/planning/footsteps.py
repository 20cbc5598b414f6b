"""Footsteps from the book's walk parameters (sx, sy, stheta).

Frames: world x forward, y left, z up; yaw about +z. A footstep is the pose of the
centre of a sole rectangle on the floor.

For step n the swing foot lands, relative to the support foot and in the frame of
the new heading :math:`\\theta_n = \\theta_{n-1} + s_{\\theta,n}`, at

.. math::

    p_n = p_{n-1} + R(\\theta_n) \\begin{bmatrix} s_{x,n} \\\\ \\pm s_{y,n} \\end{bmatrix}

with the plus sign when the left foot swings (Kajita et al., section 4.3.5). So
``sy`` is the lateral distance between consecutive feet: the stance width when
walking straight, and larger then smaller on alternate steps when side-stepping.

Feasibility (method.md, "Feasible footsteps, always"). Every landing is clipped to what
one step can do, never refused. The rules are written in the support sole's *outward*
frame (:class:`PoseInSupport`: forward, lateral towards the landing side, yaw positive
when the landing foot turns away from the support foot), so one set serves both feet:

1. the yaw change is bounded, :math:`|\\psi| \\le` ``stheta_max_rad``;
2. the sole centre stays in the reach box: forward in [``sx_min_m``, ``sx_max_m``],
   lateral in [``stance_width_m - reach_inward_m``, ``sy_max_m``];
3. the landing sole rectangle is at least ``sole_clearance_m`` from the support sole
   (:mod:`walker.planning.sole_geometry`). If not, the step is changed as little as
   bisection finds, never in its forward part ``sx``:

   - a *closing* step (toe-in: the inner front corner swings into the support sole)
     turns less, towards parallel, then if needed widens to the stance width;
   - an *opening* step (its inner heel corner swings in) widens ``sy`` first, then
     if needed turns less.

   Parallel soles at the stance width or wider are always clear (checked when the
   limits are built), so this always ends feasible.

Turning. The foot on the side of the turn opens; the other closes, and closing is
limited by rule 3 (about 5 deg at the stance width). The turn a step could not make is
its *yaw deficit*, handed to the next step (``yaw_deficit_rad``), so that the next
opening step makes it up and a sequence reaches the commanded heading
:math:`\\sum s_\\theta`. Turning in place by 15 deg a step thus alternates an opening
step of 25 deg (widened to clear the heel) and a closing step of 5 deg. The deficit is
capped at one step's yaw bound; a stop step drops it (it closes the feet parallel to
the support).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Literal, NamedTuple

import numpy as np

from walker.errors import ConfigError, WalkParameterError
from walker.planning.sole_geometry import SoleRectangle, signed_separation_m

Side = Literal["left", "right"]


def other_side(side: Side) -> Side:
    """The other foot."""
    return "right" if side == "left" else "left"


@dataclass(frozen=True)
class Footstep:
    """Pose of a sole centre on the floor, in the world frame.

    Attributes:
        side: Which foot.
        x_m: Position along world x.
        y_m: Position along world y.
        yaw_rad: Heading about world z.
    """

    side: Side
    x_m: float
    y_m: float
    yaw_rad: float

    @property
    def xy(self) -> np.ndarray:
        """Position as an array of shape (2,)."""
        return np.array([self.x_m, self.y_m])


@dataclass(frozen=True)
class WalkParameters:
    """One step's walk parameters, as the joystick gives them.

    Attributes:
        sx_m: Step length along the new heading.
        sy_m: Lateral distance between the support and the landing foot.
        stheta_rad: Change of heading.
        stop: When true, this step closes the feet to the stance width and the walk
            stops after it (sx, sy, stheta are then ignored).
    """

    sx_m: float = 0.0
    sy_m: float = 0.16
    stheta_rad: float = 0.0
    stop: bool = False


@dataclass(frozen=True)
class StepLimits:
    """What one step of the HRP-2L-like model can reach (see models/hrp2l/README.md).

    The ``sx``, ``sy`` and ``stheta`` bounds are both the range a command is validated
    against (:meth:`check`, for scenario files) and, measured in the support sole's
    frame, the reach box the planner clips every landing to.

    Attributes:
        sx_min_m: Longest backward step (negative); also the reach box's back edge.
        sx_max_m: Longest forward step; also the reach box's front edge.
        sy_min_m: Narrowest commanded distance between the feet (the soles are 0.14 m
            wide). The planner's own lower bound is the sole clearance instead.
        sy_max_m: Widest distance between the feet; the reach box's outer edge.
        stheta_max_rad: Largest yaw change per step, either way.
        stance_width_m: The width the feet close to when stopping.
        reach_inward_m: How far inside the stance width the landing sole centre may
            come, laterally in the support sole's frame. Wide enough for the closing
            foot of a forward turn (whose centre lands ~0.13 m across), small enough
            that the feet never cross; near the support sole the clearance binds first.
        sole_length_m: Sole size along its heading.
        sole_width_m: Sole size across its heading.
        sole_clearance_m: Least plan-view distance between the landing and the support
            sole rectangles.
    """

    sx_min_m: float = -0.20
    sx_max_m: float = 0.30
    sy_min_m: float = 0.14
    sy_max_m: float = 0.30
    stheta_max_rad: float = math.radians(30.0)
    stance_width_m: float = 0.16
    reach_inward_m: float = 0.08
    sole_length_m: float = 0.24
    sole_width_m: float = 0.14
    sole_clearance_m: float = 0.01

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not math.isfinite(value):
                raise ConfigError(f"StepLimits.{name} must be finite, got {value}")
        if not self.sx_min_m <= 0.0 <= self.sx_max_m:
            raise ConfigError(
                f"StepLimits needs sx_min_m <= 0 <= sx_max_m, got {self.sx_min_m:g}, "
                f"{self.sx_max_m:g}"
            )
        if not 0.0 < self.stheta_max_rad < 0.5 * math.pi:
            raise ConfigError(
                f"StepLimits.stheta_max_rad must be in (0, pi/2), got {self.stheta_max_rad:g}"
            )
        if self.sole_length_m <= 0.0 or self.sole_width_m <= 0.0 or self.sole_clearance_m < 0.0:
            raise ConfigError("StepLimits needs a positive sole size and a clearance >= 0")
        if not 0.0 <= self.reach_inward_m <= self.stance_width_m:
            raise ConfigError(
                f"StepLimits.reach_inward_m must be in [0, stance_width_m], "
                f"got {self.reach_inward_m:g}"
            )
        if not self.sy_min_m <= self.stance_width_m <= self.sy_max_m:
            raise ConfigError(
                f"StepLimits needs sy_min_m <= stance_width_m <= sy_max_m, got "
                f"{self.sy_min_m:g}, {self.stance_width_m:g}, {self.sy_max_m:g}"
            )
        # Parallel soles at the stance width must be clear: the shrinking ends there.
        if self.stance_width_m - self.sole_width_m < self.sole_clearance_m:
            raise ConfigError(
                f"StepLimits: soles {self.sole_width_m:g} m wide at a stance width of "
                f"{self.stance_width_m:g} m leave less than the clearance "
                f"{self.sole_clearance_m:g} m between them"
            )

    @property
    def lateral_min_m(self) -> float:
        """Reach box's inner edge: least lateral distance in the support sole's frame."""
        return self.stance_width_m - self.reach_inward_m

    def check(self, params: WalkParameters, robot: str = "") -> None:
        """Raise :class:`WalkParameterError` if ``params`` is beyond the command range.

        For validating commands written down in advance (scenario files). The planner
        does not call it: it clips (:func:`next_footstep_clipped`).

        Args:
            params: The command.
            robot: The robot's name, for the message.
        """
        check_reach(
            params,
            (self.sx_min_m, self.sx_max_m),
            (self.sy_min_m, self.sy_max_m),
            self.stheta_max_rad,
            robot,
        )


def check_reach(
    params: WalkParameters,
    sx_m: tuple[float, float],
    sy_m: tuple[float, float],
    stheta_max_rad: float,
    robot: str = "",
) -> None:
    """Raise :class:`WalkParameterError` if a command is beyond a reach.

    Args:
        params: The command (a stop is always in reach).
        sx_m: (min, max) step length, m.
        sy_m: (min, max) distance between the feet, m.
        stheta_max_rad: Largest heading change per step, either way.
        robot: The robot's name, for the message.
    """
    if params.stop:
        return
    check_finite(params)
    whose = f" of {robot}" if robot else ""
    if not sx_m[0] <= params.sx_m <= sx_m[1]:
        raise WalkParameterError(
            f"sx = {params.sx_m:g} m is beyond the reach{whose}; allowed "
            f"[{sx_m[0]:g}, {sx_m[1]:g}] m"
        )
    if not sy_m[0] <= params.sy_m <= sy_m[1]:
        raise WalkParameterError(
            f"sy = {params.sy_m:g} m is beyond the reach{whose}; allowed "
            f"[{sy_m[0]:g}, {sy_m[1]:g}] m"
        )
    if abs(params.stheta_rad) > stheta_max_rad + 1e-12:
        raise WalkParameterError(
            f"stheta = {math.degrees(params.stheta_rad):g} deg is beyond the reach{whose}; "
            f"allowed +-{math.degrees(stheta_max_rad):g} deg"
        )


def check_finite(params: WalkParameters) -> None:
    """Raise :class:`WalkParameterError` if a walk parameter is NaN or infinite."""
    values = (params.sx_m, params.sy_m, params.stheta_rad)
    if not all(math.isfinite(v) for v in values):
        raise WalkParameterError(f"walk parameters must be finite, got {values}")


class ClipReason(StrEnum):
    """Why a landing differs from what was asked."""

    YAW_PER_STEP = "yaw_per_step"
    """The yaw change was beyond ``stheta_max_rad``."""
    REACH = "reach"
    """The sole centre was outside the reach box in the support sole's frame."""
    SOLE_CLEARANCE = "sole_clearance"
    """The soles were closer than ``sole_clearance_m``; the step was shrunk."""
    RATE = "rate"
    """The command changed faster than one step may change from the step before."""


@dataclass(frozen=True)
class StepRateLimits:
    """How much one step's walk parameters may differ from the step before's.

    A joystick may swing from full speed ahead to full speed back at once; the CoM
    cannot: its momentum has to be taken out over steps. The planner moves each step's
    (sx, sy, stheta) towards the command by at most these amounts, starting from
    standing still (0, stance width, 0), and logs a ``rate`` clip when it does.

    Attributes:
        sx_change_max_m: Largest change of the step length, m.
        sy_change_max_m: Largest change of the lateral distance, m.
        stheta_change_max_rad: Largest change of the heading change, rad.
    """

    sx_change_max_m: float = 0.2
    sy_change_max_m: float = 0.1
    stheta_change_max_rad: float = math.radians(
        60.0
    )  # the whole ±30° range: turns are not held back

    def __post_init__(self) -> None:
        for name in ("sx_change_max_m", "sy_change_max_m", "stheta_change_max_rad"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"StepRateLimits.{name} must be positive, got {value!r}")

    def limit(self, previous: WalkParameters, command: WalkParameters) -> WalkParameters:
        """The command moved from ``previous`` by at most the allowed change per step."""

        def towards(old: float, new: float, step: float) -> float:
            return old + max(-step, min(step, new - old))

        return WalkParameters(
            sx_m=towards(previous.sx_m, command.sx_m, self.sx_change_max_m),
            sy_m=towards(previous.sy_m, command.sy_m, self.sy_change_max_m),
            stheta_rad=towards(previous.stheta_rad, command.stheta_rad, self.stheta_change_max_rad),
        )


@dataclass(frozen=True)
class StepClip:
    """What clipping did to one step, for the event log.

    Attributes:
        reasons: The rules that changed the step, in the order they were applied.
        requested: The step asked for (the command, or the desired landing written as
            walk parameters relative to the support foot).
        applied: The step taken, as walk parameters relative to the support foot
            (``stheta_rad`` is the landing yaw minus the support yaw).
        yaw_deficit_rad: The turn still owed after this step, for the next one.
    """

    reasons: tuple[ClipReason, ...]
    requested: WalkParameters
    applied: WalkParameters
    yaw_deficit_rad: float

    @property
    def reason(self) -> str:
        """The reasons in one string, ``"reach+sole_clearance"``."""
        return "+".join(r.value for r in self.reasons)


class ClippedStep(NamedTuple):
    """A feasible landing and, if anything was clipped, what (``None`` otherwise)."""

    step: Footstep
    clip: StepClip | None

    @property
    def yaw_deficit_rad(self) -> float:
        """The turn still owed after this step (0 when it was not clipped)."""
        return 0.0 if self.clip is None else self.clip.yaw_deficit_rad


class FootstepPlan(NamedTuple):
    """Landings of a sequence of steps, with one clip record (or ``None``) per step."""

    steps: list[Footstep]
    clips: list[StepClip | None]
    yaw_deficit_rad: float


class PoseInSupport(NamedTuple):
    """A landing relative to the support sole, in the support sole's *outward* frame.

    The frame is the support sole's, mirrored for a right landing, so that one set of
    rules serves both feet: lateral and yaw are positive away from the support foot.

    Attributes:
        forward_m: Along the support heading.
        lateral_out_m: Across it, positive towards the landing foot's side.
        yaw_out_rad: Landing yaw minus support yaw, positive when the landing foot
            opens (turns away from the support foot), wrapped to [-pi, pi).
    """

    forward_m: float
    lateral_out_m: float
    yaw_out_rad: float


def _sign(side: Side) -> float:
    return 1.0 if side == "left" else -1.0


def _wrap(angle_rad: float) -> float:
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def pose_in_support(support: Footstep, landing: Footstep) -> PoseInSupport:
    """The landing sole's pose in the support sole's outward frame.

    .. math::

        (f, \\pm l) = R(\\psi_s)^\\top (p_l - p_s), \\qquad \\pm\\psi = \\psi_l - \\psi_s

    with the plus sign for a left landing.
    """
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    dx, dy = landing.x_m - support.x_m, landing.y_m - support.y_m
    sign = _sign(landing.side)
    return PoseInSupport(
        c * dx + s * dy, sign * (-s * dx + c * dy), sign * _wrap(landing.yaw_rad - support.yaw_rad)
    )


def _from_support(support: Footstep, side: Side, pose: PoseInSupport) -> Footstep:
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    sign = _sign(side)
    f, lat = pose.forward_m, sign * pose.lateral_out_m
    return Footstep(
        side,
        support.x_m + c * f - s * lat,
        support.y_m + s * f + c * lat,
        support.yaw_rad + sign * pose.yaw_out_rad,
    )


def _book_pose(sx_m: float, sy_m: float, yaw_out_rad: float) -> PoseInSupport:
    """The book's landing, :math:`R(\\psi)[s_x, s_y]`, in the outward frame."""
    c, s = math.cos(yaw_out_rad), math.sin(yaw_out_rad)
    return PoseInSupport(c * sx_m - s * sy_m, s * sx_m + c * sy_m, yaw_out_rad)


def _as_walk_parameters(pose: PoseInSupport, side: Side) -> WalkParameters:
    """The book's (sx, sy, stheta) of a relative pose: its offset in the landing frame."""
    c, s = math.cos(pose.yaw_out_rad), math.sin(pose.yaw_out_rad)
    f, lat = pose.forward_m, pose.lateral_out_m
    return WalkParameters(c * f + s * lat, -s * f + c * lat, _sign(side) * pose.yaw_out_rad)


def turn_kind(support: Footstep, landing: Footstep) -> Literal["opening", "closing", "parallel"]:
    """Whether the landing foot yaws away from the support foot, towards it, or neither."""
    outward = pose_in_support(support, landing).yaw_out_rad
    if abs(outward) <= 1e-12:
        return "parallel"
    return "opening" if outward > 0.0 else "closing"


def sole_rectangle(step: Footstep, limits: StepLimits) -> SoleRectangle:
    """The sole rectangle of a footstep, in plan view."""
    return SoleRectangle(
        step.x_m, step.y_m, step.yaw_rad, limits.sole_length_m, limits.sole_width_m
    )


def sole_separation_m(a: Footstep, b: Footstep, limits: StepLimits) -> float:
    """Signed plan-view distance between two soles (negative: overlap depth)."""
    return signed_separation_m(sole_rectangle(a, limits), sole_rectangle(b, limits))


def _separation_in_support_m(pose: PoseInSupport, limits: StepLimits) -> float:
    # The mirror image of both soles has the same separation, so the outward frame
    # serves both feet.
    support = SoleRectangle(0.0, 0.0, 0.0, limits.sole_length_m, limits.sole_width_m)
    landing = SoleRectangle(
        pose.forward_m,
        pose.lateral_out_m,
        pose.yaw_out_rad,
        limits.sole_length_m,
        limits.sole_width_m,
    )
    return signed_separation_m(support, landing)


_BISECTION_TOLERANCE = 1e-9  # of the path parameter in [0, 1]
# A landing this close to a bound counts as within it, so that re-clipping a clipped
# landing (after a round trip through world coordinates) changes nothing.
_ROUND_OFF_M = 1e-9
_ROUND_OFF_RAD = 1e-9

# A landing as a function of (yaw out, lateral parameter): the book's R(yaw)[sx, sy] for
# commands, the support-frame pose itself for desired landings.
PoseMaker = Callable[[float, float], PoseInSupport]


def _in_reach(pose: PoseInSupport, limits: StepLimits) -> PoseInSupport:
    return PoseInSupport(
        min(max(pose.forward_m, limits.sx_min_m), limits.sx_max_m),
        min(max(pose.lateral_out_m, limits.lateral_min_m), limits.sy_max_m),
        pose.yaw_out_rad,
    )


def _bisect(path: Callable[[float], PoseInSupport], limits: StepLimits) -> PoseInSupport:
    """The first clear pose along ``path(t)``, ``t`` in [0, 1], ``path(1)`` clear.

    The separation need not be monotone along the path: bisection keeps a clear upper
    end, so it ends on a clear pose next to where the path becomes clear.
    """
    lo, hi = 0.0, 1.0
    while hi - lo > _BISECTION_TOLERANCE:
        mid = 0.5 * (lo + hi)
        if _separation_in_support_m(path(mid), limits) >= limits.sole_clearance_m:
            hi = mid
        else:
            lo = mid
    return path(hi)


def _feasible(
    make: PoseMaker, yaw_out_rad: float, lateral: float, yaw_first: bool, limits: StepLimits
) -> tuple[PoseInSupport, tuple[ClipReason, ...]]:
    """Clip a landing to the yaw bound, the reach box and the sole clearance.

    Args:
        make: The landing as a function of (yaw out, lateral parameter).
        yaw_out_rad: Yaw asked for, positive opening.
        lateral: Lateral parameter asked for (sy, or the support-frame lateral).
        yaw_first: Give up yaw before widening (closing steps, desired landings);
            otherwise widen first (opening steps, whose rear inner corner swings in).
        limits: The bounds.

    Returns:
        The feasible pose and the rules that changed it.
    """
    reasons: list[ClipReason] = []
    yaw = min(max(yaw_out_rad, -limits.stheta_max_rad), limits.stheta_max_rad)
    if abs(yaw - yaw_out_rad) > _ROUND_OFF_RAD:
        reasons.append(ClipReason.YAW_PER_STEP)
    asked = make(yaw, lateral)
    pose = _in_reach(asked, limits)
    moved_m = abs(pose.forward_m - asked.forward_m) + abs(pose.lateral_out_m - asked.lateral_out_m)
    if moved_m > _ROUND_OFF_M:
        reasons.append(ClipReason.REACH)
    separation_m = _separation_in_support_m(pose, limits)
    if separation_m >= limits.sole_clearance_m - _ROUND_OFF_M:
        return pose, tuple(reasons)
    reasons.append(ClipReason.SOLE_CLEARANCE)

    def turning_less(lat: float) -> Callable[[float], PoseInSupport]:
        return lambda t: _in_reach(make((1.0 - t) * yaw, lat), limits)

    def widening(yaw_out: float, lat_to: float) -> Callable[[float], PoseInSupport]:
        return lambda t: _in_reach(make(yaw_out, lateral + t * (lat_to - lateral)), limits)

    # The last stage ends parallel at the stance width or wider, which StepLimits
    # guarantees to be clear.
    if yaw_first:
        stages = [turning_less(lateral), widening(0.0, max(lateral, limits.stance_width_m))]
    else:
        wide = max(lateral, limits.sy_max_m)
        stages = [widening(yaw, wide), turning_less(wide)]
    for path in stages:
        if _separation_in_support_m(path(1.0), limits) >= limits.sole_clearance_m:
            return _bisect(path, limits), tuple(reasons)
    raise AssertionError("unreachable: parallel soles at the stance width are clear")


def _clipped_step(
    support: Footstep,
    side: Side,
    pose: PoseInSupport,
    reasons: tuple[ClipReason, ...],
    requested: WalkParameters,
    yaw_owed_out_rad: float,
    limits: StepLimits,
) -> ClippedStep:
    step = _from_support(support, side, pose)
    if not reasons:
        return ClippedStep(step, None)
    cap = limits.stheta_max_rad
    deficit_out = min(max(yaw_owed_out_rad - pose.yaw_out_rad, -cap), cap)
    applied = _as_walk_parameters(pose, side)
    return ClippedStep(step, StepClip(reasons, requested, applied, _sign(side) * deficit_out))


def next_footstep_clipped(
    support: Footstep,
    params: WalkParameters,
    limits: StepLimits,
    *,
    yaw_deficit_rad: float = 0.0,
) -> ClippedStep:
    """Where the swing foot lands, clipped to what one step can do, and what was clipped.

    The step asked for is the book's (module docstring) with the heading
    :math:`\\theta_n = \\theta_{n-1} + s_\\theta + \\delta`, where :math:`s_\\theta` is
    clipped to the yaw bound and :math:`\\delta` is the yaw deficit of the previous
    step. It is then clipped to the yaw bound, the reach box and the sole clearance;
    a closing step gives up yaw first, an opening step widens first.

    Args:
        support: The foot on the floor during this step.
        params: The step's walk parameters. A stop step lands parallel to the support
            at the stance width (its sx, sy, stheta are ignored; it drops the deficit).
        limits: Reach, yaw bound, sole size and clearance; stance width for stops.
        yaw_deficit_rad: Turn owed by earlier steps (:attr:`ClippedStep.yaw_deficit_rad`
            of the previous step), rad, about +z.

    Returns:
        The landing footstep of the other foot and its clip record (``None`` when the
        step is exactly the one asked for).

    Raises:
        WalkParameterError: If a walk parameter or the deficit is NaN or infinite.
    """
    swing = other_side(support.side)
    if params.stop:
        stop = PoseInSupport(0.0, limits.stance_width_m, 0.0)
        return ClippedStep(_from_support(support, swing, stop), None)
    check_finite(params)
    if not math.isfinite(yaw_deficit_rad):
        raise WalkParameterError(f"yaw deficit must be finite, got {yaw_deficit_rad}")
    reasons: tuple[ClipReason, ...] = ()
    bound = limits.stheta_max_rad
    stheta = min(max(params.stheta_rad, -bound), bound)
    if abs(stheta - params.stheta_rad) > _ROUND_OFF_RAD:
        reasons = (ClipReason.YAW_PER_STEP,)  # the excess is dropped, not owed
    yaw_out = _sign(swing) * (stheta + yaw_deficit_rad)
    sx = params.sx_m

    def make(yaw_out_rad: float, sy_m: float) -> PoseInSupport:
        return _book_pose(sx, sy_m, yaw_out_rad)

    pose, more = _feasible(make, yaw_out, params.sy_m, yaw_out <= 0.0, limits)
    reasons += tuple(r for r in more if r not in reasons)
    return _clipped_step(support, swing, pose, reasons, params, yaw_out, limits)


def next_footstep(
    support: Footstep,
    params: WalkParameters,
    limits: StepLimits,
    *,
    yaw_deficit_rad: float = 0.0,
) -> Footstep:
    """Where the swing foot lands: :func:`next_footstep_clipped` without the record.

    Args:
        support: The foot on the floor during this step.
        params: The step's walk parameters.
        limits: Reach limits; also gives the stance width for a stopping step.
        yaw_deficit_rad: Turn owed by earlier steps, rad.

    Returns:
        The landing footstep of the other foot, always feasible.
    """
    return next_footstep_clipped(support, params, limits, yaw_deficit_rad=yaw_deficit_rad).step


def clip_footstep(support: Footstep, desired: Footstep, limits: StepLimits) -> ClippedStep:
    """The feasible landing nearest to ``desired``: yaw given up first, then width.

    For landings chosen by something other than the joystick, such as a capture-point
    step adjustment, where the position matters more than the yaw. The sole centre is
    clipped to the reach box; if the soles are then too close, the landing turns
    towards parallel at that place, and if parallel is not enough it moves out to the
    stance width.

    Args:
        support: The foot on the floor.
        desired: The landing asked for; its side must be the other foot.
        limits: The bounds.

    Returns:
        The feasible landing and its clip record; the record's ``yaw_deficit_rad`` is
        the desired yaw the step could not take.

    Raises:
        WalkParameterError: If ``desired`` is the support foot's side or not finite.
    """
    if desired.side == support.side:
        raise WalkParameterError(f"a {support.side} support foot cannot land the same foot")
    if not all(math.isfinite(v) for v in (desired.x_m, desired.y_m, desired.yaw_rad)):
        raise WalkParameterError(f"desired landing must be finite, got {desired}")
    asked = pose_in_support(support, desired)
    forward = asked.forward_m

    def make(yaw_out_rad: float, lateral_out_m: float) -> PoseInSupport:
        return PoseInSupport(forward, lateral_out_m, yaw_out_rad)

    pose, reasons = _feasible(make, asked.yaw_out_rad, asked.lateral_out_m, True, limits)
    if not reasons:
        return ClippedStep(desired, None)  # as given, not rebuilt through the frame
    requested = _as_walk_parameters(asked, desired.side)
    return _clipped_step(support, desired.side, pose, reasons, requested, asked.yaw_out_rad, limits)


def offset_footstep(
    support: Footstep, step: Footstep, offset_xy: np.ndarray, limits: StepLimits
) -> ClippedStep:
    """A planned landing moved by a world-frame offset, then made feasible.

    Args:
        support: The foot on the floor.
        step: The planned landing.
        offset_xy: World-frame displacement of the landing, m, shape (2,).
        limits: The bounds.

    Returns:
        :func:`clip_footstep` of the moved landing.
    """
    dx, dy = (float(v) for v in np.asarray(offset_xy, dtype=float))
    moved = Footstep(step.side, step.x_m + dx, step.y_m + dy, step.yaw_rad)
    return clip_footstep(support, moved, limits)


def plan_footsteps_clipped(
    support: Footstep,
    params: list[WalkParameters],
    limits: StepLimits,
    *,
    yaw_deficit_rad: float = 0.0,
) -> FootstepPlan:
    """Chain :func:`next_footstep_clipped`, feet alternating, handing on the yaw deficit.

    Args:
        support: The support foot of the first step.
        params: One entry per step.
        limits: The bounds.
        yaw_deficit_rad: Turn owed before the first step, rad.

    Returns:
        The landings, one clip record (or ``None``) per step, and the deficit left.
    """
    steps: list[Footstep] = []
    clips: list[StepClip | None] = []
    deficit = yaw_deficit_rad
    for p in params:
        clipped = next_footstep_clipped(support, p, limits, yaw_deficit_rad=deficit)
        support, deficit = clipped.step, clipped.yaw_deficit_rad
        steps.append(clipped.step)
        clips.append(clipped.clip)
    return FootstepPlan(steps, clips, deficit)


def plan_footsteps(
    support: Footstep, params: list[WalkParameters], limits: StepLimits
) -> list[Footstep]:
    """The landings of :func:`plan_footsteps_clipped`.

    Args:
        support: The support foot of the first step.
        params: One entry per step.
        limits: Reach limits.

    Returns:
        The landing footsteps, one per entry of ``params``.
    """
    return plan_footsteps_clipped(support, params, limits).steps


def stance_footsteps(
    x_m: float = 0.0, y_m: float = 0.0, yaw_rad: float = 0.0, width_m: float = 0.16
) -> tuple[Footstep, Footstep]:
    """The two feet side by side around a point: (left, right)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    h = 0.5 * width_m
    left = Footstep("left", x_m - s * h, y_m + c * h, yaw_rad)
    right = Footstep("right", x_m + s * h, y_m - c * h, yaw_rad)
    return left, right
