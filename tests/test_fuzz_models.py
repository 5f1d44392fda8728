"""Property test of the entry points of the OCP, the drivetrain and simulator, the spring
kinds, and the plumbing and book helpers (cache, scorecard, plots, drawings): bad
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

import casadi as ca
import matplotlib
import numpy as np
import pytest
from fuzzing import Entry, table_tests
from test_fuzz_inputs import TABLE as INPUTS_TABLE

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ams import ocp as _ocp  # noqa: E402
from ams.convex import periodic
from ams.core import angles, backend, jit, params, stagewise
from ams.drivetrain import model as drivetrain
from ams.drivetrain import sim
from ams.figures import drawings, plots
from ams.ocp import (
    bounds,
    diagnose,
    guess,
    multistart,
    problem,
    resimulate,
    solution,
    transcription,
)
from ams.ocp import solver as ocp_solver  # noqa: E402
from ams.repro import cache, coverage, dependencies, scorecard
from ams.repro import reference as scorecard_reference
from ams.springs import kinds as spring_kinds

MODULES = (problem, bounds, transcription, ocp_solver, guess, solution, multistart, diagnose,
           periodic, jit, drivetrain, sim, spring_kinds, backend, angles, stagewise, resimulate,
           cache, dependencies, scorecard, scorecard_reference, coverage, plots, drawings)
#: Public callables without an entry, and why.
EXEMPT = {
    # exception and warning classes
    "ocp.problem.OcpInfeasibleError": "an exception class",
    "ocp.problem.OcpSolveError": "an exception class",
    "ocp.periodic.PeriodicSolveError": "an exception class",
    "cache.StaleResult": "an exception class",
    # result records built by a function
    "ocp.problem.OcpResult": "a result record built by ocp.solve()",
    "ocp.periodic.PeriodicResult": "a result record built by solve_grid()/solve_time_domain()",
    "ocp.solver.OcpSolver": "a record built by build_solver() (via solver_for())",
    # C compilation and its disk cache: CasADi functions, names and paths, no numbers
    # (tested in test_jit and test_stagewise)
    "jit.claim": "takes a library path, no numbers",
    "stagewise.compile_horizon_later": "starts a background C compile; it checks its inputs "
                                       "as build() does (the same check, fuzzed there)",
    "jit.compile_function": "takes a CasADi function and a directory, no numbers",
    "jit.compile_library": "takes CasADi functions, names and a directory, no numbers",
    "jit.library_path": "takes names and a directory, no numbers",
    "jit.load_library": "takes a path and names, no numbers",
    "drivetrain.ModelFunctions": "a record of CasADi functions built by model_functions()",
    "sim.SimResult": "a result record built by simulate()",
    "sim.CompiledStep": "built by compiled_step() from a CasADi function and a library path",
    "stagewise.StagewiseNlp": "a record built by stagewise.build()",
    "resimulate.Resimulation": "a result record built by resimulate()",
    "cache.CacheEvent": "a record built by the cache on every lookup (record())",
    "scorecard.Row": "a record built by scorecard() from a Reference and our value",
    "coverage.Entry": "a record of strings read from data/coverage.toml by entries()",
    # no numbers: functions, names, paths, flags, records only
    "sim.compiled_step": "takes only a CasADi function (no numbers)",
    "stagewise.compile_function": "takes a CasADi function, a folder, a flag and a key",
    "cache.is_load_only": "takes only a folder",
    "cache.load_only": "takes only a folder (a context manager)",
    "cache.producer": "takes only a function and a module name",
    "cache.record": "takes no argument (a context manager)",
    "dependencies.data_files": "takes only a folder",
    "dependencies.dependencies": "takes only module names and folders",
    "dependencies.module_file": "takes only a module name and a folder",
    "dependencies.module_imports": "takes only a module name, its source and a folder",
    "scorecard.as_dicts": "takes only scorecard rows (records built by scorecard())",
    "scorecard.format_table": "takes only scorecard rows",
    "scorecard.split_rows": "takes only scorecard rows",
    "scorecard.status_counts": "takes only scorecard rows",
    "scorecard.load_references": "takes only a file and a kind name (its rows: test_scorecard*)",
    "scorecard.our_values": "takes only a flag (reads every cached result)",
    "scorecard.scorecard": "takes only a flag (reads every cached result)",
    "scorecard.paper_value": "takes only a row id",
    "scorecard.references": "takes no argument",
    "scorecard.result_modules": "takes no argument",
    "scorecard_reference.is_timing": "takes only a row id",
    "scorecard_reference.load_reference": "takes only a file",
    "scorecard_reference.reference_values": "takes only scorecard rows",
    "scorecard_reference.write_reference": "takes only scorecard rows and a file",
    "coverage.counts": "takes no argument",
    "coverage.entries": "takes no argument",
    "coverage.scope": "takes no argument",
    "coverage.off_reason": "takes only a row id",
    "coverage.where": "takes only a coverage record",
    "plots.use_style": "takes no argument",
    "drawings.model_blocks": "takes only an Axes",
    "drawings.toolchain": "takes only an Axes and chapter names",
    "drawings.rig_traces": "takes only rig result records (RigTrace) and case names",
}

#: ... and those with an entry in test_fuzz_inputs.py (settings records of these modules).
EXEMPT |= {e.id: "fuzzed in test_fuzz_inputs.py" for e in INPUTS_TABLE}

SETUP = params.default_setup()
TH = np.linspace(0.0, 2 * np.pi, 9)
DCONF = drivetrain.DrivetrainConfig()
P = np.array([3.0, 1.0])
#: The tiny OCP of the entries that solve: 1 revolution, N = 30, Ts = 5 ms, one start.
CFG = _ocp.OcpConfig(rpm=600.0, revolutions=1.0, sample_time=5e-3, intervals=30, starts=1)
CFG_ANGLE = dataclasses.replace(CFG, bounds=_ocp.SpeedBounds(basis="angle", lower="tube"))
LAYOUT = transcription.Layout(CFG.n, 2)
PCFG = periodic.PeriodicConfig(points=16, sample_time=5e-3, starts=1, spring_inertia=1e-5)
_X, _U, _PP = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
DECAY = ca.Function("fuzz_decay", [_X, _U, _PP], [-_X + _U])
_V, _D, _PAR = ca.SX.sym("v", 2), ca.SX.sym("d", 1), ca.SX.sym("P", 1)
STAGE = ca.Function("fuzz_stage", [_V, _D, _PAR], [_V[0] ** 2, _V[1] - _PAR[0] * _V[0]])
REF = scorecard.Reference(id="x.y", description="a row", value=2.0, unit="N m", source="-",
                          tol_kind="rel", tol=0.05, why="-", kind="paper")
FIG, AX = plt.subplots()


def evaluated(fn: Callable, probe: Callable[[Any], Any]) -> Callable:
    """``fn`` (same name and module, so the same entry id) returning ``probe`` of what
    it builds: the value of a built CasADi function or closure at a valid point."""
    @functools.wraps(fn)
    def wrapper(**kwargs: Any) -> Any:
        return probe(fn(**kwargs))
    return wrapper


def _unbounded_as_huge(result: Any) -> Any:
    """Bounds with their infinite entries (no bound) as +-1e300, NaN kept."""
    if isinstance(result, tuple | list):
        return [_unbounded_as_huge(r) for r in result]
    return np.nan_to_num(np.asarray(result, dtype=float), nan=np.nan, posinf=1e300,
                         neginf=-1e300)


def _cost_at_ones(cost: Callable) -> np.ndarray:
    w, p = ca.MX.sym("w", LAYOUT.n_w), ca.MX.sym("p", 2)
    return np.asarray(ca.Function("cost", [w, p], [cost(w, p)])(np.ones(LAYOUT.n_w), [0.0, 1e-7]))


@functools.cache
def solved() -> tuple[np.ndarray, dict, Any]:
    """(w, stats) of one solve of the tiny OCP and its result from ocp.solve()."""
    solver = ocp_solver.solver_for(CFG, compile=False)
    w, stats = solver.solve(CFG, guess.inverse_dynamics_guess(CFG, P))
    return w, stats, multistart.solve(CFG, compile=False)


def _tmp() -> Path:
    """A fresh cache folder, removed when the tests end."""
    path = Path(tempfile.mkdtemp(prefix="ams_fuzz_cache_"))
    atexit.register(shutil.rmtree, path, True)
    return path


@dataclasses.dataclass
class Tiny:
    """A cached result for the cache's entries (a value in J)."""

    value: float


def _saved() -> dict[str, Any]:
    root = _tmp()
    inputs = {"x": 1.0}
    cache.save(Tiny(1.0), "tiny", "k1", inputs, root=root, depends={})
    return {"result_type": Tiny, "name": "tiny", "key": "k1", "root": root, "inputs": inputs}


def _geometry() -> Any:
    from ams.fem import geometry
    return {"ax": AX, "geometry": geometry.reference_spring(), "angle": 0.3, "scale": 1e3,
            "color": "k"}


def _dae_state() -> np.ndarray:
    return drivetrain.consistent_dae_state([0.2, 5.0], DCONF, SETUP)


STAGE_ARGS = {"v": np.array([0.1, 2.0, 0.5, 0.11, 2.1, 3.0, 1.0]), "d": [0.0],
              "P": [3.3, 1e-7]}

TABLE: list[Entry] = [
    # ocp.problem
    Entry(problem.as_dict, {"config": CFG}),
    Entry(problem.config_from_dict, {"d": problem.as_dict(CFG)},
          ("d", "d.rpm", "d.revolutions", "d.sample_time", "d.intervals", "d.theta_init",
           "d.alpha", "d.starts", "d.torque_limit", "d.design", "d.spring", "d.bounds")),
    # ocp.bounds
    *[Entry(fn, {"config": CFG}, ("config", "config.rpm", "config.sample_time"))
      for fn in (bounds.angle_bound_parameters, bounds.angle_step,
                 bounds.design_bounds, bounds.ramp_steps)],
    Entry(evaluated(bounds.constraint_bounds, _unbounded_as_huge), {"config": CFG_ANGLE}),
    Entry(bounds.speed_bounds, {"config": CFG_ANGLE, "theta": np.linspace(0, 2 * np.pi, 31)}),
    Entry(bounds.angle_rows, {"theta": 1.0, "omega": 50.0,
                              "par": [62.8, 0.1, np.pi / 2, 2 * np.pi, 0.3]},
          ("theta", "omega", "par", "par[0]", "par[1]", "par[2]", "par[4]")),
    # ocp.transcription
    Entry(jit.jit_dir, {}),
    Entry(transcription.Layout, {"n": 30, "n_p": 2}),
    Entry(transcription.nlp_parameters, {"config": CFG_ANGLE}),
    Entry(evaluated(transcription.variable_bounds, _unbounded_as_huge),
          {"config": CFG, "layout": LAYOUT}),
    Entry(evaluated(transcription.objective, _cost_at_ones),
          {"layout": LAYOUT, "ts": 5e-3}),
    Entry(evaluated(transcription.stage_function,
                    lambda f: [np.asarray(y) for y in f(*STAGE_ARGS.values())]),
          {"dconf": DCONF, "setup": SETUP, "ts": 5e-3, "basis": "time"}),
    Entry(evaluated(ocp_solver.solver_for, lambda s: s.layout.n_w),
          {"config": CFG, "setup": None, "compile": False}, ("config", "setup")),
    # ocp.guess, ocp.solution, ocp.multistart, ocp.diagnose
    Entry(guess.inverse_dynamics_guess, {"config": CFG, "design": P, "setup": None}),
    Entry(guess.start_designs, {"config": dataclasses.replace(CFG, starts=3)}),
    Entry(guess.warm_guess, lambda: {"config": dataclasses.replace(CFG, intervals=40),
                                     "design": P, "theta": solved()[2].theta,
                                     "omega": solved()[2].omega, "torque": solved()[2].torque}),
    Entry(solution.make_result, lambda: {"config": CFG, "w": solved()[0], "stats": solved()[1],
                                         "starts": [], "setup": None},
          ("config", "w", "stats", "setup")),
    Entry(multistart.solve, {"config": CFG, "setup": None, "n_jobs": 1, "warm_start": None,
                             "compile": False}, ("config", "setup", "n_jobs"), seconds=30),
    Entry(multistart.solve, lambda: {"config": CFG, "warm_start": solved()[2],
                                     "compile": False}, ("warm_start",), seconds=30),
    Entry(multistart.solve_starts, {"config": CFG, "setup": None, "compile": False,
                                    "designs": None}, ("config", "setup", "designs"),
          seconds=30),
    Entry(diagnose.check_feasible, {"config": CFG, "setup": None}),
    Entry(diagnose.spring_energy_range, {"config": dataclasses.replace(CFG, design=(3.0, 1.0))}),
    Entry(diagnose.likely_causes, lambda: {"config": CFG, "layout": LAYOUT, "w": solved()[0],
                                           "status": "Infeasible_Problem_Detected"},
          ("config", "layout", "w")),
    # ocp.periodic
    Entry(periodic.PeriodicConfig, {f.name: getattr(PCFG, f.name)
                                    for f in dataclasses.fields(PCFG)},
          ("rpm", "revolutions", "theta_init", "branch", "direction", "tolerance",
           "torque_limit", "design", "amplitude_max", "amplitude_min", "spring_inertia",
           "points", "sample_time", "starts", "spring")),
    Entry(periodic.path_terms, {"theta": TH, "theta_init": 3.3, "inertia": 1e-5, "branch": 1,
                                "direction": 1, "setup": None}),
    Entry(periodic.resultant, {"design": P, "spring": PCFG.spring}),
    Entry(evaluated(periodic.design_space, _unbounded_as_huge), {"config": PCFG}),
    Entry(periodic.grid_angles, {"config": PCFG}),
    Entry(periodic.solve_grid, {"config": PCFG, "setup": None, "guess": None}, seconds=30),
    Entry(periodic.solve_time_domain, {"config": PCFG, "setup": None}, seconds=30),
    # drivetrain (Eq. 5)
    Entry(drivetrain.crank_axle_inertia, {"p": P, "spring": spring_kinds.AdaptiveSpring(),
                                          "setup": None}),
    Entry(drivetrain.linkage_angle, {"theta_motor": TH, "config": DCONF, "theta_init": 3.0}),
    Entry(drivetrain.reduced_terms, {"theta": TH, "omega": TH + 1.0, "p": P, "config": DCONF,
                                     "setup": None, "theta_init": None}),
    Entry(drivetrain.reduced_rhs, {"x": np.array([0.2, 5.0]), "u": 1.0, "p": P,
                                   "config": DCONF, "setup": None, "theta_init": None},
          ("x", "x[0]", "u", "p", "config", "setup", "theta_init")),
    Entry(drivetrain.kinetic_energy, {"x": np.array([0.2, 5.0]), "p": P, "config": DCONF,
                                      "setup": None}, ("x", "x[1]", "p", "config", "setup")),
    Entry(drivetrain.load_inertia, {"theta": 0.2, "config": DCONF, "setup": None}),
    Entry(drivetrain.dissipated_power, {"x": np.array([0.2, 5.0]), "config": DCONF,
                                        "setup": None}, ("x", "x[0]", "config", "setup")),
    Entry(drivetrain.dae_expressions, lambda: {"x": _dae_state(), "z": np.zeros(3), "u": 1.0,
                                               "p": P, "config": DCONF, "setup": None}),
    Entry(drivetrain.consistent_dae_state, {"x_reduced": [0.2, 5.0], "config": DCONF,
                                            "setup": None},
          ("x_reduced", "x_reduced[0]", "x_reduced[1]", "config", "setup")),
    Entry(drivetrain.algebraic_states, lambda: {"x": _dae_state(), "u": 1.0, "p": P,
                                                "config": DCONF, "setup": None}),
    Entry(drivetrain.simulate_reduced, {"torque": np.ones(5), "design": P, "config": DCONF,
                                        "sample_time": 1e-3, "setup": None, "x0": (0.0, 0.0),
                                        "substeps": 4},
          ("torque", "design", "config", "sample_time", "setup", "x0", "x0[1]", "substeps")),
    Entry(drivetrain.simulate_dae, {"torque": np.ones(3), "design": P, "config": DCONF,
                                    "sample_time": 1e-3, "setup": None, "x0": (0.0, 0.0),
                                    "tol": 1e-8},
          ("torque", "design", "config", "sample_time", "setup", "x0", "x0[1]", "tol")),
    # simulator, spring kinds
    Entry(evaluated(sim.step_function, lambda f: np.asarray(f(1.0, 0.5, []))),
          {"rhs": DECAY, "sample_time": 0.01, "substeps": 2, "method": "rk4",
           "compile": False}, ("rhs", "sample_time", "substeps", "method")),
    Entry(spring_kinds.spread_phases, {"count": 3, "order": 2}),
    Entry(spring_kinds.phase_box, {"order": 2}),
    Entry(spring_kinds.to_dict, {"kind": spring_kinds.AdaptiveSpring()}),
    Entry(spring_kinds.from_dict, {"d": spring_kinds.to_dict(
        spring_kinds.FourierSeriesSpring(orders=(2, 4), rotor_inertia=5e-5))},
          ("d", "d.kind", "d.orders", "d.rotor_inertia")),
    # backend, angles
    *[Entry(fn, {"x": 0.7}) for fn in (backend.sin, backend.cos, backend.sqrt, backend.fabs,
                                       backend.tanh)],
    Entry(backend.atan2, {"y": 0.7, "x": -0.2}),
    Entry(backend.where, {"condition": np.array([True, False]), "if_true": np.ones(2),
                          "if_false": np.zeros(2)}, ("if_true", "if_false")),
    Entry(backend.is_symbolic, {}),
    Entry(angles.wrap, {"angle": 7.0, "period": 2 * np.pi}),
    # stage-wise NLP
    Entry(stagewise.structure_key, {"stage": STAGE, "n_par": 1}),
    Entry(evaluated(stagewise.build,
                    lambda nlp: [np.asarray(y) for y in nlp.grad_f(np.ones(nlp.n_w), [2.0])]),
          {"stage": STAGE, "index": np.array([[0, 1], [1, 2]]), "n_w": 3,
           "data": np.zeros((1, 2)), "n_par": 1, "compile": False, "objective": None},
          ("stage", "index", "n_w", "data", "n_par")),
    Entry(stagewise.horizon_key, {"stage": STAGE, "index": np.array([[0, 1], [1, 2]]),
                                  "n_w": 3, "data": np.zeros((1, 2)), "n_par": 1,
                                  "objective": None}, ("stage", "index", "n_w", "data", "n_par")),
    # re-simulation
    Entry(resimulate.resimulate, lambda: {"result": solved()[2], "setup": None, "rtol": 1e-8,
                                          "atol": 1e-8, "open_loop": True, "substeps": 4},
          ("result", "setup", "rtol", "atol", "substeps"), seconds=20),
    # cache
    Entry(cache.canonical, {"obj": {"a": 1.0, "b": [1, 2.5]}}),
    Entry(cache.cache_key, {"name": "tiny", "inputs": {"x": 1.0}, "module": "ams.core.angles"},
          ("inputs", "inputs.x")),
    Entry(cache.get_or_compute, lambda: {"name": "tiny", "fn": lambda: Tiny(2.0),
                                         "inputs": {"x": 1.0}, "result_type": Tiny,
                                         "code": (), "recompute": False, "root": _tmp()},
          ("inputs", "inputs.x")),
    Entry(cache.save, lambda: {"result": Tiny(1.0), "name": "tiny", "key": "k2",
                               "inputs": {"x": 1.0}, "root": _tmp(), "depends": {}},
          ("result", "result.value", "inputs", "inputs.x")),
    Entry(cache.load, _saved, ("inputs", "inputs.x"), {"inputs.x": ("inputs",)}),
    # scorecard
    Entry(scorecard.Reference, dataclasses.asdict(REF), ("value", "tol", "tol_kind", "kind",
                                                         "role")),
    Entry(scorecard.status, {"ref": REF, "ours": 2.05}, ("ref", "ref.value", "ref.tol", "ours")),
    Entry(scorecard.tolerance_text, {"ref": REF}, ("ref", "ref.tol")),
    Entry(scorecard.format_value, {"x": 2.5}),
    Entry(scorecard_reference.differences,
          {"rows": [scorecard.Row("rowA", "a row", 2.0, 2.05, "N m", "-", "±5 %", "ok", "paper",
                                  "result")], "reference": {"rowA": 2.0}},
          ("reference", "reference.rowA")),
    # plots and drawings
    Entry(plots.radian_ticks, {"ax": AX, "lo": 0.0, "hi": 2 * np.pi, "step": np.pi / 2,
                               "axis": "x"}, ("lo", "hi", "step", "axis")),
    Entry(plots.mark_equilibria, {"ax": AX, "theta": TH, "torque": np.sin(2 * TH + 0.1)},
          ("theta", "torque")),
    Entry(plots.table, {"rows": [[1.0, "a"], [2.5, "b"]], "header": ["x", "y"]}),
    Entry(drawings.four_bar, {"ax": AX, "link": SETUP.linkage, "theta_init": 3.3, "branch": 1,
                              "ghosts": 2}, ("link", "link.crank_length", "theta_init",
                                             "branch", "ghosts"),
          {"link.crank_length": ("crank",)}),
    Entry(drawings.adaptive_spring_sketch, {"ax": AX, "phi1": 0.3, "phi2": -0.3},
          ("phi1", "phi2")),
    Entry(drawings.spring_outlines, _geometry, ("angle", "scale", "geometry")),
]


@pytest.fixture(autouse=True)
def _clear_axes():
    yield
    AX.cla()


def _id(entry: Entry) -> str:
    return entry.id + ("[warm]" if "warm_start" in entry.targets() and
                       entry.targets() == ("warm_start",) else "")


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 25, ids=_id)
