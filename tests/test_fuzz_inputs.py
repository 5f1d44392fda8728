"""Property test of the model modules' entry points: bad numbers give a clear error or
a finite result, never a NaN, a crash from deep inside numpy, or a hang (the rules of an
entry are in :mod:`fuzzing`). :data:`MODULES` are checked for completeness: every
function or class in their ``__all__`` needs an entry in :data:`TABLE` (or a reason in
:data:`EXEMPT`). The packages (rig, convex, sweeps, FE) are in ``test_fuzz_packages.py``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import casadi as ca
import numpy as np
from fuzzing import Entry, table_tests

from ams import ocp
from ams.core import checks, metrics, params
from ams.drivetrain import linkage, sim, targets
from ams.drivetrain import model as drivetrain
from ams.springs import fourier
from ams.springs import kinds as spring_kinds
from ams.springs import models as springs

MODULES = (checks, fourier, linkage, metrics, params, springs, targets)
#: Public callables without an entry, and why.
EXEMPT = {
    "params.load_setup": "reads a file; its numbers are checked in test_infrastructure",
    "checks.ArgumentTypeError": "an exception class",
    "fourier.MeanTorqueWarning": "a warning class",
    "fourier.FourierDecomposition": "a result record built by decompose()",
    "linkage.Kinematics": "a result record built by kinematics()",
    "metrics.Energy": "a result record built by energy()",
    "params.Setup": "its parts are fuzzed field by field (Motor, Linkage, ...)",
}
TH = np.linspace(0.0, 2 * np.pi, 9)
_X, _U = ca.SX.sym("x"), ca.SX.sym("u")
DECAY = ca.Function("decay", [_X, _U, ca.SX.sym("p", 0)], [-_X + _U])
TH16 = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
TQ16 = np.sin(TH16) + 0.3 * np.sin(2 * TH16 + 0.4)
DEC = fourier.decompose(TH16, TQ16, max_order=3)
SPRING = springs.FourierSpring((1, 2), (1.0, 0.5), (0.0, 0.3))
SETUP = params.default_setup()
LINK = SETUP.linkage
AMPS = (8.8, 1.8)
LINK_FIELDS = tuple(f"linkage.{f.name}" for f in dataclasses.fields(LINK))


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


TABLE: list[Entry] = [
    # springs
    Entry(springs.check_amplitude, {"value": 1.0}, names={"value": ("amplitude",)}),
    Entry(springs.check_order, {"order": 2}),
    Entry(springs.electrical_phase, {"phase": 0.3, "order": 2}),
    Entry(springs.sine_unit_torque, {"theta": TH, "amplitude": 2.0, "order": 2, "phase": 0.1}),
    Entry(springs.sine_unit_energy, {"theta": TH, "amplitude": 2.0, "order": 2, "phase": 0.1}),
    Entry(springs.energy_barrier, {"amplitude": 2.0, "order": 2}),
    Entry(springs.sum_of_sines, {"a": 1.0, "theta_a": 0.2, "b": 2.0, "theta_b": 0.5}),
    Entry(springs.adaptive_spring_torque,
          {"theta": TH, "amplitude": 2.0, "npp": 2, "phi1": 0.1, "phi2": 0.7}),
    Entry(springs.adaptive_signed_amplitude,
          {"amplitude": 2.0, "npp": 2, "phi1": 0.1, "phi2": 0.7}),
    Entry(springs.adaptive_amplitude_phase,
          {"amplitude": 2.0, "npp": 2, "phi1": 0.1, "phi2": 0.7}),
    Entry(springs.adaptive_phases, {"resultant": 3.0, "phase": 0.2, "amplitude": 2.0, "npp": 2}),
    Entry(springs.prototype_torque,
          {"theta": TH, "phi1": 0.0, "phi2": 1.0, "amplitudes": AMPS, "npp": 2},
          ("theta", "phi1", "phi2", "amplitudes[0]", "amplitudes[1]", "npp")),
    Entry(springs.prototype_harmonics, {"phi1": 0.0, "phi2": 1.0, "amplitudes": AMPS, "npp": 2},
          ("phi1", "phi2", "amplitudes[0]", "amplitudes[1]", "npp")),
    Entry(springs.prototype_reachable,
          {"difference": np.linspace(0.0, 1.0, 5), "amplitudes": AMPS, "npp": 2},
          ("difference", "amplitudes[0]", "amplitudes[1]", "npp")),
    Entry(springs.prototype_phases, {"resultant": 5.0, "phase": 0.1, "amplitudes": AMPS,
                                     "npp": 2}, ("resultant", "phase", "amplitudes[0]", "npp"),
          {"amplitudes[0]": ("amplitude",)}),
    Entry(springs.FourierSpring, {"orders": (1, 2), "amplitudes": (1.0, 0.5),
                                  "phases": (0.0, 0.3)},
          ("orders[0]", "amplitudes[1]", "phases[0]", "orders", "amplitudes")),
    Entry(springs.fourier_spring_torque, {"theta": TH, "spring": SPRING}),
    Entry(springs.fourier_spring_energy, {"theta": TH, "spring": SPRING}),
    Entry(springs.preset_energy, {"spring": SPRING, "samples": 64}),
    Entry(springs.magnet_energy, {"amplitude": 2.0, "order": 2, "reading": "A/n"}),
    Entry(springs.rotor_inertia_from_energy, {"energy": 1.0, "magnet": SETUP.magnet},
          ("energy", "magnet", "magnet.density", "magnet.utilisation")),
    Entry(springs.rotor_inertia, {"amplitude": 2.0, "order": 2, "reading": "A/n",
                                  "magnet": SETUP.magnet},
          ("amplitude", "order", "reading", "magnet.energy_density")),
    # fourier
    Entry(fourier.decompose, {"theta": TH16, "torque": TQ16, "max_order": 3,
                              "period": 2 * np.pi, "warn_mean": 0.01}),
    Entry(fourier.max_resolvable_order, {"theta": TH16, "period": 2 * np.pi}),
    Entry(fourier.basis, {"theta": TH16, "max_order": 3}),
    Entry(fourier.ranked_orders, {"decomposition": DEC}),
    Entry(fourier.units, {"decomposition": DEC, "n_units": 2}),
    Entry(fourier.reconstruct, {"theta": TH16, "decomposition": DEC, "n_units": 2},
          ("theta", "decomposition", "n_units")),
    Entry(fourier.truncation_error, {"decomposition": DEC, "theta": TH16, "torque": TQ16}),
    Entry(fourier.unit_energies, {"decomposition": DEC, "reading": "A/n"}),
    # linkage
    Entry(linkage.check_crank_rocker, {"linkage": LINK}, ("linkage", *LINK_FIELDS),
          {f"linkage.{n}": (n.split("_")[0],) for n in ("crank_length", "coupler_length",
                                                          "rocker_length", "ground_length")}),
    *[Entry(fn, {"theta": TH, "linkage": LINK, "branch": 1},
            ("theta", "branch", "linkage", "linkage.crank_length", "linkage.rocker_length"),
            {"linkage.crank_length": ("crank",), "linkage.rocker_length": ("rocker",)})
      for fn in (linkage.rocker_angle, linkage.kinematics, linkage.transmission_ratio,
                 linkage.transmission_ratio_slope, linkage.transmission_angle,
                 linkage.joint_positions)],
    # metrics
    Entry(metrics.rms, {"torque": np.array([1.0, -2.0, 0.5])}),
    Entry(metrics.peak, {"torque": np.array([1.0, -2.0, 0.5])}),
    Entry(metrics.energy, {"torque": np.array([1.0, -2.0, 0.5]),
                           "omega": np.array([3.0, 4.0, 5.0, 6.0]), "sample_time": 5e-4,
                           "resistance": 0.94, "torque_constant": 1.19,
                           "omega_samples": "left"}),
    Entry(metrics.reduction, {"before": 2.0, "after": 1.0}),
    Entry(metrics.increase, {"before": 2.0, "after": 1.0}),
    # targets
    Entry(targets.slider_crank_position, {"theta": TH, "crank": 0.05, "rod": 0.2}),
    Entry(targets.slider_crank_velocity_ratio, {"theta": TH, "crank": 0.05, "rod": 0.2}),
    Entry(targets.slider_crank_inertial_torque,
          {"theta": TH, "crank": 0.05, "rod": 0.2, "mass": 1.0, "speed": 10.0}),
    Entry(targets.fourbar_load_torque, {"theta": TH, "speed": 60.0, "setup": SETUP, "branch": 1},
          ("theta", "speed", "setup", "branch", "setup.load.inertia", "setup.load.damping")),
    # params: the dataclasses of Table 1, field by field
    *[Entry(cls, _fields(obj)) for cls, obj in (
        (params.Motor, SETUP.motor), (params.Linkage, SETUP.linkage), (params.Load, SETUP.load),
        (params.SpringHardware, SETUP.spring), (params.Magnet, SETUP.magnet))],
    Entry(params.default_setup, {}),
    # spring kinds, drivetrain, simulator and the OCP's settings
    Entry(spring_kinds.SineSpring, {"order": 2, "energy_reading": "A/n"}),
    Entry(spring_kinds.NoSpring, {"order": 2}),
    Entry(spring_kinds.AdaptiveSpring, {"order": 2, "unit_amplitude": 10.0,
                                        "rotor_inertia": 1e-5}),
    Entry(spring_kinds.PrototypeSpring, {"rotor_inertia": 5e-5}),
    Entry(spring_kinds.FourierSeriesSpring, {"orders": (2, 4), "rotor_inertia": 5e-5},
          ("orders[0]", "orders[1]", "orders", "rotor_inertia")),
    Entry(spring_kinds.SineSpring().design, {"amplitude": 10.0, "phase": 0.2}),
    Entry(drivetrain.DrivetrainConfig, {"theta_init": 3.3, "branch": 1, "direction": 1,
                                        "spring": spring_kinds.SineSpring()},
          ("theta_init", "branch", "direction")),
    Entry(sim.simulate, {"rhs": DECAY, "x0": [1.0], "sample_time": 0.01,
                         "controls": np.zeros((4, 1)), "substeps": 2},
          ("x0", "x0[0]", "sample_time", "substeps")),
    Entry(ocp.SpeedBounds, {"ramp": "period", "lower": "zero", "tolerance": 0.1,
                            "basis": "time"}),
    Entry(ocp.OcpConfig, {"rpm": 600.0, "theta_init": 3.3, "design": (10.0, 0.2),
                          "revolutions": 2.0, "sample_time": 5e-4, "intervals": None,
                          "torque_limit": 20.0, "alpha": 1e-7, "branch": 1, "direction": 1,
                          "amplitude_max": 40.0, "starts": 2},
          ("rpm", "theta_init", "design", "design[0]", "revolutions", "sample_time",
           "intervals", "torque_limit", "alpha", "branch", "direction", "amplitude_max",
           "starts"), {"design[0]": ("design",)}),
    # checks (the error must name the *name* given)
    *[Entry(fn, {"name": "the_value", **extra}, ("value",), {"value": ("the_value",)})
      for fn, extra in ((checks.check_finite, {"value": 1.0}),
                        (checks.check_number, {"value": 1.0}),
                        (checks.check_integer, {"value": 3, "low": 0, "high": 10}),
                        (checks.check_choice, {"value": "a", "options": ("a", "b")}),
                        (checks.check_bool, {"value": True}),
                        (checks.check_instance, {"value": "a", "kind": str}),
                        (checks.check_vector, {"value": [1.0, 2.0], "size": 2}),
                        (checks.check_sequence, {"value": [1.0], "kind": float}))],
]


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 25)
