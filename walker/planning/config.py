"""Walking configuration: one frozen dataclass, units in the field names.

:class:`WalkConfig` is the one vocabulary of the walk: the scenario's ``[walk]`` table,
the gym env, the bench and the tests all build it, with the defaults given here. Two
values come from the model when a run starts (:meth:`WalkConfig.for_model`): the cart
height, when the scenario leaves it to the ``home`` keyframe, and gravity.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from walker.planning.footsteps import Side
from walker.validation import check_range, require

DEFAULT_GRAVITY_M_S2 = 9.81
"""MuJoCo's default gravity (a model without ``<option gravity>`` has it); used only
where no model gives one (pure planning, tests)."""
GENERATORS = ("cart_table", "lip")
"""walker's own pattern generators: the cart-table (ZMP-based) one and the book's 3D-LIP
one (:data:`walker.components.registry.GENERATORS` lists every installed one; a
scenario's name is checked against it when the file is read)."""
VERTICAL_ENDS_MAX_ACCEL_M_S2 = 100.0
"""Highest peak vertical acceleration of a swing's straight rise or descent
(``landing_height_m`` over ``liftoff_s`` or ``landing_s``), m/s^2."""
COM_HEIGHT_BAND_M = (0.60, 0.76)
"""Cart heights the HRP-2L-like model walks at: below 0.60 m the knees fold past their
range; at 0.77 m the swing leg stretches straight (IK error 0.4 m, a fall). Scenarios
are held to it (planning alone, as
in the book's example at 0.8 m, is not)."""


@dataclass(frozen=True)
class WalkConfig:
    """Timing and geometry of the walk.

    Attributes:
        single_support_s: T_sup, single-support duration of one step.
        double_support_s: T_dbl, double-support duration of one step.
        initial_double_support_s: Double support before the first step, in which the
            ZMP shifts from between the feet onto the first support foot.
        step_height_m: Swing-foot clearance at mid-swing.
        landing_height_m: For ground the plan may not know: the swing sole rises
            straight up to this height, travels, and comes straight down from it
            (:class:`~walker.planning.swing.VerticalEnds`), so that it meets a hidden
            step up to this high over its landing, with no horizontal speed; 0 (the
            default) for the plain profile.
        liftoff_s: With ``landing_height_m``, how long the sole rises straight, s.
        landing_s: With ``landing_height_m``, how long it comes straight down, s.
        com_height_m: Cart height z_c of the cart-table model (the CoM height), or
            ``None`` for the model's home CoM height (resolved by :meth:`for_model`).
        height_transition_s: When z_c differs from the home CoM height, the robot
            stands for this long at the start while its CoM moves smoothly (a quintic,
            zero velocity and acceleration at both ends) from the home height to z_c;
            commands wait until it is there.
        first_swing: The foot that swings first after standing.
        max_steps: Stop after this many steps (a stop step, then standing); ``None``
            for no limit.
        dt_s: Sampling period of the pattern, which is the control period.
        tail_s: Double support held at the end of each horizon, ZMP between the feet.
        stop_transition_s: Double support in which the ZMP moves to between the feet
            after the last step of a horizon (and when standing).
        gravity_m_s2: Gravity; a run takes the model's (:meth:`for_model`).
        generator: Pattern generator, by its registered name
            (:mod:`walker.components.registry`): walker's own are ``"cart_table"``
            (Nishiwaki's tridiagonal solve, with the multi-body correction) and ``"lip"``
            (the book's 3D linear inverted pendulum with walk primitives and modified
            foot placement, uncorrected).
        generator_params: The generator's own parameters: its ``[walk.<generator>]``
            table read into its factory's ``Params``; ``None`` for none.
        lip_weight_position: Weight a of the squared end-position error in the LIP's
            foot-placement cost :math:`a(x_d - x_f)^2 + b(\\dot x_d - \\dot x_f)^2`, 1/m².
        lip_weight_velocity: Weight b of the squared end-velocity error, s²/m².
    """

    single_support_s: float = 0.7
    double_support_s: float = 0.1
    initial_double_support_s: float = 1.0
    step_height_m: float = 0.05
    landing_height_m: float = 0.0
    liftoff_s: float = 0.07
    landing_s: float = 0.3
    com_height_m: float | None = None
    height_transition_s: float = 1.0
    first_swing: Side = "left"
    max_steps: int | None = None
    dt_s: float = 0.005
    tail_s: float = 0.8
    stop_transition_s: float = 0.5
    gravity_m_s2: float = DEFAULT_GRAVITY_M_S2
    generator: str = "cart_table"
    lip_weight_position: float = 10.0
    lip_weight_velocity: float = 1.0
    generator_params: Any = None

    def __post_init__(self) -> None:
        if self.com_height_m is not None:
            check_range("com_height_m", self.com_height_m, 0.0, low_open=True, unit="m")
        check_range("single_support_s", self.single_support_s, 0.0, 2.0, low_open=True, unit="s")
        check_range("double_support_s", self.double_support_s, 0.0, 1.0, low_open=True, unit="s")
        require(
            self.double_support_s < self.single_support_s,
            "double_support_s",
            f"got {self.double_support_s:g} s; must be shorter than single_support_s "
            f"= {self.single_support_s:g} s",
        )
        check_range(
            "initial_double_support_s",
            self.initial_double_support_s,
            0.0,
            5.0,
            low_open=True,
            unit="s",
        )
        check_range("step_height_m", self.step_height_m, 0.01, 0.15, unit="m")
        check_range("landing_height_m", self.landing_height_m, 0.0, 0.1, unit="m")
        require(
            self.landing_height_m < self.step_height_m,
            "landing_height_m",
            f"got {self.landing_height_m:g} m; must be below step_height_m "
            f"= {self.step_height_m:g} m",
        )
        for name in ("liftoff_s", "landing_s"):
            check_range(name, getattr(self, name), 0.0, 1.0, low_open=True, unit="s")
            if self.landing_height_m > 0.0:
                # The quintic's peak acceleration, 10/sqrt(3) h / T^2: lifting 40 mm in
                # 35 ms (190 m/s^2) the HRP-2L's swing jolts it over at its first step.
                peak_per_s2 = 10.0 / math.sqrt(3.0) * self.landing_height_m
                accel = peak_per_s2 / getattr(self, name) ** 2
                shortest_s = math.sqrt(peak_per_s2 / VERTICAL_ENDS_MAX_ACCEL_M_S2)
                require(
                    accel <= VERTICAL_ENDS_MAX_ACCEL_M_S2 * (1.0 + 1e-9),
                    name,
                    f"got {getattr(self, name):g} s; rising or landing "
                    f"{self.landing_height_m:g} m that fast peaks at {accel:.0f} m/s^2, "
                    f"above {VERTICAL_ENDS_MAX_ACCEL_M_S2:g}: at least {shortest_s:.3f} s",
                )
        if self.landing_height_m > 0.0:
            require(
                self.liftoff_s + self.landing_s <= 0.6 * self.single_support_s + 1e-9,
                "landing_s",
                f"liftoff_s + landing_s = {self.liftoff_s + self.landing_s:g} s; must leave "
                f"the travel at least 0.4 of single_support_s = {self.single_support_s:g} s",
            )
        require(
            self.first_swing in ("left", "right"),
            "first_swing",
            f"got {self.first_swing!r}; allowed 'left' or 'right'",
        )
        if self.max_steps is not None:
            require(self.max_steps >= 0, "max_steps", f"got {self.max_steps}; allowed >= 0")
        check_range("height_transition_s", self.height_transition_s, 0.0, 5.0, unit="s")
        for name in ("dt_s", "tail_s", "stop_transition_s", "gravity_m_s2"):
            check_range(name, getattr(self, name), 0.0, low_open=True)
        require(
            isinstance(self.generator, str) and bool(self.generator),
            "generator",
            "must name a pattern generator",
        )
        for name in ("lip_weight_position", "lip_weight_velocity"):
            check_range(name, getattr(self, name), 0.0)
        require(
            self.lip_weight_position + self.lip_weight_velocity > 0,
            "lip_weight_position",
            "the LIP weights a and b must not both be zero",
        )
        for name in ("single_support_s", "double_support_s", "initial_double_support_s"):
            ratio = getattr(self, name) / self.dt_s
            require(
                abs(ratio - round(ratio)) <= 1e-6,
                name,
                f"got {getattr(self, name):g} s; must be a multiple of dt_s = {self.dt_s:g} s",
            )

    def for_model(self, home_com_height_m: float, gravity_m_s2: float) -> WalkConfig:
        """The configuration a run uses on a model.

        Args:
            home_com_height_m: The model's CoM height at its ``home`` keyframe, m; it
                replaces a ``None`` cart height.
            gravity_m_s2: The model's gravity (``-model.opt.gravity[2]``).
        """
        height = self.com_height_m if self.com_height_m is not None else home_com_height_m
        return dataclasses.replace(self, com_height_m=height, gravity_m_s2=gravity_m_s2)

    @property
    def z_c_m(self) -> float:
        """The cart height z_c, m.

        Raises:
            ValueError: The height is still ``None`` (call :meth:`for_model` first).
        """
        if self.com_height_m is None:
            raise ValueError("WalkConfig.com_height_m is None: resolve it with for_model()")
        return self.com_height_m

    @property
    def omega(self) -> float:
        """Pendulum natural frequency :math:`\\omega = \\sqrt{g / z_c}` in 1/s."""
        return math.sqrt(self.gravity_m_s2 / self.z_c_m)

    @property
    def step_s(self) -> float:
        """One step cycle, T_sup + T_dbl."""
        return self.single_support_s + self.double_support_s

    def samples(self, duration_s: float) -> int:
        """Number of whole samples of ``dt_s`` in ``duration_s``."""
        return int(round(duration_s / self.dt_s))
