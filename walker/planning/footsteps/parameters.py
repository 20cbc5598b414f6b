"""What a step is asked to do and what one step may do: the walk parameters, the reach
limits and rate limits, and the checks of a command against them."""

from __future__ import annotations

import math
from dataclasses import dataclass

from walker.errors import ConfigError, WalkParameterError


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
