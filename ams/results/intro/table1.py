"""Table 1 as the model reads it: the scorecard compares every entry of
``data/params/setup.toml`` with the paper's Table 1, so a typo in the inputs shows."""

from __future__ import annotations

from operator import attrgetter

from ...core.params import default_setup

#: Scorecard row id -> attribute path in :class:`ams.core.params.Setup`.
TABLE1 = {
    "table1.motor_peak_torque": "motor.peak_torque",
    "table1.motor_nominal_torque": "motor.nominal_torque",
    "table1.motor_torque_constant": "motor.torque_constant",
    "table1.motor_resistance": "motor.resistance",
    "table1.crank_length": "linkage.crank_length",
    "table1.rocker_length": "linkage.rocker_length",
    "table1.ground_length": "linkage.ground_length",
    "table1.coupler_length": "linkage.coupler_length",
    "table1.motor_inertia": "motor.inertia",
    "table1.ams_inertia": "spring.prototype_rotor_inertia",
    "table1.crank_inertia": "linkage.crank_inertia",
    "table1.load_inertia": "load.inertia",
    "table1.crank_damping": "linkage.crank_damping",
    "table1.load_damping": "load.damping",
}


def table1() -> dict[str, float]:
    """Table 1 values as loaded by :func:`~ams.core.default_setup`, by row id (SI units)."""
    setup = default_setup()
    return {rid: float(attrgetter(path)(setup)) for rid, path in TABLE1.items()}


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the Table 1 rows (the loaded inputs)."""
    return table1()


def reproduce() -> None:
    """Nothing to recompute: Table 1 is an input."""
