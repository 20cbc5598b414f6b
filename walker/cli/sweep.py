"""``walker sweep SWEEP``: many cases of a scenario in parallel (:mod:`walker.frontends.sweep`)."""

from __future__ import annotations

import argparse

from walker.cli.mujoco_import import import_mujoco


def cmd_sweep(args: argparse.Namespace) -> int:
    import_mujoco()
    from walker.frontends.sweep import main_sweep

    return main_sweep(args)
