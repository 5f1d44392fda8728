"""Results the book shows and the scorecard compares, one module per chapter.

Each module defines ``scorecard_values(recompute=False) -> dict[str, float]`` and
``reproduce() -> None``; the scorecard discovers them all.
"""

