"""``walker components``: the installed components and where each comes from."""

from __future__ import annotations

import argparse

from walker.cli.output import print_json, table
from walker.errors import EXIT_OK


def cmd_components(args: argparse.Namespace) -> int:
    from walker.components.registry import REGISTRIES

    listing = {
        key: {
            name: {"from": registry.origin(name), "status": registry.status(name)}
            for name in registry.names()
        }
        for key, registry in REGISTRIES.items()
    }
    if args.json:
        print_json(listing)
        return EXIT_OK
    rows: list[tuple[str, ...]] = [("stage", "name", "from", "status")]
    for key, names in listing.items():
        rows += [(key, name, item["from"], item["status"]) for name, item in names.items()]
    print(table(rows))
    return EXIT_OK
