"""The adaptive spring over operating points (Sec. 3.4 of the paper): sweeps of the
co-design OCP over speed, initial crank angle and spring kind, warm-started along
chains, and the sizing of one adaptive spring for a whole operating envelope.

The face holds what a user calls, each checking its arguments: :func:`run` (a sweep
of operating points, which :func:`ams.adaptive.grid.grid` builds; its :class:`Sweep`
and :class:`SweepTable`), :func:`adaptive_spring`, :func:`size_amplitude` (its
:class:`EnvelopeSizing`) and :func:`knee`; and the command line ``python -m ams sweep``.
The modules behind them trust checked inputs:

* :mod:`~ams.adaptive.sweep` - :func:`run` a sweep, the :class:`Sweep` result;
* :mod:`~ams.adaptive.grid` - its points and which may warm-start which;
* :mod:`~ams.adaptive.points` - one cached operating point;
* :mod:`~ams.adaptive.table` - the summary table (CSV);
* :mod:`~ams.adaptive.envelope` - one unit amplitude for an operating envelope;
* :mod:`~ams.adaptive.cli` - ``python -m ams sweep``.
"""

from .. import lazy_exports

__all__ = ["EnvelopeSizing", "Sweep", "SweepTable", "adaptive_spring", "knee", "run",
           "size_amplitude"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "EnvelopeSizing": "envelope", "Sweep": "sweep", "SweepTable": "table",
    "adaptive_spring": "envelope", "knee": "envelope", "run": "sweep",
    "size_amplitude": "envelope",
})
