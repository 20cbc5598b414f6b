"""The results pages and the README's results tables say what their JSON says."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _render():  # noqa: ANN202
    spec = importlib.util.spec_from_file_location("render", ROOT / "docs/results/render.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_results_page_is_what_its_json_writes() -> None:
    render = _render()
    for path, text in render.pages().items():
        assert path.exists(), f"{path}: missing; run make results"
        assert path.read_text() == text, f"{path}: stale or edited by hand; run make results"


def test_the_tables_hold_the_baselines_figures() -> None:
    import json

    render = _render()
    data = json.loads((ROOT / "tests/baselines/baselines.json").read_text())
    page = render.baselines_page()
    forward = data["forward"]["on"]
    row = next(line for line in page.splitlines() if line.startswith("| `forward` | closed"))
    assert f"| {forward['zmp_error_rms_mm']:.1f} |" in row
    assert f"| {forward['zmp_margin_min_mm']:.1f} |" in row
    assert render.README_BEGIN in render.readme_text()
