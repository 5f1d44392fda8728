"""Property test of the model modules' entry points: bad numbers give a clear error or
a finite result, never a NaN, a crash from deep inside numpy, or a hang (the rules of an
entry are in :mod:`fuzzing`). :data:`MODULES` are checked for completeness: every
function or class in their ``__all__`` needs an entry in :data:`TABLE` (or a reason in
:data:`EXEMPT`). The packages (rig, convex, sweeps, FE) are in ``test_fuzz_packages.py``.

Of the core and the drivetrain only the user-facing surface is here: the Table 1
parameters (checked when built), the faces' functions (:mod:`ams.core`:
``rms``/``peak``/``energy``; :mod:`ams.drivetrain`: ``kinematics``, ``simulate``,
:class:`DrivetrainConfig`) and the argument checks themselves; the faces' completeness is
``test_fuzz_machine.test_every_face_of_ams_is_fuzzed``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import casadi as ca
import numpy as np
from fuzzing import Entry, table_tests

from ams import ocp
from ams.core import checks, metrics, params
from ams.drivetrain import linkage, sim
from ams.drivetrain import model as drivetrain
from ams.springs import adaptive, fourier, inertia, prototype, series, sine
from ams.springs import kinds as spring_kinds

MODULES = (checks, fourier, adaptive, inertia, prototype, series, sine)
#: Public callables without an entry, and why.
EXEMPT = {
    "core.checks.ArgumentTypeError": "an exception class",
    "springs.fourier.MeanTorqueWarning": "a warning class",
    "springs.fourier.FourierDecomposition": "a result record built by decompose()",
    "springs.fourier.ranked_orders": "takes only a FourierDecomposition, built by decompose()",
    "springs.sine.design_of": "the spring kinds' design-length check (takes a kind; its "
                              "refusals are tested in test_boundary_inputs.py)",
    **{f"springs.{fn.__module__.rsplit('.', 1)[1]}.{fn.__name__}":
       "a formula on numpy or CasADi; its numbers are checked by the spring kinds"
       for fn in (sine.electrical_phase, sine.sine_unit_torque, sine.sine_unit_energy,
                  sine.coefficient_torque, sine.coefficient_energy, sine.energy_barrier,
                  sine.sum_of_sines, adaptive.adaptive_spring_torque,
                  adaptive.adaptive_spring_energy, adaptive.adaptive_signed_amplitude,
                  adaptive.adaptive_amplitude_phase, adaptive.pair_coefficients,
                  adaptive.two_unit_starts, prototype.prototype_torque,
                  prototype.prototype_energy, prototype.prototype_harmonics,
                  prototype.prototype_reachable, inertia.smoothed_rotor_inertia,
                  inertia.table1_inertia)},
}
TH = np.linspace(0.0, 2 * np.pi, 9)
_X, _U = ca.SX.sym("x"), ca.SX.sym("u")
DECAY = ca.Function("decay", [_X, _U, ca.SX.sym("p", 0)], [-_X + _U])
TH16 = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
TQ16 = np.sin(TH16) + 0.3 * np.sin(2 * TH16 + 0.4)
DEC = fourier.decompose(TH16, TQ16, max_order=3)
SPRING = series.FourierSeriesSpring((1, 2), polar=True)
SETUP = params.default_setup()
LINK = SETUP.linkage
AMPS = (8.8, 1.8)


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


TABLE: list[Entry] = [
    # springs
    Entry(sine.check_amplitude, {"value": 1.0}, names={"value": ("amplitude",)}),
    Entry(sine.check_order, {"order": 2}),
    Entry(sine.spread_phases, {"count": 3, "order": 2}),
    Entry(sine.phase_box, {"order": 2}),
    Entry(adaptive.adaptive_phases, {"resultant": 3.0, "phase": 0.2, "amplitude": 2.0,
                                     "npp": 2}),
    Entry(prototype.prototype_phases, {"resultant": 5.0, "phase": 0.1, "amplitudes": AMPS,
                                       "npp": 2}, ("resultant", "phase", "amplitudes[0]", "npp"),
          {"amplitudes[0]": ("amplitude",)}),
    Entry(spring_kinds.preset_energy, {"kind": SPRING, "p": np.array([1.0, 0.0, 0.5, 0.3]),
                                       "samples": 64}, ("p", "samples")),
    Entry(inertia.magnet_energy, {"amplitude": 2.0, "order": 2, "reading": "A/n"}),
    Entry(inertia.rotor_inertia_from_energy, {"energy": 1.0, "magnet": SETUP.magnet},
          ("energy", "magnet", "magnet.density", "magnet.utilisation")),
    Entry(inertia.rotor_inertia, {"amplitude": 2.0, "order": 2, "reading": "A/n",
                                  "magnet": SETUP.magnet},
          ("amplitude", "order", "reading", "magnet.energy_density")),
    # fourier
    Entry(fourier.decompose, {"theta": TH16, "torque": TQ16, "max_order": 3,
                              "period": 2 * np.pi, "warn_mean": 0.01}),
    Entry(fourier.max_resolvable_order, {"theta": TH16, "period": 2 * np.pi}),
    Entry(fourier.basis, {"theta": TH16, "max_order": 3}),
    # a FourierDecomposition is built by decompose() and trusted, its companions check the rest
    Entry(fourier.units, {"decomposition": DEC, "n_units": 2}, ("n_units",)),
    Entry(fourier.reconstruct, {"theta": TH16, "decomposition": DEC, "n_units": 2},
          ("theta", "n_units")),
    Entry(fourier.truncation_error, {"decomposition": DEC, "theta": TH16, "torque": TQ16},
          ("theta", "torque")),
    Entry(fourier.unit_energies, {"decomposition": DEC, "reading": "A/n"}, ("reading",)),
    # the drivetrain's face: kinematics (a Linkage is checked when built, see params)
    Entry(linkage.kinematics, {"theta": TH, "linkage": LINK, "branch": 1},
          ("theta", "branch", "linkage", "linkage.crank_length", "linkage.rocker_length"),
          {"linkage.crank_length": ("crank",), "linkage.rocker_length": ("rocker",)}),
    # the core's face: the figures of merit (Eq. 9); the motor constants and Ts of energy()
    # come from checked objects (a Setup's Motor, a config), so only the samples and the
    # convention are checked (a light check, the package calls it on checked arrays)
    Entry(metrics.rms, {"torque": np.array([1.0, -2.0, 0.5])}),
    Entry(metrics.peak, {"torque": np.array([1.0, -2.0, 0.5])}),
    Entry(metrics.energy, {"torque": np.array([1.0, -2.0, 0.5]),
                           "omega": np.array([3.0, 4.0, 5.0, 6.0]), "sample_time": 5e-4,
                           "resistance": 0.94, "torque_constant": 1.19,
                           "omega_samples": "left"}, ("torque", "omega", "omega_samples")),
    # params: the dataclasses of Table 1, field by field
    *[Entry(cls, _fields(obj)) for cls, obj in (
        (params.Motor, SETUP.motor), (params.Load, SETUP.load),
        (params.SpringHardware, SETUP.spring), (params.Magnet, SETUP.magnet))],
    # a Linkage is a crank-rocker (the error names the lengths)
    Entry(params.Linkage, _fields(LINK),
          names={f.name: (f.name.split("_")[0],) for f in dataclasses.fields(LINK)}),
    Entry(params.default_setup, {}),
    # spring kinds, drivetrain, simulator and the OCP's settings
    Entry(spring_kinds.SineSpring, {"order": 2, "energy_reading": "A/n"}),
    Entry(spring_kinds.NoSpring, {"order": 2}),
    Entry(spring_kinds.AdaptiveSpring, {"order": 2, "unit_amplitude": 10.0,
                                        "rotor_inertia": 1e-5}),
    Entry(spring_kinds.PrototypeSpring, {"rotor_inertia": 5e-5}),
    Entry(spring_kinds.FourierSeriesSpring, {"orders": (2, 4), "rotor_inertia": 5e-5,
                                             "polar": False},
          ("orders[0]", "orders[1]", "orders", "rotor_inertia", "polar")),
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
