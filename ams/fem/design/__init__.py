"""The spring's component design (Sec. 4.1-4.2 of the paper, Table 4, Eq. 10-12):

* :mod:`~ams.fem.design.space` - the design parameters and their map to a geometry;
* :mod:`~ams.fem.design.cost` - the cost (Eq. 10-12) and one FE evaluation;
* :mod:`~ams.fem.design.search` - NOMAD 4 and SciPy searches with an evaluation log;
* :mod:`~ams.fem.design.femm_lua` - a FEMM 4.2 Lua script of a design.

SI units; angles in radians.
"""

from ... import lazy_exports

__all__ = ["DesignSpace", "SearchResult", "design_cost", "evaluate", "run_nomad", "run_scipy"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "DesignSpace": "space", "SearchResult": "search", "design_cost": "cost",
    "evaluate": "cost", "run_nomad": "search", "run_scipy": "search",
})
