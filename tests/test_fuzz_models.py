"""Property test of the entry points of the OCP, the spring kinds, and the face of
:mod:`ams.repro` (the cache's :func:`get_or_compute`, the scorecard's rows): bad
numbers give a clear error or a finite result, never a NaN, a crash from deep inside
numpy/CasADi, or a hang (the rules of an entry are in :mod:`fuzzing`). :data:`MODULES`
are checked for completeness: every function or class in their ``__all__`` needs an
entry in :data:`TABLE` (or a reason in :data:`EXEMPT`). The model modules are in
``test_fuzz_inputs.py``, the packages (rig, convex, sweeps, FE) in
``test_fuzz_packages.py``.

Entries that solve an OCP use a tiny problem (one revolution, 30 intervals of 5 ms, one
start) built once by a factory, and fuzz the arguments of the call itself; the settings'
fields are fuzzed at :class:`~ams.ocp.OcpConfig` and :class:`~ams.convex.periodic.PeriodicConfig`.
Functions that return a CasADi function or a closure are wrapped (same name and module)
so that the function they build is evaluated at a valid point and its value checked.
"""

from __future__ import annotations

import atexit
import dataclasses
import functools
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from fuzzing import Entry, entry_id, table_tests
from test_fuzz_inputs import TABLE as INPUTS_TABLE

from ams import ocp as _ocp
from ams.convex import periodic
from ams.core import jit, params
from ams.drivetrain import model as drivetrain
from ams.ocp import problem
from ams.repro import cache, scorecard
from ams.springs import kinds as spring_kinds

# core, drivetrain, repro and figures: their faces only (test_fuzz_machine's face test)
# the OCP: its face only (test_every_ocp_face_name_has_an_entry); its modules trust it
MODULES = (periodic, spring_kinds)
#: Public callables without an entry, and why.
EXEMPT = {
    "springs.kinds.to_dict": "takes only a spring kind, validated when it was built",
    # exception and warning classes
    "ocp.problem.OcpInfeasibleError": "an exception class",
    "ocp.problem.OcpSolveError": "an exception class",
    "convex.periodic.PeriodicSolveError": "an exception class",
    # result records built by a function
    "ocp.problem.OcpResult": "a result record built by ocp.solve()",
    "convex.periodic.PeriodicResult": "a result record built by solve_grid()/solve_time_domain()",
    # periodic: helpers of solve_grid()/solve_time_domain() on a checked PeriodicConfig
    **{f"convex.periodic.{n}": "takes what a checked PeriodicConfig holds"
       for n in ("design_space", "grid_angles", "resultant")},
    "ocp.resimulation.Resimulation": "a result record built by resimulate()",
}

#: ... and those with an entry in test_fuzz_inputs.py (settings records of these modules).
EXEMPT |= {e.id: "fuzzed in test_fuzz_inputs.py" for e in INPUTS_TABLE}

SETUP = params.default_setup()
TH = np.linspace(0.0, 2 * np.pi, 9)
DCONF = drivetrain.DrivetrainConfig()
P = np.array([3.0, 1.0])
#: The tiny OCP of the entries that solve: 1 revolution, N = 30, Ts = 5 ms, one start.
CFG = _ocp.OcpConfig(rpm=600.0, revolutions=1.0, sample_time=5e-3, intervals=30, starts=1)
PCFG = periodic.PeriodicConfig(points=16, sample_time=5e-3, starts=1, spring_inertia=1e-5)
REF = scorecard.Reference(id="x.y", description="a row", value=2.0, unit="N m", source="-",
                          tol_kind="rel", tol=0.05, why="-", kind="paper")


def evaluated(fn: Callable, probe: Callable[[Any], Any]) -> Callable:
    """``fn`` (same name and module, so the same entry id) returning ``probe`` of what
    it builds: the value of a built CasADi function or closure at a valid point."""
    @functools.wraps(fn)
    def wrapper(**kwargs: Any) -> Any:
        return probe(fn(**kwargs))
    return wrapper


@functools.cache
def solved() -> Any:
    """The result of the tiny OCP from ocp.solve()."""
    return _ocp.solve(CFG, compile=False)


def _tmp() -> Path:
    """A fresh cache folder, removed when the tests end."""
    path = Path(tempfile.mkdtemp(prefix="ams_fuzz_cache_"))
    atexit.register(shutil.rmtree, path, True)
    return path


@dataclasses.dataclass
class Tiny:
    """A cached result for the cache's entries (a value in J)."""

    value: float


TABLE: list[Entry] = [
    # the OCP's face (its settings OcpConfig, SpeedBounds: test_fuzz_inputs.py)
    Entry(problem.config_from_dict, {"d": problem.as_dict(CFG)},
          ("d", "d.rpm", "d.revolutions", "d.sample_time", "d.intervals", "d.theta_init",
           "d.alpha", "d.starts", "d.torque_limit", "d.design", "d.spring", "d.bounds")),
    Entry(jit.jit_dir, {}),
    Entry(_ocp.solve, {"config": CFG, "setup": None, "n_jobs": 1, "warm_start": None,
                       "compile": False}, ("config", "setup", "n_jobs"), seconds=30),
    Entry(_ocp.solve, lambda: {"config": CFG, "warm_start": solved(), "compile": False},
          ("warm_start", "warm_start.design", "warm_start.theta", "warm_start.omega",
           "warm_start.torque"), seconds=30),
    Entry(_ocp.solve_starts, {"config": CFG, "setup": None, "compile": False,
                              "designs": None}, ("config", "setup", "designs"), seconds=30),
    Entry(_ocp.resimulate, lambda: {"result": solved(), "setup": None, "rtol": 1e-8,
                                    "atol": 1e-8, "open_loop": True, "substeps": 4},
          ("result", "setup", "rtol", "atol", "substeps"), seconds=20),
    # ocp.periodic
    Entry(periodic.PeriodicConfig, {f.name: getattr(PCFG, f.name)
                                    for f in dataclasses.fields(PCFG)},
          ("rpm", "revolutions", "theta_init", "branch", "direction", "tolerance",
           "torque_limit", "design", "amplitude_max", "amplitude_min", "spring_inertia",
           "points", "sample_time", "starts", "spring")),
    Entry(periodic.solve_grid, {"config": PCFG, "setup": None, "guess": None}, seconds=30),
    Entry(periodic.solve_time_domain, {"config": PCFG, "setup": None}, seconds=30),
    # spring kinds
    Entry(spring_kinds.from_dict, {"d": spring_kinds.to_dict(
        spring_kinds.FourierSeriesSpring(orders=(2, 4), rotor_inertia=5e-5))},
          ("d", "d.kind", "d.orders", "d.rotor_inertia")),
    # repro's face and the scorecard's rows (a record checked when built)
    Entry(cache.get_or_compute, lambda: {"name": "tiny", "fn": lambda: Tiny(2.0),
                                         "inputs": {"x": 1.0}, "result_type": Tiny,
                                         "code": (), "recompute": False, "root": _tmp()},
          ("inputs", "inputs.x")),
    Entry(scorecard.Reference, dataclasses.asdict(REF), ("value", "tol", "tol_kind", "kind",
                                                         "role")),
]


def _id(entry: Entry) -> str:
    return entry.id + ("[warm]" if entry.fuzz[:1] == ("warm_start",) else "")


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 25, ids=_id)


def test_every_ocp_face_name_has_an_entry() -> None:
    """Every function and class of the OCP's face (``ams.ocp.__all__``) has an entry here
    or, for its settings (OcpConfig, SpeedBounds), in test_fuzz_inputs.py; only its
    exceptions and result records have a reason in :data:`EXEMPT` instead."""
    entries = {e.id for e in TABLE} | {e.id for e in INPUTS_TABLE}
    missing = [entry_id(obj) for obj in (getattr(_ocp, n) for n in _ocp.__all__)
               if entry_id(obj) not in entries and entry_id(obj) not in EXEMPT]
    assert not missing, f"face names of ams.ocp without a fuzz entry: {missing}"
    assert {entry_id(_ocp.OcpConfig), entry_id(_ocp.SpeedBounds)} <= entries
