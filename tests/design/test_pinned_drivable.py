"""The machine file's drivability check by hand (no OCP solve): over the revolutions, the
motor at its torque limit (with the 5 % margin) must do the Coulomb friction's work at
the lowest speed and the load's mean absorbed work, less the most kinetic energy the
drivetrain holds at the highest speed; refused only when that fails at every speed."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ams.core import loads as mech
from ams.design import machine as mc

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _threshold(m: mc.Machine) -> float:
    s = m.setup
    absorbed = max(-float(np.mean(s.table.torque)), 0.0)
    load = mech.evaluate(s.table, np.linspace(0.0, 2 * np.pi, 721)).inertia
    j_max = s.motor.inertia + s.linkage.crank_inertia + float(np.max(load))
    angle = 2 * np.pi * m.revolutions
    limits = []
    for rpm in m.rpm:
        w = 2 * np.pi * rpm / 60.0
        lost = s.coulomb.torque * np.tanh((1 - m.tolerance) * w / s.coulomb.speed)
        need = (lost + absorbed) * angle - 0.5 * j_max * ((1 + m.tolerance) * w) ** 2
        limits.append(need / (1.05 * angle))
    return min(limits)


def test_drivable_at_the_threshold() -> None:
    base = mc.load_machine(EXAMPLES / "press.toml")
    assert np.mean(base.setup.table.torque) < 0  # the press absorbs work
    s = dataclasses.replace(base.setup, coulomb=mech.Coulomb(torque=3.0, speed=20.0))
    m = dataclasses.replace(base, setup=s, rpm=(30.0, 60.0), revolutions=4.0, tolerance=0.2)
    t_star = _threshold(m)
    assert t_star > 0.3
    mc.check_drivable(Path("m.toml"), dataclasses.replace(m, torque_limit=1.001 * t_star))
    with pytest.raises(mc.MachineUnsolvable, match="any of its speeds"):
        mc.check_drivable(Path("m.toml"), dataclasses.replace(m, torque_limit=0.999 * t_star))
