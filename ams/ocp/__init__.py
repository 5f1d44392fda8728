"""Co-design optimal control problem (Sec. 3.2-3.3, Eq. 7-9), one concept per module:

* :mod:`~ams.ocp.problem` -- settings (:class:`OcpConfig`), result, errors;
* :mod:`~ams.ocp.bounds` -- speed, torque and design bounds (Eq. 8b-8e);
* :mod:`~ams.ocp.transcription` -- the NLP (trapezoidal multiple shooting, Eq. 7b);
* :mod:`~ams.ocp.solver` -- its IPOPT solver, built once per structure;
* :mod:`~ams.ocp.guess` -- initial guesses and the multistart's designs;
* :mod:`~ams.ocp.solution` -- the result with the Table 3 figures of merit;
* :mod:`~ams.ocp.multistart` -- :func:`solve`;
* :mod:`~ams.ocp.diagnose` -- infeasibility found before solving, and likely causes
  when IPOPT fails;
* :mod:`~ams.convex.periodic` -- the steady periodic cycle, in the time domain and on a
  crank-angle grid (imported on its own: ``from ams.ocp import periodic``).

A solve that IPOPT does not report as successful raises :class:`OcpSolveError`
carrying IPOPT's return status; its last iterate is never returned.
"""

from .bounds import (
    BASES,
    LOWERS,
    N_ANGLE_PARAMS,
    N_ANGLE_ROWS,
    N_TRAPEZOID_ROWS,
    RAMPS,
    SpeedBounds,
    angle_bound_parameters,
    angle_rows,
    angle_step,
    constraint_bounds,
    design_bounds,
    ramp_steps,
    speed_bounds,
)
from .diagnose import MARGIN, check_feasible, likely_causes, spring_energy_range
from .guess import inverse_dynamics_guess, start_designs, warm_guess
from .multistart import WARM_MAX_ITER, solve, solve_starts
from .problem import (
    DEFAULT_ALPHA,
    MAX_INTERVALS,
    REFERENCE_CYCLES,
    REFERENCE_INTERVALS,
    REFERENCE_RPM,
    REFERENCE_SAMPLE_TIME,
    OcpConfig,
    OcpInfeasibleError,
    OcpResult,
    OcpSolveError,
    as_dict,
    config_from_dict,
)
from .solution import make_result
from .solver import IPOPT_OPTIONS, UPGRADE_AFTER, OcpSolver, build_solver, solver_for
from .transcription import Layout, nlp_parameters, objective, stage_function, variable_bounds

__all__ = [
    "BASES", "DEFAULT_ALPHA", "IPOPT_OPTIONS", "LOWERS", "MARGIN", "MAX_INTERVALS",
    "N_ANGLE_PARAMS", "N_ANGLE_ROWS", "N_TRAPEZOID_ROWS", "RAMPS", "REFERENCE_CYCLES",
    "REFERENCE_INTERVALS", "REFERENCE_RPM", "REFERENCE_SAMPLE_TIME", "UPGRADE_AFTER",
    "WARM_MAX_ITER", "Layout", "OcpConfig", "OcpInfeasibleError", "OcpResult", "OcpSolveError",
    "OcpSolver", "SpeedBounds", "angle_bound_parameters",
    "angle_rows", "angle_step", "as_dict", "build_solver", "check_feasible",
    "config_from_dict", "constraint_bounds", "design_bounds", "inverse_dynamics_guess",
    "likely_causes", "make_result", "nlp_parameters", "objective", "ramp_steps", "solve",
    "solve_starts", "solver_for", "speed_bounds", "spring_energy_range", "stage_function",
    "start_designs", "variable_bounds", "warm_guess",
]
