"""Sphinx configuration of walker's documentation (``make docs``)."""

from __future__ import annotations

import inspect
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import walker  # noqa: E402

project = "walker"
author = "walker maintainers"
copyright = "walker maintainers, MIT licence"  # noqa: A001
release = walker.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinxarg.ext",
]
source_suffix = {".md": "markdown"}
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
exclude_patterns = ["_build"]
html_theme = "furo"
html_title = f"walker {release}"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}
nitpicky = False
suppress_warnings = ["myst.header"]  # the READMEs included from the data folders start at h1


def _env_page() -> None:
    """``guide/_env_reference.md``: the env class's docstring (gymnasium's page layout),
    written for MyST, so that the page and the docstring are one text."""
    from walker.frontends.env import HRP2LWalkEnv

    text = inspect.getdoc(HRP2LWalkEnv) or ""
    text = re.sub(r":(class|func|data|mod|meth|attr):`~?([^`]+)`", r"{py:\1}`\2`", text)
    text = re.sub(r"``([^`]+)``", r"`\1`", text)
    text = re.sub(r"\.\. math::\n\n((?:    .*\n?)+)", lambda m: "$$\n" + "\n".join(
        line[4:] for line in m.group(1).splitlines()) + "\n$$\n", text)  # fmt: skip
    text = re.sub(r":math:`([^`]+)`", r"$\1$", text)
    text = text.replace("## ", "### ")
    out = ROOT / "docs" / "guide" / "_env_reference.md"
    note = "<!-- written by docs/conf.py from walker.frontends.env.HRP2LWalkEnv's docstring -->\n"
    if not out.exists() or out.read_text() != note + text + "\n":
        out.write_text(note + text + "\n")


_env_page()
