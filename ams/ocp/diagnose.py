"""Why a co-design OCP has no solution: checks that need no solve, and the likely
binding limits when IPOPT fails anyway.

:func:`refuse_infeasible` proves infeasibility from two necessary conditions of the
continuous problem (Eq. 7-8), each in milliseconds:

* *horizon vs speed bounds*: along the upper speed bound the crank must reach the
  end angle within N Ts, and along the lower bound it must not overshoot it;
* *torque limit vs ramp energy*: at the end of the ramp-up the speed is at least
  ``(1 - tol) omega_mean``, so the drivetrain holds at least ``J_min ((1 - tol)
  omega_mean)^2 / 2`` of kinetic energy (``J_min`` the smallest reduced inertia over
  a revolution); the motor can have done at most ``T_max theta_ramp`` of work by
  then (``theta_ramp`` the largest angle the ramp allows), and the spring can have
  given at most its energy range.

A 5 % margin covers the difference between the continuous conditions and the
trapezoidal discretisation, so a flagged problem is infeasible beyond doubt.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..core.params import Setup, setup_or_default
from ..drivetrain import model as drivetrain
from ..springs.kinds import FourierSeriesSpring, NoSpring, SineSpring
from .bounds import ramp_steps, speed_bounds
from .problem import OcpConfig, OcpInfeasibleError

if TYPE_CHECKING:
    from .transcription import Layout

#: Safety factor of the necessary conditions (see the module docstring).
MARGIN = 1.05
#: Share of the samples at the torque limit from which a failed solve names that limit.
TORQUE_EVIDENCE = 0.01
#: Speed-bound violation (fraction of the mean speed) from which a failed solve names
#: the speed bounds.
SPEED_EVIDENCE = 1e-6


def spring_energy_range(config: OcpConfig) -> float:
    """Largest change of spring energy (J) over any motion: max - min of the energy
    of the fixed design over a revolution, or the largest barrier a free design can
    have (``2 amplitude_max / n`` for the sine; the sum of the units' ``2 A / n``
    for the two-unit springs; every coefficient at its bound for a Fourier series)."""
    spring = config.spring
    if isinstance(spring, NoSpring):
        return 0.0
    theta = np.linspace(0.0, 2 * np.pi, 4097)
    if config.design is not None:
        u = np.asarray(spring.structure.energy(theta, np.asarray(config.design, float)))
        return float(np.max(u) - np.min(u))
    if isinstance(spring, SineSpring):
        return 2 * config.amplitude_max / spring.order
    if isinstance(spring, FourierSeriesSpring):
        return float(sum(2 * np.sqrt(2) * config.amplitude_max / n for n in spring.orders))
    # two units: the energy range is at most the sum of each unit's own range
    u = np.asarray(spring.energy(theta, np.zeros(2)))
    return float(2 * (np.max(u) - np.min(u)))


def refuse_infeasible(config: OcpConfig, setup: Setup | None = None) -> None:
    """Raise :class:`~ams.ocp.problem.OcpInfeasibleError` (naming the binding
    setting) if ``config`` provably has no solution; see the module docstring."""
    s = setup_or_default(setup)
    end = config.revolutions * 2 * np.pi
    w, tol = config.mean_speed, config.bounds.tolerance
    horizon = config.n * config.sample_time
    if config.bounds.basis == "time":
        lb, ub = speed_bounds(config)
        ts = config.sample_time
        reach = ts * np.sum(0.5 * (ub[:-1] + ub[1:]))
        least = ts * np.sum(0.5 * (lb[:-1] + lb[1:]))
        if reach * MARGIN < end:
            raise OcpInfeasibleError(
                "speed bounds", f"along the upper speed bound the crank covers {reach:.4g} rad"
                f" in the horizon N Ts = {horizon:.4g} s, less than the {end:.4g} rad of "
                f"revolutions = {config.revolutions!r} (raise intervals or the tolerance)")
        if least > end * MARGIN:
            raise OcpInfeasibleError(
                "speed bounds", f"along the lower speed bound the crank covers {least:.4g} rad"
                f" in N Ts = {horizon:.4g} s, more than the {end:.4g} rad of revolutions = "
                f"{config.revolutions!r} (lower intervals)")
        steps = int(np.ceil(ramp_steps(config)))
        ramp_angle = ts * np.sum(0.5 * (ub[:steps] + ub[1:steps + 1]))
    else:
        ra = config.bounds.ramp_angle
        fastest = (end + 2 * ra) / ((1 + tol) * w)
        if fastest > horizon * MARGIN:
            raise OcpInfeasibleError(
                "speed bounds", f"even along the upper speed bound in crank angle the cycle"
                f" takes {fastest:.4g} s, more than the horizon N Ts = {horizon:.4g} s "
                f"(intervals = {config.n}); raise intervals or the tolerance")
        ramp_angle = ra
    theta = np.linspace(0.0, 2 * np.pi, 2049)
    j_load = drivetrain.load_inertia(theta, config.drivetrain(), s)
    j_min = s.motor.inertia + s.linkage.crank_inertia + float(np.min(j_load))
    kinetic = 0.5 * j_min * ((1 - tol) * w) ** 2
    work = config.torque_limit * ramp_angle
    if work * MARGIN < kinetic - spring_energy_range(config):
        raise OcpInfeasibleError(
            "torque_limit", f"torque_limit = {config.torque_limit!r} N m can do at most "
            f"{work:.4g} J of work over the {ramp_angle:.4g} rad of the ramp-up, but the "
            f"drivetrain needs {kinetic:.4g} J of kinetic energy at (1 - tol) of the mean "
            f"speed, and the spring can give at most {spring_energy_range(config):.4g} J")


def likely_causes(config: OcpConfig, layout: Layout, w: np.ndarray, status: str) -> str:
    """A note naming the settings most likely responsible for a failed solve, from
    IPOPT's last iterate ``w`` (never returned as a result). A limit is named only when
    the iterate points at it: the torque limit when at least :data:`TORQUE_EVIDENCE` of
    the samples sit at it, the speed bounds when the iterate violates them by more than
    :data:`SPEED_EVIDENCE` of the mean speed; otherwise the note says that no limit
    binds (a numerical failure: ``status``), with the horizon for reference."""
    torque = w[layout.torque()]
    omega = w[layout.omega()]
    at_limit = float(np.mean(np.abs(torque) > 0.99 * config.torque_limit))
    lb, ub = speed_bounds(config, w[layout.theta()])
    violation = float(np.max(np.maximum(lb - omega, 0) + np.maximum(omega - ub, 0)))
    causes = []
    if at_limit >= TORQUE_EVIDENCE:
        causes.append(f"torque_limit = {config.torque_limit:g} N m (the last iterate holds "
                      f"{100 * at_limit:.0f} % of the samples at the limit)")
    if violation > SPEED_EVIDENCE * config.mean_speed:
        causes.append(f"speed bounds (tolerance {config.bounds.tolerance:g}, the last iterate "
                      f"violates them by up to {violation:.3g} rad/s)")
    horizon = (f"horizon N Ts = {config.n * config.sample_time:.4g} s for "
               f"{config.revolutions:g} revolutions")
    if causes:
        return "; likely binding: " + ", ".join(causes) + f"; {horizon}"
    return (f"; no limit binds at the last iterate ({100 * at_limit:.0f} % of the samples at "
            f"the torque limit, speed bounds met): IPOPT stopped with {status} (a numerical "
            f"failure; more starts or another initial angle may help); {horizon}")
