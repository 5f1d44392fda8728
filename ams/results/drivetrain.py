"""What the drivetrain chapter shows (Sec. 3.1, Tables 1-2, Figure 4, Eq. 5): the
inertial ripple the spring must cancel, the sizes of the Table 2 DAE, and the DAE
against the reduced ODE under one zero-order-hold torque. Closed forms and one short
simulation, computed on the fly. SI units; angles in rad. Fills no scorecard row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.params import default_setup
from ..drivetrain import linkage
from ..drivetrain import model as drivetrain

#: The demonstration of the DAE against the ODE: a sinusoidal spring (A = 15 N m,
#: phi = 0.1 rad) on the crank, 500 intervals of 0.5 ms, theta_init = 3.3 rad.
DEMO_DESIGN = (15.0, 0.1)
DEMO_SAMPLE_TIME = 1 / 2000
DEMO_THETA_INIT = 3.3


def inertial_ripple(rpm: float = 600.0, theta_init: float = DEMO_THETA_INIT) -> dict:
    """The load's reflected inertial torque ``J_l r r' omega^2`` (N m) at a constant crank
    speed of ``rpm``: its peak, the swing of the transmission ratio ``r`` (-) and the load
    inertia against the motor + crank inertia (-)."""
    s = default_setup()
    theta = np.linspace(0, 2 * np.pi, 1441)
    kin = linkage.kinematics(theta, s.linkage, 1)
    w = rpm * 2 * np.pi / 60
    return {"ratio_min": float(kin.ratio.min()), "ratio_max": float(kin.ratio.max()),
            "load_inertia": s.load.inertia,
            "inertia_ratio": s.load.inertia / (s.motor.inertia + s.linkage.crank_inertia),
            "peak_torque": float(np.max(np.abs(s.load.inertia * kin.ratio * kin.ratio_slope))
                                 * w**2)}


def table2_sizes(theta_init: float = DEMO_THETA_INIT) -> dict[str, int]:
    """Sizes of the CasADi DAE (Table 2): differential, algebraic, input, output."""
    fns = drivetrain.model_functions(drivetrain.DrivetrainConfig(theta_init=theta_init),
                                     default_setup())
    f_ode, h = fns.f_ode, fns.h
    assert f_ode is not None and h is not None, "the DAE of Table 2 is the four-bar's"
    return {"x": f_ode.size1_in(0), "z": f_ode.size1_in(1),
            "u": f_ode.size1_in(2), "y": h.size1_out(0)}


@dataclass(frozen=True)
class DaeVsOde:
    """The DAE (IDAS) and the reduced ODE (DOP853) under the same torque: time (s),
    motor speed of each (rad/s), motor-angle difference (rad), largest angle (rad) and
    speed (rad/s) differences."""

    time: np.ndarray
    omega_ode: np.ndarray
    omega_dae: np.ndarray
    theta_diff: np.ndarray
    max_theta_diff: float
    max_omega_diff: float


def dae_vs_ode() -> DaeVsOde:
    """Drive the DAE and the reduced ODE with a ripple on a constant (0.25 s,
    ``12 cos + 4`` N m) and the spring :data:`DEMO_DESIGN`, and compare."""
    config = drivetrain.DrivetrainConfig(theta_init=DEMO_THETA_INIT)
    s = default_setup()
    torque = 12.0 * np.cos(np.linspace(0, 9, 500)) + 4.0
    design = np.array(DEMO_DESIGN)
    x_dae, _ = drivetrain.simulate_dae(torque, design, config, DEMO_SAMPLE_TIME, s)
    x_red = drivetrain.simulate_reduced(torque, design, config, DEMO_SAMPLE_TIME, s)
    return DaeVsOde(
        time=np.arange(len(x_red)) * DEMO_SAMPLE_TIME, omega_ode=x_red[:, 1],
        omega_dae=x_dae[:, 1], theta_diff=np.abs(x_dae[:, 0] - x_red[:, 0]),
        max_theta_diff=float(np.max(np.abs(x_dae[:, 0] - x_red[:, 0]))),
        max_omega_diff=float(np.max(np.abs(x_dae[:, 1] - x_red[:, 1]))))


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """No rows: Table 1 is checked by :mod:`ams.results.intro.table1`."""
    return {}


def reproduce() -> None:
    """Nothing to recompute: everything here is computed on the fly."""
