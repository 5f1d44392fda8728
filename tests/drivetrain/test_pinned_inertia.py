"""The drivetrain's inertia terms checked by hand (no committed result): the mass of
the reduced model and its kinetic energy at one angle are motor + crank + spring rotor
(Eq. 6, from the magnet energy) + the load through the linkage's ratio (a finite
difference of the rocker angle)."""

from __future__ import annotations

import numpy as np
import pytest

from ams.core.params import default_setup
from ams.drivetrain import linkage as lk
from ams.drivetrain import model
from ams.springs.inertia import magnet_energy
from ams.springs.kinds import NoSpring, SineSpring

SETUP = default_setup()
DESIGN = np.array([12.0, 0.4])  # A = 12 N m, phase 0.4 rad (polar sine spring)


def _rotor_by_hand(amplitude: float) -> float:
    """Eq. 6a-e: magnet mass from its energy, rotor of 1.9/2 that volume, a cylinder
    of length 3 r."""
    mag = SETUP.magnet
    energy = float(magnet_energy(amplitude, 2))
    m_magnet = mag.density * energy / (mag.utilisation * mag.energy_density)
    volume = 1.9 / 2 * m_magnet / mag.density
    radius = (volume / (3 * np.pi)) ** (1 / 3)
    return 0.5 * mag.density * volume * radius**2


def _mass_by_hand(theta: float, config: model.DrivetrainConfig, rotor: float) -> float:
    h = 1e-6
    phi = config.theta_init + config.direction * theta
    r = (lk.rocker_angle(phi + h, SETUP.linkage, config.branch)
         - lk.rocker_angle(phi - h, SETUP.linkage, config.branch)) / (2 * h)
    return (SETUP.motor.inertia + SETUP.linkage.crank_inertia + rotor
            + SETUP.load.inertia * r * r)


@pytest.mark.parametrize("direction", [1, -1])
def test_mass_and_kinetic_energy_by_hand(direction: int) -> None:
    config = model.DrivetrainConfig(direction=direction, spring=SineSpring(polar=True))
    rotor = _rotor_by_hand(DESIGN[0])
    assert rotor > 1e-3 * SETUP.motor.inertia  # the rotor is not negligible here
    th, w = 1.1, 7.0
    mass = _mass_by_hand(th, config, rotor)
    m, _ = model.reduced_terms(th, w, DESIGN, config)
    assert float(m) == pytest.approx(mass, rel=1e-7)
    assert float(model.kinetic_energy(np.array([th, w]), DESIGN, config)) == pytest.approx(
        0.5 * mass * w * w, rel=1e-7)
    assert float(model.crank_axle_inertia(DESIGN, config.spring)) == pytest.approx(
        SETUP.motor.inertia + SETUP.linkage.crank_inertia + rotor, rel=1e-7)
    # without a spring, exactly the rotor less
    bare = model.DrivetrainConfig(direction=direction, spring=NoSpring())
    assert float(model.reduced_terms(th, w, np.zeros(2), bare)[0]) == pytest.approx(
        mass - rotor, rel=1e-7)

