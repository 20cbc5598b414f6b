"""Walking configuration: one frozen dataclass, units in the field names."""

from __future__ import annotations

import math
from dataclasses import dataclass

from walker.errors import ConfigError

GRAVITY_M_S2 = 9.81
GENERATORS = ("cart_table", "lip")
"""Pattern generators: the cart-table (ZMP-based) one and the book's 3D-LIP one."""


@dataclass(frozen=True)
class WalkConfig:
    """Timing and geometry of the walk.

    Attributes:
        com_height_m: Cart height z_c of the cart-table model (the CoM height).
        single_support_s: T_sup, single-support duration of one step.
        double_support_s: T_dbl, double-support duration of one step.
        initial_double_support_s: Double support before the first step, in which the
            ZMP shifts from between the feet onto the first support foot.
        step_height_m: Swing-foot clearance at mid-swing.
        dt_s: Sampling period of the pattern (the control period).
        tail_s: Double support held at the end of each horizon, ZMP between the feet.
        stop_transition_s: Double support in which the ZMP moves to between the feet
            after the last step of a horizon (and when standing).
        gravity_m_s2: Gravity.
        generator: Pattern generator, ``"cart_table"`` (Nishiwaki's tridiagonal solve,
            with the multi-body correction) or ``"lip"`` (the book's 3D linear inverted
            pendulum with walk primitives and modified foot placement, uncorrected).
        lip_weight_position: Weight a of the squared end-position error in the LIP's
            foot-placement cost :math:`a(x_d - x_f)^2 + b(\\dot x_d - \\dot x_f)^2`, 1/m².
        lip_weight_velocity: Weight b of the squared end-velocity error, s²/m².
    """

    com_height_m: float = 0.74
    single_support_s: float = 0.7
    double_support_s: float = 0.1
    initial_double_support_s: float = 1.0
    step_height_m: float = 0.05
    dt_s: float = 0.005
    tail_s: float = 0.8
    stop_transition_s: float = 0.5
    gravity_m_s2: float = GRAVITY_M_S2
    generator: str = "cart_table"
    lip_weight_position: float = 10.0
    lip_weight_velocity: float = 1.0

    def __post_init__(self) -> None:
        for name in (
            "com_height_m",
            "single_support_s",
            "double_support_s",
            "initial_double_support_s",
            "step_height_m",
            "dt_s",
            "tail_s",
            "stop_transition_s",
            "gravity_m_s2",
        ):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ConfigError(
                    f"WalkConfig.{name} must be a positive finite number, got {value!r}"
                )
        if self.double_support_s >= self.single_support_s:
            raise ConfigError(
                f"WalkConfig.double_support_s ({self.double_support_s} s) must be shorter than "
                f"single_support_s ({self.single_support_s} s)"
            )
        for name in ("single_support_s", "double_support_s", "initial_double_support_s"):
            ratio = getattr(self, name) / self.dt_s
            if abs(ratio - round(ratio)) > 1e-6:
                raise ConfigError(f"WalkConfig.{name} must be a multiple of dt_s = {self.dt_s} s")
        if self.generator not in GENERATORS:
            raise ConfigError(
                f"WalkConfig.generator must be one of {', '.join(GENERATORS)}, "
                f"got {self.generator!r}"
            )
        for name in ("lip_weight_position", "lip_weight_velocity"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ConfigError(
                    f"WalkConfig.{name} must be a non-negative finite number, got {value!r}"
                )
        if self.lip_weight_position + self.lip_weight_velocity <= 0:
            raise ConfigError(
                "WalkConfig.lip_weight_position and lip_weight_velocity must not both be zero"
            )

    @property
    def omega(self) -> float:
        """Pendulum natural frequency :math:`\\omega = \\sqrt{g / z_c}` in 1/s."""
        return math.sqrt(self.gravity_m_s2 / self.com_height_m)

    @property
    def step_s(self) -> float:
        """One step cycle, T_sup + T_dbl."""
        return self.single_support_s + self.double_support_s

    def samples(self, duration_s: float) -> int:
        """Number of whole samples of ``dt_s`` in ``duration_s``."""
        return int(round(duration_s / self.dt_s))
