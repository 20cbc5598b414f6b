"""The ``walker`` command line.

Subcommands:

* ``walker run SCENARIO``: simulate a scenario in closed loop, log it to MCAP and check
  its expectations;
* ``walker plan SCENARIO``: generate the scenario's walking pattern offline (no
  physics), with the multi-body correction, and report its timings; ``--generator
  both`` compares the cart-table and the book's LIP generator, ``--book`` walks with the
  book's example parameters;
* ``walker report LOG``: recompute a run's metrics (and a figure) from its log;
* ``walker sweep SWEEP``: run a grid or a random campaign of scenarios in parallel
  (a process pool or Ray) into one Parquet table and a summary;
* ``walker drive [SCENARIO]``: walk the robot live in the MuJoCo viewer from the
  keyboard or a gamepad, logged, and recorded as a scenario with ``--record``;
* ``walker components``: the installed stabilizers, pattern generators and push
  recoveries (walker's own and those of other packages), and where each comes from.

Exit codes: 0 passed, 1 an expectation failed, the robot fell or the physics diverged,
2 bad input (one line ``walker: error: <message>`` on stderr; ``--debug`` adds the
traceback), 3 an internal error (an unexpected exception, a bug: one line
``walker: internal error: <message>``; the run's log is still closed), 130 after
SIGINT, 143 after SIGTERM. ``walker report`` exits 0 whatever the run's verdict (it
prints it). When the reader of stdout goes away (``walker report LOG | head -1``) the
command ends quietly with 0.

Heavy modules (MuJoCo, matplotlib) are imported inside the subcommands, so that
``--help`` and ``--version`` are instant and ``MUJOCO_GL`` can still be chosen before
MuJoCo loads.

The package: :mod:`.main` (the entry point and its exit codes), :mod:`.parser` (the
arguments), one module per subcommand's handler (:mod:`.run`, :mod:`.plan`,
:mod:`.report`, :mod:`.drive`, :mod:`.bench`, :mod:`.sweep`, :mod:`.components`), and
:mod:`.output` (JSON and tables) and :mod:`.mujoco_import` beside them.
"""

from walker.cli.main import main
from walker.cli.parser import build_parser

__all__ = ["build_parser", "main"]
