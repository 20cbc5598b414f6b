"""The stabilizer's interface: what it receives every control period, what it returns.

A stabilizer closes the loop on the measured state. Every control period, after the
measurement and the regeneration and before the IK, the loop calls
:meth:`StabilizerComponent.update` with one :class:`StabilizerInput` and applies the
:class:`StabilizerOutput` it returns:

* ``ankle_offsets[side]`` (pitch, roll), rad, are added to that leg's ankle joint
  references after the IK (a positive pitch pushes the toe down, moving the CoP
  forward; a positive roll lifts the sole's +y edge, moving the CoP to -y);
* ``height_offsets[side]``, m, raise that sole's IK target;
* ``zmp_command``, m, world, is logged (``/walker/state``'s ``zmp_command``) and scored;
  the loop does nothing else with it.

Frames and units: every point is in the world frame, in metres, on the ground plane
(x forward at the start, y to the left, z up); forces in newtons; angles in radians.

Call order, which a stabilizer may rely on:

1. it is built once per simulation, by its factory (below), after the walk is resolved
   on the model (the CoM height and gravity are known: :class:`StabilizerContext`);
2. :meth:`~StabilizerComponent.reset` is called before the first period and at every
   reset of the simulation (the robot back at its ``home`` keyframe);
3. :meth:`~StabilizerComponent.update` is called exactly once per control period, in
   time order, ``inputs.dt_s`` apart, from ``t_s = 0``, whatever the support phase
   (both feet may be in the air after a fall or a hard push).

A stabilizer does not see MuJoCo: it gets measurements and returns offsets, so that it
is unit-testable with numbers.

**The factory** (what the entry point of group ``walker.stabilizers`` names) is called
as ``factory(params, context)`` and returns a :class:`StabilizerComponent`, or ``None``
for the open loop (``none``). A class whose ``__init__(self, params, context)`` takes
those is a factory. Its own parameters: give the factory a ``Params`` attribute, a
frozen dataclass with defaults; the scenario's ``[stabilizer.<kind>]`` table is read into
it (each key a field; a float, int, bool or str, typed by the field's annotation; its
``__post_init__`` validates them, raising :class:`~walker.errors.FieldError` for a keyed
message) and passed as ``params``. Without ``Params`` the kind takes no parameters and
``params`` is ``None``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from walker.components.settings import StabilizerGains
from walker.planning.footsteps import Side
from walker.planning.support import SupportPhase


@dataclass(frozen=True)
class FootInput:
    """What the stabilizer needs of one foot.

    Attributes:
        in_contact: The foot measures a normal force above the contact threshold.
        normal_force_n: Its measured normal force f_z, N.
        cop_world_xy: Its measured CoP, shape (2,), m; NaN without contact.
        sole_yaw_rad: The planned heading of its sole, in which the CoP error is
            resolved into ankle pitch and roll.
    """

    in_contact: bool
    normal_force_n: float
    cop_world_xy: np.ndarray
    sole_yaw_rad: float


@dataclass(frozen=True)
class StabilizerContext:
    """What a stabilizer knows when it is built.

    Attributes:
        dt_s: The control period, s.
        omega_1_s: The pendulum frequency :math:`\\omega = \\sqrt{g / z_c}`, 1/s.
        com_height_m: The cart height z_c, m.
        gravity_m_s2: Gravity, m/s².
        mass_kg: The robot's total mass, kg.
        sole_size_m: The sole's (length, width), m.
        gains: The scenario's ``[stabilizer]`` table (walker's gains and the loop's
            switches); walker's own stabilizer takes its gains from it.
    """

    dt_s: float
    omega_1_s: float
    com_height_m: float
    gravity_m_s2: float
    mass_kg: float
    sole_size_m: tuple[float, float]
    gains: StabilizerGains


@dataclass(frozen=True)
class StabilizerInput:
    """One control period's measurements and plan, at the period's start.

    Attributes:
        t_s: Time, s.
        dt_s: The control period, s.
        support: The planned support phase now.
        zmp_planned_xy: The plan's ZMP now, shape (2,), m.
        zmp_measured_xy: The measured ZMP of both feet (contact forces), shape (2,), m;
            ``None`` when no foot touches the floor.
        dcm_error_xy: :math:`\\xi_{meas} - \\xi_{ref}` with :math:`\\xi = c + \\dot c /
            \\omega`, shape (2,), m.
        p_world_com: Measured CoM, shape (3,), m.
        v_world_com: Measured CoM velocity, shape (3,), m/s.
        p_world_com_planned: The CoM the IK was sent last period, shape (3,), m.
        support_polygon_xy: The planned support polygon (counter-clockwise), shape
            (K, 2), m.
        feet: Per side (``"left"``, ``"right"``), the foot's measurement.
        desired_force_n: Per side, the normal force the plan puts on the foot, N.
    """

    t_s: float
    dt_s: float
    support: SupportPhase
    zmp_planned_xy: np.ndarray
    zmp_measured_xy: np.ndarray | None
    dcm_error_xy: np.ndarray
    p_world_com: np.ndarray
    v_world_com: np.ndarray
    p_world_com_planned: np.ndarray
    support_polygon_xy: np.ndarray
    feet: Mapping[Side, FootInput]
    desired_force_n: Mapping[Side, float]


@dataclass(frozen=True)
class StabilizerOutput:
    """What the stabilizer commands this control period.

    Attributes:
        zmp_command: The ZMP it aims at, p_cmd, shape (2,), m, world (logged).
        dcm_error: xi_meas - xi_ref, shape (2,), m (logged).
        ankle_offsets: Per side, (pitch, roll) added to the ankle references, rad.
        height_offsets: Per side, added to the sole target's height, m (>= 0 keeps
            the swing from landing early).
    """

    zmp_command: np.ndarray
    dcm_error: np.ndarray
    ankle_offsets: dict[str, np.ndarray]
    height_offsets: dict[str, float]


@runtime_checkable
class StabilizerComponent(Protocol):
    """A stabilizer: measurements in, joint and sole offsets out, every period."""

    def reset(self) -> None:
        """Forget every state: the robot stands at its ``home`` keyframe again."""

    def update(self, inputs: StabilizerInput) -> StabilizerOutput:
        """One control period (see the module's call order)."""
        ...


def open_loop(params: Any, context: StabilizerContext) -> None:
    """The ``none`` stabilizer: no component; the loop replays the pattern open loop."""
    return None
