"""The loop's replaceable stages, as components chosen by name.

walker's control loop (:mod:`walker.control.simulation`) runs measure, regenerate,
stabilize, IK and actuate every control period. Three of its stages are components,
each a :class:`typing.Protocol` with the typed records it receives and returns:

* the **pattern generator** (:mod:`walker.planning.generator`; walker's own:
  ``cart_table``, ``lip``), chosen by ``[walk] generator = "..."``;
* the **stabilizer** (:mod:`walker.components.stabilizer`; walker's own: ``walker``,
  and ``none``, the open loop), chosen by ``[stabilizer] kind = "..."``;
* the **in-step push recovery** (:mod:`walker.components.push_recovery`; walker's own:
  ``walker``, ``none``), chosen by ``[stabilizer] push_recovery = "..."``.

Names resolve through :mod:`walker.components.registry`: walker's own components and
the entry points that other packages install (``walker.generators``,
``walker.stabilizers``, ``walker.push_recoveries``) go through the same code path.
``walker components`` lists what is installed. ``docs/write-your-own-stabilizer.md``
walks through writing one.

This package imports nothing heavy on import: the interfaces are in its modules.
"""

from walker.components.registry import GENERATORS, PUSH_RECOVERIES, STABILIZERS, Registry

__all__ = ["GENERATORS", "PUSH_RECOVERIES", "STABILIZERS", "Registry"]
