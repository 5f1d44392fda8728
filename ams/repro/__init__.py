"""Reproducibility: the content-addressed cache of results (keyed by the meaning of the
code and data they depend on), the scorecard of the paper's numbers beside ours, its
committed reference, and what is reproduced so far (coverage).

* :mod:`~ams.repro.cache` - :func:`get_or_compute`, load-only mode;
* :mod:`~ams.repro.dependencies` - which code and data a result depends on;
* :mod:`~ams.repro.scorecard` - paper vs ours (``python -m ams scorecard``);
* :mod:`~ams.repro.reference` - the committed scorecard values;
* :mod:`~ams.repro.coverage` - which tables and figures are reproduced.
"""

from .. import lazy_exports

__all__ = ["Row", "StaleResult", "get_or_compute", "load_only"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "Row": "scorecard", "StaleResult": "cache", "get_or_compute": "cache",
    "load_only": "cache",
})
