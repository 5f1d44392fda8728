"""Alternating co-design: convex spring sizing on a fixed motion (Level 1) and the
co-design OCP (Eq. 7-8) with that spring fixed, repeated until the spring stops
changing.

Each half-step cannot raise its own cost: the sizing is the global optimum over
the spring for the motion (with the rotor inertia held at the Eq. 6 value of the
previous spring), the OCP a (local) optimum over the motion for the spring. A fixed
point is a spring that is optimal for its own optimal motion -- what the one-shot
co-design's optimum also is, which is why the comparison is meaningful.

Restricted to the order-2 sine spring: the OCP of :mod:`ams.ocp` takes a fixed
design ``(A, phi)`` through ``OcpConfig.design``, not a multi-order Fourier spring.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from .. import ocp
from ..core.checks import check_instance, check_integer, check_number
from ..core.params import Setup, default_setup
from ..ocp import OcpConfig, OcpResult
from ..springs.kinds import SineSpring
from .feasible_sets import spring_set
from .fixed_motion import motion_of, size_spring


@dataclass
class AlternationResult:
    """History of the alternation: per iteration the spring amplitude (N m), phase
    (rad), the OCP cost with that spring (Eq. 8a) and the Level-1 cost on the motion
    it came from; the last OCP's RMS/peak (N m) and Eq. 9 energy (J); wall time (s)."""

    amplitude: np.ndarray
    phase: np.ndarray
    ocp_cost: np.ndarray
    sizing_cost: np.ndarray
    converged: bool
    iterations: int
    rms: float
    peak: float
    energy: float
    design: np.ndarray
    wall: float


def alternate(config: OcpConfig, start: OcpResult | None = None, max_iter: int = 80,
              tol: float = 1e-4, setup: Setup | None = None) -> AlternationResult:
    """Alternate Level 1 and the OCP with a fixed sine spring, starting from the
    motion of ``start`` (default: the OCP of ``config`` without spring). Stops when
    the amplitude changes by less than ``tol`` N m and the phase by less than ``tol``
    rad, or after ``max_iter`` rounds. ``config`` must have a free order-2 sine
    spring (its torque limit, bounds and horizon are used)."""
    for name, value, kind in (("config", config, OcpConfig),
                              ("start", start, (OcpResult, type(None)))):
        check_instance(name, value, kind)
    max_iter = check_integer("max_iter", max_iter, low=1, high=10**4)
    check_number("tol (N m, rad)", tol)
    spring = config.spring
    if not isinstance(spring, SineSpring) or config.design is not None:
        raise ValueError("the alternation sizes a free sine spring: config.spring.name must "
                         f"be 'sine' with design None, got {config.spring.name!r}, "
                         f"design={config.design!r}")
    s = setup if setup is not None else default_setup()
    t0 = time.perf_counter()
    sset = spring_set(config.spring, config.amplitude_max)
    current = start if start is not None else ocp.solve(
        dataclasses.replace(config, design=(0.0, 0.0), starts=1), s)
    amps, phases, costs, sizing = [], [], [], []
    previous = np.array([np.inf, np.inf])
    converged = False
    for _ in range(max_iter):
        r = size_spring(motion_of(current), sset, inertia=max(float(current.spring_inertia), 0.0),
                        torque_limit=config.torque_limit, setup=s)
        # the sizing returns (A, phi); the OCP's sine spring takes its own design vector
        design = tuple(float(x) for x in spring.design(float(r.design[0]), float(r.design[1])))
        fixed = dataclasses.replace(config, design=design, starts=1)
        current = ocp.solve(fixed, s, warm_start=current)
        amps.append(current.amplitude)
        phases.append(current.phase)
        costs.append(current.cost)
        sizing.append(r.cost)
        step = np.array([design[0], design[1]]) - previous
        previous = np.array(design)
        if abs(step[0]) < tol and abs(step[1]) < tol:
            converged = True
            break
    return AlternationResult(
        amplitude=np.array(amps), phase=np.array(phases), ocp_cost=np.array(costs),
        sizing_cost=np.array(sizing), converged=converged, iterations=len(amps),
        rms=current.rms, peak=current.peak, energy=current.energy,
        design=np.asarray(current.design, float), wall=time.perf_counter() - t0)
