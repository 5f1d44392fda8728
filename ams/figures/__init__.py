"""The book's figure helpers: one plotting style (:mod:`~ams.figures.plots`) and
drawings of the machine (:mod:`~ams.figures.drawings`). Chapters call them; no
result is computed here."""

__all__: list[str] = []
