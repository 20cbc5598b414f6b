"""Input events to the joystick command (sx, sy, sθ), within the robot's reach.

:class:`DriveControls` keeps the command a drive walks with. Keys step it
(:class:`ControlSettings` gives the increments); the gamepad's sticks set a target
over the whole reach, which the command follows at a limited rate, once per control
period (:meth:`DriveControls.tick`). Both clip to the robot's
:class:`~walker.planning.footsteps.StepLimits` and round to whole quanta (1 cm, 1°),
so a recorded drive holds few, readable commands. A stick maps its deflection
:math:`v \\in [-1, 1]`, after the dead zone :math:`d`,

.. math::

    u = \\operatorname{sign}(v) \\frac{\\max(|v| - d, 0)}{1 - d}, \\qquad
    s = s_0 + u (s_{max} - s_0) \\; (u \\ge 0), \\quad s = s_0 + u (s_0 - s_{min}) \\; (u < 0),

around the neutral value :math:`s_0` (0 for sx and sθ, the stance width for sy), and
the command moves towards :math:`s` by at most ``rate * dt`` per period.

The command is ``None`` (stand, as a scenario before its first command) until the
first walk; a stop is ``WalkParameters(stop=True)``, which closes the feet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from walker.frontends.drive.bindings import Action, Axis, button_action, key_action, stick
from walker.frontends.drive.events import DriveEvent, EventKind
from walker.planning.footsteps import StepLimits, WalkParameters
from walker.validation import check_range


@dataclass(frozen=True)
class ControlSettings:
    """How keys and sticks move the command, and how hard a push is.

    Attributes:
        sx_step_m: sx change of one key press, m.
        sy_step_m: sy change of one key press, m.
        stheta_step_deg: sθ change of one key press, deg.
        dead_zone: Stick deflection read as none, a fraction of full deflection.
        sx_rate_m_s: Fastest change of sx under a stick, m per second.
        sy_rate_m_s: Likewise for sy, m/s.
        stheta_rate_deg_s: Likewise for sθ, deg/s.
        quantum_m: sx and sy are whole multiples of this, m.
        quantum_deg: sθ is a whole multiple of this, deg.
        push_impulse_ns: Impulse of a push key, N s.
        push_duration_s: How long a push lasts, s (its force is impulse / duration).
    """

    sx_step_m: float = 0.05
    sy_step_m: float = 0.02
    stheta_step_deg: float = 5.0
    dead_zone: float = 0.15
    sx_rate_m_s: float = 0.3
    sy_rate_m_s: float = 0.2
    stheta_rate_deg_s: float = 40.0
    quantum_m: float = 0.01
    quantum_deg: float = 1.0
    push_impulse_ns: float = 20.0
    push_duration_s: float = 0.1

    def __post_init__(self) -> None:
        for name in ("sx_step_m", "sy_step_m", "stheta_step_deg", "quantum_m", "quantum_deg"):
            check_range(name, getattr(self, name), 0.0, low_open=True)
        for name in ("sx_rate_m_s", "sy_rate_m_s", "stheta_rate_deg_s"):
            check_range(name, getattr(self, name), 0.0, low_open=True)
        check_range("dead_zone", self.dead_zone, 0.0, 1.0, high_open=True)
        check_range("push_impulse_ns", self.push_impulse_ns, 0.0, 200.0, low_open=True, unit="N s")
        check_range("push_duration_s", self.push_duration_s, 0.0, 2.0, low_open=True, unit="s")

    @property
    def push_force_n(self) -> float:
        """Force of a push, N."""
        return self.push_impulse_ns / self.push_duration_s


def dead_zone(value: float, zone: float) -> float:
    """A stick deflection with its dead zone cut out and the rest rescaled to [-1, 1]."""
    magnitude = min(abs(value), 1.0)
    if magnitude <= zone:
        return 0.0
    return math.copysign((magnitude - zone) / (1.0 - zone), value)


def stick_value(u: float, low: float, neutral: float, high: float) -> float:
    """A deflection ``u`` in [-1, 1] as a value in [low, high] that is ``neutral`` at 0."""
    return neutral + u * (high - neutral) if u >= 0.0 else neutral + u * (neutral - low)


def _quantize(value: float, quantum: float) -> float:
    # Rounded twice: a whole number of quanta, then a short decimal (0.15, not
    # 0.15000000000000002), so the scenario file reads back the very same float.
    return round(round(value / quantum) * quantum, 9) + 0.0


def _toward(value: float, target: float, max_change: float) -> float:
    return value + max(-max_change, min(max_change, target - value))


class DriveControls:
    """The command under the keyboard and the sticks.

    Args:
        limits: The robot's reach (the simulation's ``limits``).
        dt_s: The control period (the stick rate limits are applied per period), s.
        settings: Increments, rates, dead zone and push size.
    """

    def __init__(
        self, limits: StepLimits, dt_s: float, settings: ControlSettings | None = None
    ) -> None:
        self.settings = settings or ControlSettings()
        self.limits = limits
        self.dt_s = dt_s
        s = self.settings
        self.walking = False
        self.started = False
        # Per component: (low, neutral, high) in file units (m, m, deg), the quantum,
        # the stick rate per period.
        self._range = {
            Axis.SX: (limits.sx_min_m, 0.0, limits.sx_max_m),
            Axis.SY: (limits.sy_min_m, limits.stance_width_m, limits.sy_max_m),
            Axis.STHETA: (-math.degrees(limits.stheta_max_rad), 0.0,
                          math.degrees(limits.stheta_max_rad)),
        }  # fmt: skip
        self._quantum = {Axis.SX: s.quantum_m, Axis.SY: s.quantum_m, Axis.STHETA: s.quantum_deg}
        self._rate = {
            Axis.SX: s.sx_rate_m_s * dt_s,
            Axis.SY: s.sy_rate_m_s * dt_s,
            Axis.STHETA: s.stheta_rate_deg_s * dt_s,
        }
        # The stick-driven value before quantizing, and the command's (quantized) value.
        self._raw = {axis: r[1] for axis, r in self._range.items()}
        self._value = {axis: self._clip(axis, r[1]) for axis, r in self._range.items()}
        self._stick = {axis: r[1] for axis, r in self._range.items()}
        self._sticks_active = False

    def _clip(self, axis: Axis, value: float) -> float:
        low, _, high = self._range[axis]
        q = self._quantum[axis]
        # Quantized inside the limits: never a step past the reach from the rounding.
        return _quantize(min(max(value, low), high), q) if low <= high else value

    @property
    def sx_m(self) -> float:
        """The commanded step length, m."""
        return self._value[Axis.SX]

    @property
    def sy_m(self) -> float:
        """The commanded distance between the feet, m."""
        return self._value[Axis.SY]

    @property
    def stheta_deg(self) -> float:
        """The commanded heading change per step, deg."""
        return self._value[Axis.STHETA]

    def command(self) -> WalkParameters | None:
        """The joystick now: ``None`` before the first walk, a stop, or the walk."""
        if not self.started:
            return None
        if not self.walking:
            return WalkParameters(stop=True)
        # As walker.scenario reads a [[command]]: the same floats, the same radians.
        return WalkParameters(
            sx_m=self.sx_m, sy_m=self.sy_m, stheta_rad=math.radians(self.stheta_deg)
        )

    def handle(self, event: DriveEvent) -> Action | None:
        """Apply one event.

        Returns:
            Its action, for the caller to act on those that are not about the command
            (pushes, pause, reset, help); ``None`` for a stick or an unbound input.
        """
        if event.kind is EventKind.AXIS:
            binding = stick(event.code)
            if binding is not None:
                u = binding.sign * dead_zone(event.value, self.settings.dead_zone)
                self._stick[binding.axis] = stick_value(u, *self._range[binding.axis])
                self._sticks_active = True
            return None
        if event.kind is EventKind.BUTTON:
            action = button_action(event.code) if event.value >= 0.5 else None
        else:
            action = key_action(event.code)
        if action is not None:
            self._apply(action)
        return action

    def _apply(self, action: Action) -> None:
        s = self.settings
        steps = {
            Action.SX_UP: (Axis.SX, s.sx_step_m),
            Action.SX_DOWN: (Axis.SX, -s.sx_step_m),
            Action.SY_WIDER: (Axis.SY, s.sy_step_m),
            Action.SY_NARROWER: (Axis.SY, -s.sy_step_m),
            Action.STHETA_LEFT: (Axis.STHETA, s.stheta_step_deg),
            Action.STHETA_RIGHT: (Axis.STHETA, -s.stheta_step_deg),
        }
        if action in steps:
            axis, change = steps[action]
            # A key takes the command back from the sticks until they move again.
            self._sticks_active = False
            self._value[axis] = self._clip(axis, self._value[axis] + change)
            self._raw[axis] = self._value[axis]
        elif action is Action.WALK_TOGGLE:
            self.walking = not self.walking
            self.started = True

    def tick(self) -> None:
        """One control period: the command follows the sticks, rate-limited."""
        if not self._sticks_active:
            return
        for axis, target in self._stick.items():
            self._raw[axis] = _toward(self._raw[axis], target, self._rate[axis])
            self._value[axis] = self._clip(axis, self._raw[axis])

    def reset(self) -> None:
        """Stand, with the neutral command (a reset to standing)."""
        self.walking = False
        self.started = False
        self._sticks_active = False
        for axis, r in self._range.items():
            self._raw[axis] = self._stick[axis] = r[1]
            self._value[axis] = self._clip(axis, r[1])
