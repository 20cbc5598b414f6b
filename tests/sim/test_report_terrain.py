"""The report of a terrain walk draws the heights: the ground under the path, the CoM
and the soles; a walk on the flat floor has no such panel."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import pytest

from walker.cli.main import main
from walker.frontends.report import logged_terrain, plot_report
from walker.logs.reader import read_log

pytestmark = pytest.mark.sim


def test_a_terrain_walk_is_reported_with_its_heights(tmp_path: Path) -> None:
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    stairs, flat = tmp_path / "stairs.mcap", tmp_path / "flat.mcap"
    assert main(["run", "terrain/stairs_known", "--log", str(stairs)]) == 0
    assert main(["run", "push_standing", "--log", str(flat)]) == 0
    terrain = logged_terrain(read_log(stairs))
    assert terrain is not None and not terrain.flat
    assert logged_terrain(read_log(flat)) is None
    titles: dict[str, list[str]] = {}
    original = plt.Figure.savefig

    def spy(fig, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        titles[str(args[0])] = [ax.get_title(loc="left") for ax in fig.axes]
        return original(fig, *args, **kwargs)

    plt.Figure.savefig = spy  # type: ignore[method-assign]
    try:
        plot_report(read_log(stairs), tmp_path / "stairs.png")
        plot_report(read_log(flat), tmp_path / "flat.png")
    finally:
        plt.Figure.savefig = original  # type: ignore[method-assign]
    assert "heights: ground, CoM and soles" in titles[str(tmp_path / "stairs.png")]
    assert "heights: ground, CoM and soles" not in titles[str(tmp_path / "flat.png")]
