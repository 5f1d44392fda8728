"""Independent check of an optimal control: re-simulate it with integrators other
than the OCP's trapezoid (scipy's adaptive DOP853 at tight tolerances, and the
package's RK4 simulator with fine substeps) and the same zero-order-hold torque.

Two measures (Sec. 3.2's trapezoidal transcription vs the continuous model):

* ``torque_defect``: for every interval, start the exact model at the OCP state
  x_k, apply u_k for Ts, and convert the speed mismatch at t_{k+1} into the torque
  correction that would remove it, ``delta_k = M(theta_{k+1}) (omega_{k+1} -
  omega_exact) / Ts``; reported as ``RMS(delta) / RMS(u)`` (the discretisation
  error expressed in motor torque, the paper's figure of merit);
* an open-loop run over the whole horizon from rest with :func:`~ams.drivetrain.simulate`
  (errors accumulate, so this is a stricter test of the bounds), with the largest
  speed-bound violation.

It also checks the energy balance of the exact model along the one-step runs:
motor work = change of kinetic + spring energy + viscous loss.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.checks import check_instance, check_number
from ..core.params import Setup, setup_or_default
from ..drivetrain import model as drivetrain
from .problem import OcpResult, config_from_dict


@dataclass
class Resimulation:
    """Re-simulation of one OCP result: ``torque_defect`` (fraction of the RMS
    torque), ``max_speed_deviation`` (open loop, fraction of the mean speed),
    ``max_bound_violation`` (open loop, rad/s), ``energy_balance_error`` (fraction
    of the motor work) and the open-loop speed ``omega`` (N+1,) in rad/s."""

    omega: np.ndarray
    torque_defect: float
    max_speed_deviation: float
    max_bound_violation: float
    energy_balance_error: float


def resimulate(result: OcpResult, setup: Setup | None = None, rtol: float = 1e-10,
               atol: float = 1e-10, open_loop: bool = True, substeps: int = 16
               ) -> Resimulation:
    """Re-simulate ``result`` (an Eq. 7-8 solution) with its zero-order-hold torque:
    the one-interval runs with ``solve_ivp`` (DOP853, tolerances ``rtol``, ``atol``),
    the open-loop run from rest with :func:`~ams.drivetrain.simulate` (RK4, ``substeps`` per
    sample); see module doc."""
    from scipy.integrate import solve_ivp  # 0.6 s to import: only when re-simulating

    check_instance("result", result, OcpResult)
    for name, value in (("rtol", rtol), ("atol", atol)):
        check_number(name, value, at_most=1.0)
    s = setup_or_default(setup)
    cfg = config_from_dict(result.config)
    dconf = cfg.drivetrain()
    p = np.asarray(result.design, dtype=float)
    ts = cfg.sample_time
    u = np.asarray(result.torque, dtype=float)
    n = u.size

    def rhs_many(_t: float, y: np.ndarray) -> np.ndarray:
        th, w = y[:n], y[n:2 * n]
        mass, q = drivetrain.reduced_terms(th, w, p, dconf, s)
        power = drivetrain.dissipated_power(np.vstack([th, w]), dconf, s)
        return np.concatenate([w, (u + q) / mass, u * w, power])

    y0 = np.concatenate([result.theta[:-1], result.omega[:-1], np.zeros(2 * n)])
    sol = solve_ivp(rhs_many, (0.0, ts), y0, method="DOP853", rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"re-simulation failed: {sol.message}")
    yend = sol.y[:, -1]
    th1, w1, work, loss = yend[:n], yend[n:2 * n], yend[2 * n:3 * n], yend[3 * n:]
    mass1, _ = drivetrain.reduced_terms(result.theta[1:], result.omega[1:], p, dconf, s)
    delta = mass1 * (result.omega[1:] - w1) / ts
    torque_defect = float(np.sqrt(np.mean(delta**2)) / max(np.sqrt(np.mean(u**2)), 1e-12))
    # energy balance of the exact model over every interval
    x0 = np.vstack([result.theta[:-1], result.omega[:-1]])
    x1 = np.vstack([th1, w1])
    stored = (drivetrain.kinetic_energy(x1, p, dconf, s)
              - drivetrain.kinetic_energy(x0, p, dconf, s)
              + dconf.spring.energy(th1, p) - dconf.spring.energy(x0[0], p))
    balance = np.sum(np.abs(work - stored - loss))
    energy_balance_error = float(balance / max(np.sum(np.abs(work)), 1e-12))

    omega_sim = np.array(result.omega, dtype=float)
    if open_loop:
        omega_sim = drivetrain.simulate_reduced(u, p, dconf, ts, s, substeps=substeps)[:, 1]
    lb, ub = result.omega_lb, result.omega_ub
    violation = float(np.max(np.maximum(lb - omega_sim, 0) + np.maximum(omega_sim - ub, 0)))
    return Resimulation(
        omega=omega_sim.astype(np.float32),
        torque_defect=torque_defect,
        max_speed_deviation=float(np.max(np.abs(omega_sim - result.omega)) / cfg.mean_speed),
        max_bound_violation=violation,
        energy_balance_error=energy_balance_error,
    )
