"""A moved swing that meets the floor early under a sagittal push stops descending.

A push forward tips the robot over its support sole's toe (backward, over its heel),
and the tilt lowers the swing foot in front of (behind) it: the sole the push recovery
hurries to its new landing strikes the floor before its touchdown while its height
profile is still coming down. On the HRP-2L, 42 N s forward at mid single support
lands the swing sole 80 ms early at 0.6 m/s down and 1.9 m/s forward; as the profile
goes on descending, the leg, planted ahead of the body, is driven into the floor and
vaults the body over it (the CoM rises 6 cm, the other foot leaves the floor) and the
robot falls. A swing that touches down early is stopped where it touched instead:

1. at the early touchdown (the F/T detector's, :mod:`walker.control.touchdown`) of a
   swing the push recovery has moved and the plan still has in the air, when the DCM
   error points along the support sole's heading more than across it, the swing
   target's height is held at least at the plan's height in the period before the
   touchdown was seen, :math:`z_h`, until the step lands (the loop's regeneration).
   The servos are sent the targets 20 ms ahead (``reference_lead_samples``), so this
   also draws the leg back by the profile's last 20 ms of descent;
2. from the landing on, the hold's excess over the landed target decays with the time
   constant :data:`RELEASE_S`.

Sideways it is left alone: there the swing foot is lowered by the body's roll over the
support sole's edge, that early touchdown is what lands the step in time, and the
leg's last extension pushes the body back towards the support foot. Held there too,
the push table's 44 N s towards the swing foot fell at four of five push instants
(README, "Push recovery"). The loop builds a hold on the flat floor only: on terrain
the ground adaptation (hidden ground) or the known terrain's lift sets the swing's
height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from walker.errors import ConfigError
from walker.planning.footsteps import Side

RELEASE_S = 0.03
"""Time constant with which a hold's excess decays once its step has landed, s (0.015
and 0.05 s gave the same push tolerances within a grid step)."""
_FORGET_AFTER = 20.0
"""A release older than this many time constants (its excess below 2e-9 of it) is
forgotten at the next regeneration."""


@dataclass(frozen=True)
class _Hold:
    """One held swing: its side, the height held and, once landed, the excess then."""

    side: Side
    z_m: float
    t_landed_s: float | None = None
    excess_m: float = 0.0


def sagittal(dcm_error_xy: np.ndarray, support_yaw_rad: float) -> bool:
    """Whether the DCM error points along the support sole's heading more than across
    it (``|e_x'| > |e_y'|`` in the sole's frame)."""
    c, s = math.cos(support_yaw_rad), math.sin(support_yaw_rad)
    ex, ey = float(dcm_error_xy[0]), float(dcm_error_xy[1])
    return abs(c * ex + s * ey) > abs(-s * ex + c * ey)


class ContactHold:
    """Holds the height of a moved swing that touched down early in a sagittal push.

    The loop tells it of each early touchdown of a moved swing (:meth:`touched_down`)
    and of each regeneration (:meth:`landed`), and asks it for each sole target's
    height (:meth:`height_m`, a pure query).

    Args:
        release_s: Time constant of the release after landing, s (> 0).

    Raises:
        ConfigError: ``release_s`` is not positive.
    """

    def __init__(self, release_s: float = RELEASE_S) -> None:
        if not release_s > 0.0:
            raise ConfigError(f"the contact hold's release time must be > 0 s, got {release_s}")
        self.release_s = release_s
        self.reset()

    def reset(self) -> None:
        """No hold."""
        self._hold: _Hold | None = None

    @property
    def side(self) -> Side | None:
        """The foot held or being released, ``None`` when none is."""
        return None if self._hold is None else self._hold.side

    def touched_down(
        self, side: Side, z_m: float, dcm_error_xy: np.ndarray, support_yaw_rad: float
    ) -> bool:
        """An early touchdown of a moved swing whose target stood at height ``z_m`` when
        it touched: hold it there when the push is sagittal. Returns whether it is held."""
        if not sagittal(dcm_error_xy, support_yaw_rad):
            return False
        self._hold = _Hold(side, z_m)
        return True

    def landed(self, t_s: float, z_landed_m: float) -> None:
        """A regeneration: the held step has landed. Its release starts at ``t_s`` from
        the excess of the height held over the held foot's target height there,
        ``z_landed_m`` (never below 0); a release long run out is forgotten."""
        hold = self._hold
        if hold is None:
            return
        if hold.t_landed_s is None:
            excess = max(hold.z_m - z_landed_m, 0.0)
            self._hold = _Hold(hold.side, hold.z_m, t_s, excess)
        elif t_s - hold.t_landed_s > _FORGET_AFTER * self.release_s:
            self._hold = None

    def height_m(self, side: Side, t_s: float, z_target_m: float) -> float:
        """``side``'s sole target height at ``t_s``: the planned ``z_target_m``, held (at
        least the height held) or being released (plus the excess, decaying)."""
        hold = self._hold
        if hold is None or hold.side != side:
            return z_target_m
        if hold.t_landed_s is None:
            return max(z_target_m, hold.z_m)
        decay = math.exp(-max(t_s - hold.t_landed_s, 0.0) / self.release_s)
        return z_target_m + hold.excess_m * decay
