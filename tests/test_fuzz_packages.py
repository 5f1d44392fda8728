"""Property test of the packages' entry points (the simulated rig, the convex sizing, the
sweep engine and the envelope sizing): bad numbers give a clear error or a finite result,
never a NaN, a crash from deep inside numpy/CasADi/cvxpy, or a hang (the rules of an
entry are in :mod:`fuzzing`). Every public function or class of :data:`MODULES` needs an
entry in :data:`TABLE` or a reason in :data:`EXEMPT`. Calls that run a simulation or a
solve use tiny problems (two crank revolutions, a few hundred samples)."""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
from functools import cache
from pathlib import Path
from typing import Any

import cvxpy as cp
import numpy as np
from fuzzing import Entry, table_tests

from ams import ocp
from ams.adaptive import cli as sweep_cli
from ams.adaptive import (
    envelope,
    sweep,
)
from ams.adaptive import grid as sweep_grid
from ams.adaptive import points as sweep_points
from ams.adaptive import table as sweep_table
from ams.convex import alternation, feasible_sets, fixed_motion, path, periodic
from ams.core.params import default_setup
from ams.rig import controller, cycle, encoder, experiment, ilc, model_link, plant, preset, run
from ams.springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring, SineSpring

MODULES = (controller, cycle, encoder, experiment, ilc, model_link, plant, preset, run,
           alternation, feasible_sets, fixed_motion, path, sweep, sweep_grid, sweep_points,
           sweep_table, sweep_cli, envelope)
#: Public callables without an entry, and why.
EXEMPT = {
    "rig.experiment.Case": "Table 5's on/off flags of a case (booleans; the four cases are "
                           "constants of the module)",
    "rig.experiment.CaseInputs": "a record built by case_inputs()",
    "rig.ilc.IlcHistory": "a result record built by run_ilc()",
    "rig.preset.PresetResult": "a result record built by simulate_preset()",
    "rig.run.RigRun": "a result record built by run_rig()",
    "convex.alternation.AlternationResult": "a result record built by alternate()",
    "convex.fixed_motion.ConvexSolveError": "an exception class",
    "convex.fixed_motion.SizingProblem": "a record built by sizing_problem()",
    "convex.fixed_motion.SizingResult": "a result record built by size_spring()",
    "convex.path.PathBound": "a result record built by solve_bound()",
    "convex.path.PathProblem": "a record built by path_problem()",
    "sweep.Sweep": "a result record built by sweep.run()",
    "sweep_points.FailedPoint": "a record built by solve_point()",
    "sweep_points.GuardCheck": "a record built by guard_solve()",
    "sweep_points.SolvedPoint": "a record built by solve_point()",
    "sweep_table.SweepTable": "a result record built by sweep.run()",
    "sweep_cli.add_parser": "argparse plumbing (the flags' checks are tested in test_sweep)",
    "sweep_cli.run_command": "argparse plumbing (the flags' checks are tested in test_sweep)",
    "envelope.EnvelopeSizing": "a result record built by size_amplitude()",
    "envelope.AmplitudeLadder": "a result record built by climb()",
}

TS = 1.0 / 4000.0


@cache
def small_pair() -> tuple[ocp.OcpResult, ocp.OcpResult]:
    """The experiment's two OCPs at 600 RPM, shortened to one revolution, one start."""
    out = []
    for design in (model_link.MINIMAL_SETTING, None):
        cfg = dataclasses.replace(model_link.experiment_ocp_config(600.0, design, starts=1),
                                  revolutions=1.0)
        out.append(ocp.solve(cfg))
    return out[0], out[1]


def _rig_inputs() -> dict[str, Any]:
    r = small_pair()[1]
    n = 2 * r.torque.size
    return {"reference": np.interp(np.arange(n) * TS, r.time, r.omega),
            "feedforward": np.repeat(r.torque, 2), "design": tuple(r.design)}


def _case_args() -> dict[str, Any]:
    minimal, ams = small_pair()
    return {"case": experiment.CASES[3], "ocp_minimal": minimal, "ocp_ams": ams,
            "settings": run.RigSettings()}


def _violation_args() -> dict[str, Any]:
    rig_run, inputs = experiment.run_case(**_case_args())
    return {"run": rig_run, "inputs": inputs}


def _lifted_args() -> dict[str, Any]:
    r = small_pair()[1]
    n = 2 * r.torque.size
    t = np.arange(n) * TS
    return {"theta": np.interp(t, r.time, r.theta), "omega": np.interp(t, r.time, r.omega),
            "torque": np.repeat(r.torque, 2), "design": tuple(r.design),
            "settings": run.RigSettings(), "block": 40}


def _ilc_args() -> dict[str, Any]:
    a = _lifted_args()
    return {"reference": a["omega"], "feedforward": a["torque"], "theta": a["theta"],
            "design": a["design"], "settings": run.RigSettings(),
            "ilc": ilc.IlcSettings(block=40, iterations=1)}


SMALL_OCP = ocp.OcpConfig(rpm=600.0, revolutions=2.0, sample_time=1e-3, starts=1)
MOTION = fixed_motion.constant_speed_motion(600.0, 1.0, 1e-3)
SINE_SET = feasible_sets.spring_set(SineSpring(polar=True))
PROTO_SET = feasible_sets.spring_set(PrototypeSpring())
PERIODIC = periodic.PeriodicConfig(points=60, spring_inertia=1.5e-5, starts=1)


@cache
def small_codesign() -> ocp.OcpResult:
    return ocp.solve(SMALL_OCP)


POINT = ocp.OcpConfig(rpm=600.0, revolutions=2.0, starts=1, spring=NoSpring())
POINTS = sweep_grid.grid(POINT, rpm=(600.0, 550.0))
SWEEP_ROOT = Path(tempfile.mkdtemp(prefix="ams_fuzz_"))
ENVELOPE_POINT = dataclasses.replace(POINT, spring=AdaptiveSpring(2, 5.0))


@cache
def solved_point() -> sweep_points.SolvedPoint:
    return sweep_points.solve_point(POINT, None, default_setup(), False)


@cache
def small_sizing() -> envelope.EnvelopeSizing:
    return envelope.size_amplitude([ENVELOPE_POINT], [4.0, 6.0], root=SWEEP_ROOT,
                                   progress=False)


@cache
def small_ladder_start() -> ocp.OcpResult:
    return ocp.solve(dataclasses.replace(ENVELOPE_POINT, spring=AdaptiveSpring(2, 4.0)))


P3 = np.array([[1.0, 0.0, 0.0], [0.5, 1.0, 0.0], [0.2, 0.5, 1.0]])
Q3 = ilc.ZeroPhaseFilter(50.0, 1e-3)
PAR = plant.plant_parameters((0.1, 0.7), plant.NO_MISMATCHES)
STATES = np.array([[0.1, 60.0], [0.2, 61.0]])
GAINS = controller.PIGains(2.0, 50.0)

TABLE: list[Entry] = [
    # controller, cycle, encoder
    Entry(controller.PIGains, {"kp": 2.0, "ki": 50.0, "tracking_time": 0.01}),
    Entry(controller.design_gains, {"bandwidth": 20.0, "inertia": 0.01, "ratio": 4.0}),
    Entry(controller.SpeedController,
          {"gains": GAINS, "reference": np.full(8, 60.0), "feedforward": np.zeros(8),
           "sample_time": TS, "torque_limit": 28.7, "encoder": encoder.Encoder(),
           "cutoff": 150.0}),
    Entry(cycle.DriveCycle, {"rpm": 600.0, "revolutions": 8.0, "ramp_fraction": 0.25,
                             "tolerance": 0.1}),
    Entry(encoder.Encoder, {"cpr": 8192}),
    Entry(encoder.SpeedEstimator, {"encoder": encoder.Encoder(), "sample_time": TS,
                                   "cutoff": 150.0}),
    # plant
    Entry(plant.Mismatches, {f.name: getattr(plant.ALL_MISMATCHES, f.name)
                             for f in dataclasses.fields(plant.Mismatches)},
          ("stiffness", "coupling_damping", "coulomb_torque", "coulomb_speed",
           "unit_scale[0]", "unit_scale", "theta_init_error", "ripple_amplitude",
           "ripple_order", "noise_std", "seed", "compliance")),
    Entry(plant.initial_state, {"compliance": True}),
    Entry(plant.plant_parameters, {"design": (0.1, 0.7), "mismatches": plant.ALL_MISMATCHES,
                                   "theta_init": 3.3}),
    Entry(plant.max_substep, {"mismatches": plant.ALL_MISMATCHES, "max_speed": 70.0}),
    Entry(plant.spring_torque, {"theta": np.linspace(0, 6, 5), "par": PAR}),
    Entry(plant.spring_energy, {"theta": np.linspace(0, 6, 5), "par": PAR}),
    Entry(plant.kinetic_energy, {"states": STATES, "par": PAR}),
    Entry(plant.stored_energy, {"states": STATES, "par": PAR}),
    # run, experiment
    Entry(run.check_speeds, {"name": "the_speed", "value": np.array([1.0, -2.0]),
                             "limit": 100.0}, ("value", "limit"), {"value": ("the_speed",)}),
    Entry(run.RigSettings, {"rate": 4000.0, "substeps": 8, "cpr": 8192, "cutoff": 150.0,
                            "gains": GAINS, "torque_limit": 28.7,
                            "mismatches": plant.NO_MISMATCHES}),
    Entry(run.run_rig, lambda: {**_rig_inputs(), "settings": run.RigSettings(),
                                "feedback": True},
          ("reference", "feedforward", "design", "design[0]", "settings", "feedback"),
          seconds=30.0),
    Entry(experiment.reductions, {"before": np.array([2.0, 3.0, 4.0]),
                                  "after": np.array([1.0, 1.5, 3.0])}),
    Entry(experiment.case_inputs, _case_args, ("case", "ocp_minimal", "ocp_ams", "settings")),
    Entry(experiment.run_case, _case_args, ("case", "ocp_minimal", "settings"), seconds=30.0),
    Entry(experiment.speed_violation, _violation_args, ("run", "inputs")),
    # ilc
    Entry(ilc.IlcSettings, {"block": 8, "weight": 0.05, "iterations": 20, "margin": 0.05,
                            "q_cutoff": 50.0}),
    # an infinite cutoff is a valid filter (Q = I), so only finite bad values are errors
    Entry(ilc.ZeroPhaseFilter, {"cutoff": 50.0, "sample_time": 1e-3}, ("sample_time",)),
    Entry(ilc.spectral_norm, {"matvec": lambda v: P3 @ v, "rmatvec": lambda v: P3.T @ v,
                              "size": 3}, ("size", "matvec")),
    Entry(ilc.learning_gain, {"p": P3, "weight": 0.05}),
    Entry(ilc.convergence_factor, {"p_true": P3, "gain": np.linalg.inv(P3), "q": Q3}),
    Entry(ilc.lifted_model, _lifted_args, ("theta", "omega", "torque", "design[0]",
                                           "settings", "block"), seconds=30.0),
    Entry(ilc.run_ilc, _ilc_args, ("reference", "design[1]", "settings", "ilc",
                                   "ilc.weight"), seconds=60.0),
    # model link
    Entry(model_link.experiment_ocp_config, {"rpm": 600.0, "design": (0.1, 0.7), "starts": 5},
          names={"design": ("design",)}),
    Entry(model_link.linkage_config, {"theta_init": 3.3}),
    Entry(model_link.nearest_setting, {"design": (0.25, 2.57), "start": (-0.79, 0.79)}),
    Entry(model_link.result_config, lambda: {"result": small_pair()[1]}),
    Entry(model_link.speed_bounds_on_grid,
          lambda: {"config": model_link.result_config(small_pair()[1]), "factor": 2}),
    # pre-set manoeuvre
    Entry(preset.PresetManoeuvre, {"duration": 0.24, "stator_inertia": 5e-4,
                                   "stator_damping": 0.05, "bandwidth": 30.0,
                                   "rate": 4000.0}),
    Entry(preset.breakeven_time, {"preset": 17.6, "saving_per_cycle": 10.0,
                                  "cycle_time": 0.8}),
    Entry(preset.preset_energy, {}),
    Entry(preset.phase_step, {"start": 0.1, "target": 1.2}),
    Entry(preset.stable_shaft_angle, {"phase": 0.4, "near": 1.0}),
    Entry(preset.simulate_preset, {"start": (0.0, 0.0), "target": (0.3, 1.0),
                                   "settings": preset.PresetManoeuvre(duration=0.05)},
          ("start", "start[0]", "target[1]", "settings", "settings.duration"),
          seconds=30.0),
    # convex sizing: feasible sets
    Entry(feasible_sets.SpringSet, {"kind": "orders", "orders": (2, 4), "amplitudes": (10.0, 5.0),
                                    "spring": "fourier", "budget": False, "reading": "A/n"},
          ("kind", "orders", "orders[0]", "amplitudes[1]", "spring", "budget", "reading")),
    Entry(feasible_sets.spring_set, {"spec": AdaptiveSpring(2, 10.0), "amplitude_max": 40.0},
          ("spec", "amplitude_max")),
    Entry(feasible_sets.coefficient_basis, {"theta": np.linspace(0, 6, 7), "orders": (2, 4)},
          ("theta", "orders", "orders[0]")),
    Entry(feasible_sets.constraints, {"c": cp.Variable(2), "sset": SINE_SET, "bounds": None,
                                      "budget": None},
          ("c", "sset", "bounds", "budget")),
    Entry(feasible_sets.design_coefficients, {"design": np.array([0.3, 1.1]),
                                              "sset": PROTO_SET}, ("design", "sset")),
    Entry(feasible_sets.recover, {"c": np.array([3.0, 4.0]), "sset": SINE_SET,
                                  "weight": None}, ("c", "sset", "weight")),
    Entry(feasible_sets.unit_phases_grid, {"points": 9}),
    # convex sizing: Level 1 for a fixed motion
    Entry(fixed_motion.Motion, {"theta": MOTION.theta, "omega": MOTION.omega,
                                "sample_time": 1e-3, "theta_init": 3.3, "branch": 1,
                                "direction": 1, "alpha": 0.0}),
    Entry(fixed_motion.constant_speed_motion, {"rpm": 600.0, "revolutions": 1.0,
                                               "sample_time": 1e-3, "theta_init": 3.3}),
    Entry(fixed_motion.motion_of, lambda: {"result": small_codesign()}),
    Entry(fixed_motion.torque_map, {"motion": MOTION, "orders": (2,), "inertia": 1e-5},
          ("motion", "orders", "orders[0]", "inertia")),
    Entry(fixed_motion.sizing_problem, {"motion": MOTION, "sset": SINE_SET, "inertia": 1e-5,
                                        "objective": "rms"}),
    Entry(fixed_motion.size_spring, {"motion": MOTION, "sset": SINE_SET, "inertia": 1e-5,
                                     "objective": "rms", "torque_limit": 20.0, "budget": None,
                                     "bounds": None, "solver": "CLARABEL"},
          ("motion", "sset", "inertia", "objective", "torque_limit", "budget", "bounds",
           "solver"), {"torque_limit": ("torque limit",), "budget": ("budget",)},
          seconds=30.0, errors=(fixed_motion.ConvexSolveError,)),
    # convex sizing: the Level-2 bound and the alternation
    Entry(path.path_problem, {"config": PERIODIC, "sset": SINE_SET, "surrogate": "shared",
                              "beta_lo": None, "beta_hi": None},
          ("config", "sset", "surrogate", "beta_lo", "beta_hi"), seconds=30.0),
    Entry(path.solve_bound, {"config": PERIODIC, "sset": SINE_SET, "surrogate": "shared",
                             "beta_lo": None, "beta_hi": None},
          ("config", "sset", "surrogate", "beta_lo", "beta_hi"), seconds=30.0),
    Entry(path.tighten, {"config": dataclasses.replace(PERIODIC, points=20), "sset": SINE_SET,
                         "feasible_cost": 3.0, "margin": 1e-3, "rounds": 1},
          ("config", "sset", "feasible_cost", "margin", "rounds"), seconds=60.0),
    Entry(alternation.alternate, lambda: {"config": SMALL_OCP, "start": small_codesign(),
                                          "max_iter": 2, "tol": 1e-4},
          ("config", "start", "max_iter", "tol"), seconds=60.0),
    # the sweep engine
    Entry(sweep_grid.grid, {"base": POINT, "rpm": (600.0, 500.0), "theta_init": (3.3,),
                            "springs": None}, ("base", "rpm", "theta_init", "springs")),
    Entry(sweep_grid.compatible, {"a": POINT, "b": POINTS[1]}),
    Entry(sweep_grid.split_chains, {"configs": POINTS, "count": 2}),
    Entry(sweep_grid.chain_tasks, {"configs": POINTS, "solved": (True, False),
                                   "missing": (False, True), "count": 1}),
    Entry(sweep_grid.neighbours, {"configs": POINTS}),
    Entry(sweep.run, {"configs": POINTS[:1], "jobs": 1, "chains": None, "guard": False,
                      "guard_rounds": 1, "recompute": False, "root": SWEEP_ROOT,
                      "progress": False},
          # root is not fuzzed: any string is a valid folder, and the sweep writes there
          ("configs", "jobs", "chains", "guard", "guard_rounds"), seconds=60.0),
    Entry(sweep_points.PointStore, {"setup": default_setup(), "root": SWEEP_ROOT},
          ("setup", "root")),
    Entry(sweep_points.solve_point, {"config": POINT, "prev": None, "setup": default_setup(),
                                     "compile": False}, ("config", "prev", "setup", "compile"),
          seconds=60.0),
    Entry(sweep_points.guard_solve, lambda: {"config": POINT, "source": solved_point(),
                                             "setup": default_setup(), "compile": False},
          ("config", "source", "setup", "compile"), seconds=60.0),
    Entry(sweep_points.run_chain, lambda: {"seed": solved_point(),
                                           "items": [(0, POINTS[1], None)],
                                           "setup": default_setup(), "compile": False},
          ("seed", "items", "setup", "compile"), seconds=60.0),
    Entry(sweep_points.as_result, lambda: {"record": solved_point()}),
    Entry(sweep_points.fingerprint, lambda: {"result": sweep_points.as_result(solved_point())}),
    # argparse reports its errors with the flag's name; the message names the text
    Entry(sweep_cli.parse_values, {"text": "300:600:25", "range_kind": "step"},
          names={"text": ("number", "value", "range")},
          errors=(argparse.ArgumentTypeError,)),
    # envelope sizing
    Entry(envelope.adaptive_spring, {"unit_amplitude": 10.0, "order": 2}),
    Entry(envelope.size_amplitude, {"points": [ENVELOPE_POINT], "amplitudes": (4.0, 6.0),
                                    "weights": None, "jobs": 1, "root": SWEEP_ROOT,
                                    "progress": False},
          ("points", "amplitudes", "weights", "jobs"), seconds=120.0),
    Entry(envelope.carry_over, lambda: {"point": ENVELOPE_POINT,
                                        "kind": AdaptiveSpring(2, 6.0),
                                        "prev": small_ladder_start(), "setup": None,
                                        "keep": True}, ("point", "kind", "prev", "keep")),
    Entry(envelope.climb, {"point": ENVELOPE_POINT, "amplitudes": (4.0, 6.0), "setup": None,
                           "compile": False, "method": "ladder"},
          ("point", "amplitudes", "compile", "method"), seconds=120.0),
    Entry(envelope.knee, lambda: {"sizing": small_sizing(), "within": 0.01}),
]


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 10)
