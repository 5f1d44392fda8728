"""The rig's only contact with the drivetrain's spring kinds and the OCP settings:
one place to adapt when those interfaces change.

* :func:`linkage_config` -- the drivetrain without a spring (the rig adds its own
  spring model with per-unit amplitudes, see :mod:`ams.rig.plant`);
* :func:`.experiment_ocp_config` -- the OCP of the experiments (Sec. 5.1): the
  prototype spring of Eq. 13, the 28.7 N m limit, 8 revolutions, a ramp within a
  quarter rotation, +-10 % speed band, theta_linkage(0) = pi;
* :func:`result_config` and :func:`speed_bounds_on_grid` -- what the rig reads
  back from a solved OCP.
"""

from __future__ import annotations

import numpy as np

from ..core.checks import check_vector
from ..drivetrain.model import DrivetrainConfig
from ..ocp import OcpConfig, OcpResult, SpeedBounds, config_from_dict
from ..ocp.bounds import speed_bounds
from ..ocp.problem import MAX_INTERVALS
from ..springs.kinds import NoSpring, PrototypeSpring
from ..springs.prototype import PROTOTYPE_NPP

#: Sec. 5.1: eight rotations, 28.7 N m, theta_linkage(0) = pi rad.
EXPERIMENT_REVOLUTIONS = 8.0
EXPERIMENT_TORQUE_LIMIT = 28.7
EXPERIMENT_THETA_INIT = float(np.pi)
#: The minimal spring setting of Sec. 5.1 read as (-pi/4, pi/4): the second orders
#: of the two units cancel (their phase difference is pi/2 with Npp = 2).
MINIMAL_SETTING = (-np.pi / 4, np.pi / 4)
#: Sample time of the experiment's OCPs (the paper's Ts of Sec. 3.3), s.
OCP_SAMPLE_TIME = 1.0 / 2000.0


def nearest_setting(design: object, start: object = MINIMAL_SETTING) -> tuple[float, float]:
    """The prototype's unit angles (rad) equivalent to ``design`` that lie nearest to
    ``start`` (the least total travel of the units from it). Each unit's torque (Eq. 13,
    orders Npp and 2 Npp) repeats when its angle moves by 2 pi / Npp, and the two units
    are alike, so they may be swapped: the OCP may return any of these equal designs,
    and the rig is set to this one of them."""
    d, s = np.asarray(design, dtype=float), np.asarray(start, dtype=float)
    period = 2 * np.pi / PROTOTYPE_NPP
    moved = min((pair + period * np.round((s - pair) / period) for pair in (d, d[::-1])),
                key=lambda m: float(np.sum(np.abs(m - s))))
    return float(moved[0]), float(moved[1])


def linkage_config(theta_init: float = EXPERIMENT_THETA_INIT) -> DrivetrainConfig:
    """The drivetrain (Eq. 5, reduced) with no spring on the crank axle."""
    return DrivetrainConfig(theta_init=theta_init, spring=NoSpring())


def experiment_ocp_config(rpm: float, design: tuple[float, float] | None = None,
                          starts: int = 5) -> OcpConfig:
    """The OCP (Eq. 7-8) of the experiment at ``rpm`` with the prototype spring of
    Eq. 13: ``design`` fixes the unit angles (rad; None: optimise them, multistart
    of ``starts``). The horizon is OcpConfig's default, (revolutions + 1/2) periods
    of the mean speed, so that the quarter-rotation ramps fit (the numbers are checked
    by :class:`~ams.ocp.OcpConfig`)."""
    if design is not None:
        design = tuple(check_vector("design (rad)", design, size=2))
    d = None if design is None else (float(design[0]), float(design[1]))
    return OcpConfig(rpm=rpm, theta_init=EXPERIMENT_THETA_INIT, spring=PrototypeSpring(),
                     design=d, revolutions=EXPERIMENT_REVOLUTIONS, sample_time=OCP_SAMPLE_TIME,
                     torque_limit=EXPERIMENT_TORQUE_LIMIT,
                     bounds=SpeedBounds(ramp="period", lower="zero", tolerance=0.1),
                     starts=starts)


def speed_bounds_on_grid(config: OcpConfig, factor: int) -> tuple[np.ndarray, np.ndarray]:
    """The OCP's speed bounds (Eq. 8b, time basis) at the ``factor`` times finer
    controller grid of the same horizon: lower and upper bound (rad/s) at the
    ``factor N + 1`` instants."""
    if config.n * factor > MAX_INTERVALS:
        raise ValueError(f"factor = {factor} makes a grid of {config.n * factor} intervals "
                         f"(N = {config.n}), more than {MAX_INTERVALS}")
    fine = OcpConfig(rpm=config.rpm, theta_init=config.theta_init, spring=config.spring,
                     design=config.design, revolutions=config.revolutions,
                     sample_time=config.sample_time / factor, intervals=config.n * factor,
                     torque_limit=config.torque_limit, bounds=config.bounds)
    return speed_bounds(fine)


def result_config(result: OcpResult) -> OcpConfig:
    """The OCP settings that produced ``result``."""
    return config_from_dict(result.config)
