"""The fixed-spring chapter's 600 RPM co-design (Table 3, Eq. 7-8) solved a second
time by an independent solver: fatrop's Riccati-based interior point on the stage
form of the same problem (:mod:`ams.ocp.fatrop`), the same multistart from the same
starts as the IPOPT result of :func:`ams.results.fixed_spring.table3`.

Cached (``ams.repro.cache``) because CasADi's set-up of fatrop's stage structure at
the paper's horizon (N = 2100) costs some 6 s per process before the first solve;
the tests compare it with the IPOPT result start by start (cost and design). Fills no
scorecard row: it checks the solver, not the paper.
"""

from __future__ import annotations

from ... import ocp
from ...core.params import default_setup
from ...ocp import OcpResult
from ...repro import cache
from . import N_JOBS, main_config

#: The solver of this result (the switch of :func:`ams.ocp.solve`).
SOLVER = "fatrop"


def table3_fatrop(recompute: bool = False) -> OcpResult:
    """Table 3's spring case (600 RPM, theta_init = 3.3 rad) solved by fatrop: the
    multistart's best, every start reported in ``starts``."""
    cfg, s = main_config(), default_setup()
    return cache.get_or_compute(
        "fixed_spring_fatrop", lambda: ocp.solve(cfg, s, n_jobs=N_JOBS, solver=SOLVER),
        {"config": cfg, "setup": s, "solver": SOLVER}, OcpResult, recompute=recompute)


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """No rows: this result checks the solver of the Table 3 rows (see the tests)."""
    return {}


def reproduce() -> None:
    """Recompute the fatrop solution of Table 3's spring case."""
    table3_fatrop(recompute=True)
