"""The adaptive spring over operating points (Sec. 3.4 of the paper): sweeps of the
co-design OCP over speed, initial crank angle and spring kind, warm-started along
chains, and the sizing of one adaptive spring for a whole operating envelope.

* :mod:`~ams.adaptive.sweep` - :func:`run` a sweep, the :class:`Sweep` result;
* :mod:`~ams.adaptive.grid` - its points and which may warm-start which;
* :mod:`~ams.adaptive.points` - one cached operating point;
* :mod:`~ams.adaptive.table` - the summary table (CSV);
* :mod:`~ams.adaptive.envelope` - one unit amplitude for an operating envelope;
* :mod:`~ams.adaptive.cli` - ``python -m ams sweep``.
"""

from .. import lazy_exports

__all__ = ["EnvelopeSizing", "Sweep", "SweepTable", "run", "size_amplitude"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "EnvelopeSizing": "envelope", "Sweep": "sweep", "SweepTable": "table", "run": "sweep",
    "size_amplitude": "envelope",
})
