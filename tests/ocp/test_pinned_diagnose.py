"""The infeasibility checks and the failure note pinned (no solve): the two necessary
conditions refuse a problem exactly past their 5 % margin, the free Fourier spring's
energy range is that of every coefficient at its bound, and the note on a failed solve
reads the torque share and speed violation of a hand-built last iterate."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.core import loads
from ams.core.params import default_setup
from ams.drivetrain import model as drivetrain
from ams.ocp import OcpConfig, OcpInfeasibleError, SpeedBounds, diagnose, transcription
from ams.ocp import bounds as ob
from ams.springs.kinds import FourierSeriesSpring, NoSpring

SETUP = default_setup()
NONE = OcpConfig(rpm=600.0, revolutions=2.0, starts=1, spring=NoSpring())


def _least_torque_limit(cfg: OcpConfig, setup=SETUP) -> float:  # noqa: ANN001
    """The torque limit below which the ramp-energy condition (module doc) refuses
    ``cfg`` (no spring, time basis): T ramp_angle MARGIN = J_min ((1 - tol) w)^2 / 2."""
    lb, ub = ob.speed_bounds(cfg)
    steps = int(np.ceil(ob.ramp_steps(cfg)))
    ramp = cfg.sample_time * np.sum(0.5 * (ub[:steps] + ub[1:steps + 1]))
    theta = np.linspace(0.0, 2 * np.pi, 2049)
    j_min = (setup.motor.inertia + setup.linkage.crank_inertia
             + float(np.min(drivetrain.load_inertia(theta, cfg.drivetrain(), setup))))
    kinetic = 0.5 * j_min * ((1 - cfg.bounds.tolerance) * cfg.mean_speed) ** 2
    return kinetic / (diagnose.MARGIN * ramp)


def test_torque_limit_refused_exactly_past_the_energy_condition() -> None:
    """For the four-bar (whose reflected load inertia vanishes at its dead centres) and
    for a table load of constant inertia 0.01 kg m^2, which adds to J_min."""
    table = loads.TableLoad((0.01,) * 32, (0.0,) * 32, (0.02,) * 32, 4)
    heavy = dataclasses.replace(SETUP, table=table)
    limits = []
    for setup in (SETUP, heavy):
        limit = _least_torque_limit(NONE, setup)
        diagnose.refuse_infeasible(dataclasses.replace(NONE, torque_limit=limit * 1.001), setup)
        with pytest.raises(OcpInfeasibleError, match="torque_limit"):
            diagnose.refuse_infeasible(dataclasses.replace(NONE, torque_limit=limit * 0.999),
                                       setup)
        limits.append(limit)
    assert 1.0 < limits[0] < 8.0  # 8 N m passes the check (test_ocp), 0.5 N m does not
    assert limits[1] > 2 * limits[0]


def test_angle_horizon_refused_only_beyond_the_margin() -> None:
    """Along the upper bound in crank angle the cycle takes (E + 2 r) / U s: a horizon
    2 % shorter is within the margin (not refused), 8 % shorter is refused."""
    cfg = dataclasses.replace(NONE, bounds=SpeedBounds(basis="angle"))
    fastest = (4 * np.pi + 2 * cfg.bounds.ramp_angle) / (1.1 * cfg.mean_speed)
    within = int(round(fastest / 1.02 / cfg.sample_time))
    beyond = int(round(fastest / 1.08 / cfg.sample_time))
    diagnose.refuse_infeasible(dataclasses.replace(cfg, intervals=within))
    with pytest.raises(OcpInfeasibleError, match="speed bounds"):
        diagnose.refuse_infeasible(dataclasses.replace(cfg, intervals=beyond))


def test_fourier_energy_range_is_every_coefficient_at_its_bound() -> None:
    """A free series of one order n with both coefficients at amplitude_max is a sine
    of amplitude sqrt(2) amplitude_max, whose energy ranges over 2 A / n."""
    amax = 10.0
    for orders in ((2,), (2, 4)):
        cfg = dataclasses.replace(NONE, spring=FourierSeriesSpring(orders), amplitude_max=amax)
        want = sum(2 * np.sqrt(2) * amax / n for n in orders)
        assert diagnose.spring_energy_range(cfg) == pytest.approx(want, rel=1e-12)
    spring = FourierSeriesSpring((2,))
    theta = np.linspace(0.0, 2 * np.pi, 4097)
    energy = np.asarray(spring.energy(theta, np.array([amax, amax])))
    assert np.ptp(energy) == pytest.approx(2 * np.sqrt(2) * amax / 2, rel=1e-6)


def _iterate(cfg: OcpConfig, torque_share: float, torque_level: float,
             excess: float) -> np.ndarray:
    """A last iterate: speeds in the middle of the bounds (one plateau node ``excess``
    rad/s above its upper bound), ``torque_share`` of the samples at ``torque_level``
    times the limit, the rest at zero torque."""
    layout = transcription.Layout(cfg.n, 2)
    lb, ub = ob.speed_bounds(cfg)
    omega = 0.5 * (lb + ub)
    omega[cfg.n // 2] = ub[cfg.n // 2] + excess
    theta = np.linspace(0.0, 4 * np.pi, cfg.n + 1)
    torque = np.zeros(cfg.n)
    torque[:int(round(torque_share * cfg.n))] = torque_level * cfg.torque_limit
    return layout.pack(np.zeros(2), theta, omega, torque)


def test_failure_note_reads_the_last_iterate() -> None:
    layout = transcription.Layout(NONE.n, 2)
    note = diagnose.likely_causes(NONE, layout, _iterate(NONE, 0.25, 0.995, 0.5), "Error")
    assert "likely binding: torque_limit = 20 N m (the last iterate holds 25 % of" in note
    assert "violates them by up to 0.5 rad/s" in note
    calm = diagnose.likely_causes(NONE, layout, _iterate(NONE, 0.25, 0.985, 0.0), "Error")
    assert "no limit binds at the last iterate (0 % of the samples" in calm
    assert "IPOPT stopped with Error" in calm
