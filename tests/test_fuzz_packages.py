"""Property test of the packages' entry points (the simulated rig, the convex sizing, the
sweep engine and the envelope sizing): bad numbers give a clear error or a finite result,
never a NaN, a crash from deep inside numpy/CasADi/cvxpy, or a hang (the rules of an
entry are in :mod:`fuzzing`). Every public function or class of :data:`MODULES` needs an
entry in :data:`TABLE` or a reason in :data:`EXEMPT`. Calls that run a simulation or a
solve use tiny problems (two crank revolutions, a few hundred samples)."""

from __future__ import annotations

import dataclasses
import tempfile
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from fuzzing import Entry, entry_id, table_tests

import ams.adaptive
import ams.convex
from ams import ocp
from ams.adaptive import envelope, sweep
from ams.convex import alternation, feasible_sets, fixed_motion, path, periodic
from ams.rig import controller, cycle, experiment, ilc, model_link, plant, preset, run
from ams.springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring, SineSpring

# the rig: its face (ams.rig) only, see test_fuzz_machine.test_every_face_of_ams_is_fuzzed
# the convex sizing and the sweeps: their faces (ams.convex, ams.adaptive) only, see
# test_every_convex_and_adaptive_face_name_has_an_entry; their other functions trust them
MODULES = (feasible_sets,)
#: Public callables without an entry, and why.
EXEMPT = {
    "convex.alternation.AlternationResult": "a result record built by alternate()",
    "convex.feasible_sets.unit_phases_grid": "a grid of constants for the recovery's starts",
    "convex.fixed_motion.ConvexSolveError": "an exception class",
    **{f"convex.feasible_sets.{n}": "called by the sizing with its checked SpringSet and "
       "the solver's coefficients" for n in ("coefficient_basis", "constraints", "recover")},
    "convex.fixed_motion.SizingResult": "a result record built by size_spring()",
    "convex.path.PathBound": "a result record built by solve_bound()",
    "adaptive.sweep.Sweep": "a result record built by run()",
    "adaptive.table.SweepTable": "a result record built by run()",
    "adaptive.envelope.EnvelopeSizing": "a result record built by size_amplitude()",
    # the periodic problem's names on the convex face (its module's entries)
    "convex.periodic.PeriodicConfig": "fuzzed in test_fuzz_models.py",
    "convex.periodic.solve_grid": "fuzzed in test_fuzz_models.py",
    "convex.periodic.solve_time_domain": "fuzzed in test_fuzz_models.py",
    "convex.periodic.PeriodicResult": "a result record built by solve_grid()",
    "convex.periodic.PeriodicSolveError": "an exception class",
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
POINTS = sweep.grid(POINT, rpm=(600.0, 550.0))
SWEEP_ROOT = Path(tempfile.mkdtemp(prefix="ams_fuzz_"))
ENVELOPE_POINT = dataclasses.replace(POINT, spring=AdaptiveSpring(2, 5.0))


@cache
def small_sizing() -> envelope.EnvelopeSizing:
    return envelope.size_amplitude([ENVELOPE_POINT], [4.0, 6.0], root=SWEEP_ROOT,
                                   progress=False)


GAINS = controller.PIGains(2.0, 50.0)

TABLE: list[Entry] = [
    # the rig's face (ams.rig): its settings and the functions a user calls
    Entry(controller.PIGains, {"kp": 2.0, "ki": 50.0, "tracking_time": 0.01}),
    Entry(controller.design_gains, {"bandwidth": 20.0, "inertia": 0.01, "ratio": 4.0}),
    Entry(cycle.DriveCycle, {"rpm": 600.0, "revolutions": 8.0, "ramp_fraction": 0.25,
                             "tolerance": 0.1}),
    Entry(plant.Mismatches, {f.name: getattr(plant.ALL_MISMATCHES, f.name)
                             for f in dataclasses.fields(plant.Mismatches)},
          ("stiffness", "coupling_damping", "coulomb_torque", "coulomb_speed",
           "unit_scale[0]", "unit_scale", "theta_init_error", "ripple_amplitude",
           "ripple_order", "noise_std", "seed", "compliance")),
    Entry(run.RigSettings, {"rate": 4000.0, "substeps": 8, "cpr": 8192, "cutoff": 150.0,
                            "gains": GAINS, "torque_limit": 28.7,
                            "mismatches": plant.NO_MISMATCHES}),
    Entry(run.run_rig, lambda: {**_rig_inputs(), "settings": run.RigSettings(),
                                "feedback": True},
          ("reference", "feedforward", "design", "design[0]", "settings", "feedback"),
          seconds=30.0),
    Entry(experiment.Case, {"name": "x", "feedback": True, "feedforward": False,
                            "optimised_reference": True, "optimised_angles": False},
          ("feedback", "feedforward", "optimised_reference", "optimised_angles")),
    Entry(experiment.run_case, _case_args, ("case", "ocp_minimal", "ocp_ams", "settings"),
          seconds=30.0),
    Entry(ilc.IlcSettings, {"block": 8, "weight": 0.05, "iterations": 20, "margin": 0.05,
                            "q_cutoff": 50.0}),
    Entry(ilc.run_ilc, _ilc_args, ("reference", "feedforward", "theta", "design[1]",
                                   "settings", "ilc", "ilc.weight", "ilc.block"),
          seconds=60.0),
    Entry(model_link.experiment_ocp_config, {"rpm": 600.0, "design": (0.1, 0.7), "starts": 5},
          names={"design": ("design",)}),
    Entry(preset.PresetManoeuvre, {"duration": 0.24, "stator_inertia": 5e-4,
                                   "stator_damping": 0.05, "bandwidth": 30.0,
                                   "rate": 4000.0}),
    Entry(preset.breakeven_time, {"preset": 17.6, "saving_per_cycle": 10.0,
                                  "cycle_time": 0.8}),
    Entry(preset.preset_energy, {}),
    Entry(preset.simulate_preset, {"start": (0.0, 0.0), "target": (0.3, 1.0),
                                   "settings": preset.PresetManoeuvre(duration=0.05)},
          ("start", "start[0]", "target[1]", "settings", "settings.duration"),
          seconds=30.0),
    # convex sizing: feasible sets
    Entry(feasible_sets.SpringSet, {"kind": "orders", "orders": (2, 4), "amplitudes": (10.0, 5.0),
                                    "spring": None, "budget": False, "reading": "A/n"},
          ("kind", "orders", "orders[0]", "amplitudes[1]", "spring", "budget", "reading")),
    Entry(feasible_sets.spring_set, {"spec": AdaptiveSpring(2, 10.0), "amplitude_max": 40.0},
          ("spec", "amplitude_max")),
    Entry(feasible_sets.design_coefficients, {"design": np.array([0.3, 1.1]),
                                              "sset": PROTO_SET}, ("design",)),
    # convex sizing, the face (ams.convex): Level 1 for a fixed motion
    Entry(fixed_motion.Motion, {"theta": MOTION.theta, "omega": MOTION.omega,
                                "sample_time": 1e-3, "theta_init": 3.3, "branch": 1,
                                "direction": 1, "alpha": 0.0}),
    Entry(fixed_motion.constant_speed_motion, {"rpm": 600.0, "revolutions": 1.0,
                                               "sample_time": 1e-3, "theta_init": 3.3}),
    Entry(fixed_motion.motion_of, lambda: {"result": small_codesign()}),
    Entry(fixed_motion.size_spring, {"motion": MOTION, "sset": SINE_SET, "inertia": 1e-5,
                                     "objective": "rms", "torque_limit": 20.0, "budget": None,
                                     "bounds": None, "solver": "CLARABEL"},
          ("motion", "sset", "inertia", "objective", "torque_limit", "budget", "bounds",
           "solver"), {"torque_limit": ("torque limit",), "budget": ("budget",)},
          seconds=30.0, errors=(fixed_motion.ConvexSolveError,)),
    # the Level-2 bound and the alternation
    Entry(path.solve_bound, {"config": PERIODIC, "sset": SINE_SET, "surrogate": "shared",
                             "beta_lo": None, "beta_hi": None},
          ("config", "sset", "surrogate", "beta_lo", "beta_hi"), seconds=30.0),
    Entry(path.tighten, {"config": dataclasses.replace(PERIODIC, points=20), "sset": SINE_SET,
                         "feasible_cost": 3.0, "margin": 1e-3, "rounds": 1},
          ("config", "sset", "feasible_cost", "margin", "rounds"), seconds=60.0),
    Entry(alternation.alternate, lambda: {"config": SMALL_OCP, "start": small_codesign(),
                                          "max_iter": 2, "tol": 1e-4},
          ("config", "start", "max_iter", "tol"), seconds=60.0),
    # the sweeps' face (ams.adaptive); grid (ams.adaptive.sweep.grid) builds the points
    Entry(sweep.grid, {"base": POINT, "rpm": (600.0, 500.0), "theta_init": (3.3,),
                       "springs": None}, ("base", "rpm", "theta_init", "springs")),
    Entry(sweep.run, {"configs": POINTS[:1], "jobs": 1, "chains": None, "guard": False,
                      "guard_rounds": 1, "recompute": False, "root": SWEEP_ROOT,
                      "progress": False},
          # root is not fuzzed: any string is a valid folder, and the sweep writes there
          ("configs", "jobs", "chains", "guard", "guard_rounds"), seconds=60.0),
    Entry(envelope.adaptive_spring, {"unit_amplitude": 10.0, "order": 2}),
    Entry(envelope.size_amplitude, {"points": [ENVELOPE_POINT], "amplitudes": (4.0, 6.0),
                                    "weights": None, "jobs": 1, "root": SWEEP_ROOT,
                                    "progress": False},
          ("points", "amplitudes", "weights", "jobs"), seconds=120.0),
    Entry(envelope.knee, lambda: {"sizing": small_sizing(), "within": 0.01}),
]


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 10)


def test_every_convex_and_adaptive_face_name_has_an_entry() -> None:
    """Every function and class of the faces ``ams.convex`` and ``ams.adaptive`` (their
    ``__all__``) has an entry in :data:`TABLE`, or a reason in :data:`EXEMPT` (result
    records, exceptions, and the periodic problem's names, fuzzed with its module)."""
    entries = {e.id for e in TABLE}
    names = [entry_id(getattr(face, n)) for face in (ams.convex, ams.adaptive)
             for n in face.__all__]
    missing = [i for i in names if i not in entries and i not in EXEMPT]
    assert not missing, f"face names without a fuzz entry: {missing}"
    settings = (ams.convex.Motion, ams.convex.SpringSet)
    assert all(entry_id(c) in entries for c in settings), "the settings need entries"
