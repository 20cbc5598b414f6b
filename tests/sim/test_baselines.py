"""Every scenario, closed and open loop, against its committed baseline figures.

The baselines live in ``tests/baselines/baselines.json``; ``make baselines`` rewrites
them. Tolerance rule (``tests/baselines/__init__.py``, :func:`compare`):

* ZMP errors and F/T error: ``value <= max(1.3 * base, base + 2 mm)`` (upper bound only);
* ZMP margin: ``value >= base - max(0.3 * |base|, 2 mm)`` (lower bound only);
* distance: within 5 % of the baseline (at least 5 mm); heading (final pelvis yaw from
  the log): within max(5 %, 3 deg);
* fell and end reason: equal.

The runs are shared with ``test_scenarios.py`` through the per-process cache of
:func:`baselines.run`: each scenario runs once closed loop and once open loop. The short
set (all but ``stroll``) takes about 35 s on one core; ``stroll`` (60 s simulated) is
checked under the soak marker.
"""

from __future__ import annotations

import pytest
from baselines import LONG, SETTINGS, SHORT, compare, load, run

pytestmark = pytest.mark.sim

BASELINES = load()
CASES = [
    pytest.param(name, setting, marks=[pytest.mark.soak] if name in LONG else [])
    for name in (*SHORT, *LONG)
    for setting in SETTINGS
]


def test_every_shipped_scenario_has_a_baseline() -> None:
    missing = [
        f"{name}/{setting}"
        for name in (*SHORT, *LONG)
        for setting in SETTINGS
        if setting not in BASELINES.get(name, {})
    ]
    assert not missing, f"no baseline for {missing}: run `make baselines` and commit the diff"


@pytest.mark.parametrize(("name", "setting"), CASES)
def test_run_stays_within_its_baseline(name: str, setting: str, robot) -> None:
    base = BASELINES.get(name, {}).get(setting)
    if base is None:
        pytest.fail(f"{name}/{setting}: no baseline; run `make baselines` and commit the diff")
    _, figures = run(name, SETTINGS[setting], robot)
    failures = compare(figures, base)
    assert not failures, f"{name} (stabilizer {setting}): " + "; ".join(failures)
