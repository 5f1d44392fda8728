"""Convex spring sizing (cvxpy): Level 1, the exact sizing for a fixed motion
(:mod:`.fixed_motion`) over the convex sets of :mod:`.feasible_sets`; Level 2, a
certified lower bound on the periodic co-design (:mod:`.periodic`) by the
path-coordinate relaxation (:mod:`.path`); and the alternation of Level 1 with the OCP
(:mod:`.alternation`).

The face holds what a user calls, each checking its arguments: the settings
(:class:`~.fixed_motion.Motion`, :class:`~.feasible_sets.SpringSet`,
:class:`~.periodic.PeriodicConfig`, checked once when made) and
:func:`constant_speed_motion`, :func:`motion_of`,
:func:`spring_set`; :func:`size_spring`
(:class:`~.fixed_motion.SizingResult`); :func:`solve_grid`,
:func:`solve_time_domain` (:class:`~.periodic.PeriodicResult`);
:func:`solve_bound` (:class:`~.path.PathBound`) and :func:`tighten`;
:func:`alternate` (:class:`~.alternation.AlternationResult`); and the
errors (:class:`~.fixed_motion.ConvexSolveError`, :class:`~.periodic.PeriodicSolveError`).
The modules behind them trust checked inputs. Names are imported on first use, so
that importing one module imports none of its siblings.
"""

from .. import lazy_exports

__all__ = [
    "AlternationResult", "ConvexSolveError", "Motion", "PathBound", "PeriodicConfig",
    "PeriodicResult", "PeriodicSolveError", "SizingResult", "SpringSet", "alternate",
    "constant_speed_motion", "motion_of", "size_spring", "solve_bound", "solve_grid",
    "solve_time_domain", "spring_set", "tighten",
]

__getattr__, __dir__ = lazy_exports(__name__, {
    "AlternationResult": "alternation", "alternate": "alternation",
    "ConvexSolveError": "fixed_motion", "Motion": "fixed_motion",
    "SizingResult": "fixed_motion", "constant_speed_motion": "fixed_motion",
    "motion_of": "fixed_motion", "size_spring": "fixed_motion",
    "SpringSet": "feasible_sets", "spring_set": "feasible_sets",
    "PathBound": "path", "solve_bound": "path", "tighten": "path",
    "PeriodicConfig": "periodic", "PeriodicResult": "periodic",
    "PeriodicSolveError": "periodic", "solve_grid": "periodic",
    "solve_time_domain": "periodic",
})
