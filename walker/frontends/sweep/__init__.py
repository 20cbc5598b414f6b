"""``walker sweep``: many runs of one scenario family, in parallel, scored in one table.

A sweep file (TOML, see ``scenarios/sweeps/`` and ``scenarios/README.md``) names a base
scenario (``base = "../push_forward.toml"``, relative to the sweep file, or an inline
``[base]`` table), fixed overrides (``[set]``), grid axes (``[[axis]]``, each a dotted
key and its values) and optionally a ``[random_joystick]`` table. The cases are the
Cartesian product of the axes (the first axis outermost) times the random runs.

Every case is a complete scenario TOML text, built in the parent process; its seed is
``SeedSequence([sweep seed, case index]).generate_state(1)[0]``, so the text, and with
it the result, does not depend on the number of workers or the backend. A worker (a
process of a ``ProcessPoolExecutor``, or a Ray task) parses the text, loads the model
once per process, and calls :func:`~walker.frontends.run.run_scenario`.

Outputs in the out directory: ``rows.jsonl`` (the journal, one row per finished case,
appended as cases finish, so an interrupted sweep keeps its rows and ``--resume``
skips them), ``rows.parquet`` (the same rows, sorted by case, as a typed columnar
table that pandas, polars and pyarrow read directly), ``summary.json`` and
``summary.png``.

SIGINT or SIGTERM to the sweep process stops the sweep and every process it started:
the queued cases are dropped, the running ones end at their next control period (their
rows are not kept), the workers are gone within :data:`STOP_TIMEOUT_S`, a local Ray
cluster is shut down, and the exit code is 130 or 143. A worker whose sweep died
without a word (SIGKILL) stops itself.

The package: :mod:`.file` (the sweep file, its cases) over :mod:`.keys` (dotted keys),
:mod:`.cases` (one case into its row), :mod:`.workers` (process pool, Ray, signals),
:mod:`.journal`, :mod:`.parquet`, :mod:`.summary` and :mod:`.figure` (the outputs),
:mod:`.runner` (:func:`run_sweep`) and :mod:`.main` (the command).
"""

from walker.frontends.sweep.cases import (
    METRIC_COLUMNS,
    TIMING_COLUMNS,
    run_case,
)
from walker.frontends.sweep.figure import (
    plot_summary,
)
from walker.frontends.sweep.file import (
    Case,
    Sweep,
    case_seed,
    export_case,
    load_sweep,
)
from walker.frontends.sweep.journal import (
    read_journal,
)
from walker.frontends.sweep.keys import (
    DIRECTION,
    IMPULSE,
    apply_overrides,
)
from walker.frontends.sweep.main import (
    main_sweep,
)
from walker.frontends.sweep.parquet import (
    write_parquet,
)
from walker.frontends.sweep.runner import (
    run_sweep,
)
from walker.frontends.sweep.summary import (
    push_tolerance,
    random_summary,
    summarize,
)
from walker.frontends.sweep.workers import (
    STOP_TIMEOUT_S,
)

__all__ = [
    "Case",
    "DIRECTION",
    "IMPULSE",
    "METRIC_COLUMNS",
    "STOP_TIMEOUT_S",
    "Sweep",
    "TIMING_COLUMNS",
    "apply_overrides",
    "case_seed",
    "export_case",
    "load_sweep",
    "main_sweep",
    "plot_summary",
    "push_tolerance",
    "random_summary",
    "read_journal",
    "run_case",
    "run_sweep",
    "summarize",
    "write_parquet",
]
