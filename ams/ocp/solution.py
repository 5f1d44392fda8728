"""From IPOPT's solution vector to an :class:`~ams.ocp.problem.OcpResult` with the
Table 3 figures of merit (RMS and peak torque, Eq. 9 energy)."""

from __future__ import annotations

import numpy as np

from ..core import metrics
from ..core.params import Setup, setup_or_default
from .bounds import speed_bounds
from .problem import OcpConfig, OcpResult, as_dict
from .transcription import Layout


def make_result(config: OcpConfig, w: np.ndarray, stats: dict, starts: list,
                setup: Setup | None = None) -> OcpResult:
    """Assemble an :class:`.OcpResult` from the solution vector w and IPOPT's stats,
    with the Table 3 metrics (RMS, peak in N m; Eq. 9 energy in J)."""
    s = setup_or_default(setup)
    layout = Layout(config.n, config.structure.n_design)
    w = np.asarray(w, dtype=float)
    design = w[layout.design()].copy()
    theta, omega, torque = w[layout.theta()], w[layout.omega()], w[layout.torque()]
    en = metrics.energy(torque, omega, config.sample_time, s.motor.resistance,
                        s.motor.torque_constant)
    lb, ub = speed_bounds(config, theta)
    amp, ph = config.spring.resultant(design)
    timing = {k: float(v) for k, v in stats.items()
              if k.startswith("t_wall_") or k.startswith("n_call_")}
    return OcpResult(
        config=as_dict(config),
        time=np.arange(config.n + 1) * config.sample_time,
        theta=theta, omega=omega, omega_lb=lb, omega_ub=ub, torque=torque,
        spring_torque=np.asarray(config.structure.torque(theta, design), float),
        design=design, amplitude=amp, phase=ph,
        spring_inertia=float(config.spring.inertia(design, s)),
        rms=metrics.rms(torque), peak=metrics.peak(torque), energy=en.total,
        energy_mechanical=en.mechanical, energy_electrical=en.electrical,
        cost=float(stats["cost"]), status=str(stats["return_status"]),
        iterations=int(stats["iter_count"]), solve_time=float(stats["wall"]),
        timing=timing, starts=starts,
    )
