"""``walker bench``: the performance figures (:mod:`walker.frontends.bench`)."""

from __future__ import annotations

import argparse

from walker.cli.mujoco_import import import_mujoco


def cmd_bench(args: argparse.Namespace) -> int:
    import_mujoco()
    from walker.frontends.bench import main_bench

    return main_bench(args)
