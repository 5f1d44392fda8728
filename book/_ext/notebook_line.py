"""Sphinx extension of the book: every chapter page offers its notebook.

On ``source-read`` a chapter that is a MyST notebook (a jupytext header) gets, after its
title, one line that links its ``.ipynb`` (written by ``make notebooks`` into
``.cache/ipynb``) and says what running it needs. The line is Markdown only, so the
execution cache (keyed on the code cells) is not touched.
"""

from __future__ import annotations

import re

#: Pages that are not notebooks a reader runs.
SKIP = {"api", "exec_stats"}


def line(docname: str) -> str:
    """The download line of chapter ``docname``."""
    return (f"*Run this page as a notebook:* {{download}}`{docname}.ipynb "
            f"<../.cache/ipynb/{docname}.ipynb>`. It needs the `ams` package and its cached "
            "results, which a clone of the repository has: run `make venv` in the clone, "
            "then open the file, wherever it is saved, in the clone's "
            "`.venv/bin/jupyter lab` (or on any Jupyter kernel with `pip install -e` of "
            "the clone).")


def add_line(app, docname: str, source: list[str]) -> None:
    """Insert :func:`line` after the first top-level heading of a notebook chapter."""
    text = source[0]
    if docname in SKIP or "/" in docname or not text.startswith("---\njupytext:"):
        return
    match = re.search(r"^# .+$", text, flags=re.M)
    if match:
        source[0] = text[:match.end()] + "\n\n" + line(docname) + "\n" + text[match.end():]


def setup(app):
    app.connect("source-read", add_line)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
