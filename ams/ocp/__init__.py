"""Co-design optimal control problem (Sec. 3.2-3.3, Eq. 7-9).

The face holds what a user needs: the settings (:class:`OcpConfig`, :class:`SpeedBounds`,
checked once when made), :func:`solve` and :func:`solve_starts`, the result
(:class:`OcpResult`, its settings back with :func:`config_from_dict`), the errors, and
the independent check of a solution (:func:`resimulate`). These check their arguments;
the modules behind them trust the checked settings. One concept per module:

* :mod:`~ams.ocp.problem` -- settings, result, errors;
* :mod:`~ams.ocp.bounds` -- speed, torque and design bounds (Eq. 8b-8e);
* :mod:`~ams.ocp.transcription` -- the NLP (trapezoidal multiple shooting, Eq. 7b);
* :mod:`~ams.ocp.solver` -- its IPOPT solver, built once per structure;
* :mod:`~ams.ocp.stages`, :mod:`~ams.ocp.fatrop` -- the same NLP in a stage form and
  its fatrop solver (``solve(..., solver="fatrop")``; IPOPT is the reference and the
  default);
* :mod:`~ams.ocp.guess` -- initial guesses and the multistart's designs;
* :mod:`~ams.ocp.solution` -- the result with the Table 3 figures of merit;
* :mod:`~ams.ocp.multistart` -- :func:`solve`, :func:`solve_starts`;
* :mod:`~ams.ocp.diagnose` -- infeasibility found before solving, and likely causes
  when IPOPT fails;
* :mod:`~ams.ocp.resimulation` -- :func:`resimulate`, with
  integrators other than the OCP's trapezoid.

The steady periodic cycle is :mod:`ams.convex.periodic`.

A solve that IPOPT does not report as successful raises :class:`OcpSolveError`
carrying IPOPT's return status; its last iterate is never returned.
"""

from .bounds import SpeedBounds
from .multistart import solve, solve_starts
from .problem import OcpConfig, OcpInfeasibleError, OcpResult, OcpSolveError, config_from_dict
from .resimulation import Resimulation, resimulate

__all__ = [
    "OcpConfig", "OcpInfeasibleError", "OcpResult", "OcpSolveError", "Resimulation",
    "SpeedBounds", "config_from_dict", "resimulate", "solve", "solve_starts",
]
